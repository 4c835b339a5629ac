"""Damper plots: force–velocity curves with constant-damping-ratio lines, and dyno fits.

Compression is positive on both axes (docs/vehicle-file.md). Lines of constant damping
ratio are ``F = zeta * C_crit * v`` for the corner's ``C_crit`` (damper form,
:func:`models.damping.critical_damping`).
"""

from __future__ import annotations

from pathlib import Path
from typing import Mapping, Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from damperopt.models.dampers import DamperSpec, damper_force  # noqa: E402
from damperopt.models.dyno import DamperFit, DynoData  # noqa: E402

__all__ = ["plot_force_velocity", "draw_force_velocity", "plot_fit", "ZETA_LINES"]

#: Damping ratios drawn as reference lines [-].
ZETA_LINES = (0.3, 0.7, 1.0)


def draw_force_velocity(ax, curves: Mapping[str, DamperSpec], critical_damping: float | None = None,
                        v_max: float = 0.3, zetas: Sequence[float] = ZETA_LINES, band=None,
                        title: str = "Damper force-velocity"):
    """Draw force–velocity curves on a matplotlib axis (compression positive).

    Parameters
    ----------
    band : (velocity, force_low, force_high), optional
        A shaded window band [m/s], [N] (signed forces, both directions).
    """
    v = np.linspace(-v_max, v_max, 601)
    if band is not None:
        bv, lo, hi = (np.asarray(b, float) for b in band)
        ax.fill_between(bv * 1e3, lo, hi, color="C2", alpha=0.25, lw=0, label="adjustment window")
    for label, spec in curves.items():
        ax.plot(v * 1e3, damper_force(spec, v), lw=2, label=label)
    if critical_damping is not None:
        for z in zetas:
            ax.plot(v * 1e3, z * critical_damping * v, ls="--", lw=0.9, color="0.5")
            ax.annotate(f"ζ = {z:g}", (v_max * 1e3, z * critical_damping * v_max), fontsize=8, color="0.35",
                        ha="right", va="bottom")
    ax.axhline(0, color="k", lw=0.5)
    ax.axvline(0, color="k", lw=0.5)
    ax.set_xlabel("damper velocity [mm/s] (compression +)")
    ax.set_ylabel("damper force [N] (compression +)")
    ax.set_title(title)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper left", fontsize=8)


def plot_force_velocity(curves: Mapping[str, DamperSpec], path: str | Path | None = None,
                        critical_damping: float | None = None, v_max: float = 0.3,
                        zetas: Sequence[float] = ZETA_LINES, title: str = "Damper force-velocity"):
    """Overlay force–velocity curves (old vs new) in both directions.

    Parameters
    ----------
    curves : mapping of label -> DamperSpec
    path : path, optional
        PNG to write; the figure is returned either way.
    critical_damping : float, optional
        Corner ``C_crit`` at the damper [N s/m]; draws ``F = zeta C_crit v``.
    v_max : float
        Velocity range ``[-v_max, v_max]`` [m/s].
    zetas : sequence of float
        Damping ratios of the reference lines.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, ax = plt.subplots(figsize=(7.5, 5.0), dpi=120)
    draw_force_velocity(ax, curves, critical_damping, v_max, zetas, title=title)
    fig.tight_layout()
    if path is not None:
        fig.savefig(Path(path))
        plt.close(fig)
    return fig


def plot_fit(data: DynoData, fit: DamperFit, path: str | Path | None = None, title: str | None = None):
    """Dyno peak points and the fitted law, with the RMS residual in the title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    vmax = float(np.max(np.abs(data.velocity))) * 1.05
    v = np.linspace(-vmax, vmax, 601)
    fig, ax = plt.subplots(figsize=(7.5, 5.0), dpi=120)
    ax.plot(data.velocity * 1e3, data.force, "o", ms=3.5, color="0.3", label=f"dyno ({data.form})")
    ax.plot(v * 1e3, damper_force(fit.spec, v), lw=2, label=f"fit: {fit.model}")
    ax.axhline(0, color="k", lw=0.5)
    ax.axvline(0, color="k", lw=0.5)
    ax.set_xlabel("damper velocity [mm/s] (compression +)")
    ax.set_ylabel("damper force [N] (compression +)")
    ax.set_title(title or f"{fit.model} fit, RMS residual {fit.rms_residual:.1f} N")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper left")
    fig.tight_layout()
    if path is not None:
        fig.savefig(Path(path))
        plt.close(fig)
    return fig
