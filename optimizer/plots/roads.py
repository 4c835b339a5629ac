"""Road plots: the PSD check (Welch estimate against the target, log-log)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from damperopt.roads.iso8608 import CLASSES, psd  # noqa: E402
from damperopt.roads.psd_check import PsdCheck  # noqa: E402

__all__ = ["plot_psd_check"]


def plot_psd_check(check: PsdCheck, path: str | Path, title: str = "Road PSD check") -> Path:
    """Write a log-log plot of the Welch PSD against its target and the ISO 8608 class limits.

    Parameters
    ----------
    check : PsdCheck
        From :func:`roads.psd_check.psd_check`.
    path : path
        PNG file to write.
    """
    path = Path(path)
    fig, ax = plt.subplots(figsize=(7.5, 5.0), dpi=120)
    n = check.n
    nn = np.geomspace(check.band[0], check.band[1], 50)
    for name, rc in CLASSES.items():
        if rc.upper is not None:
            ax.loglog(nn, psd(nn, rc.upper, 2.0), color="0.85", lw=0.8, zorder=0)
            ax.text(nn[-1] * 1.02, psd(nn[-1], rc.mean, 2.0), name, color="0.6", fontsize=8, va="center")
    ax.loglog(n, check.estimate, color="C0", lw=0.8, label="Welch estimate")
    if check.target_gd_n0 is not None:
        ax.loglog(n, check.target, color="k", lw=1.5, label=f"target Gd(n0)={check.target_gd_n0:.3g} m³, w={check.target_w:g}")
    ax.loglog(nn, psd(nn, check.fitted_gd_n0, check.fitted_w), "--", color="C3", lw=1.2,
              label=f"fit Gd(n0)={check.fitted_gd_n0:.3g} m³, w={check.fitted_w:.2f} (class {check.fitted_class})")
    ax.set_xlabel("spatial frequency n [cycles/m]")
    ax.set_ylabel("displacement PSD Gd(n) [m³]")
    ax.set_title(title)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8, loc="lower left")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return path
