"""Tyre plots from a property file: the curves a vehicle-dynamics engineer checks first.

Four panels (ISO-W axes of the property file, forces as the Magic Formula gives them,
:mod:`damperopt.models.magic_formula`): Fy(alpha) at three loads, Fx(kappa) at the same
loads, the friction "circle" under combined slip at the central load (lines of constant
slip angle swept in kappa and of constant kappa swept in alpha, against the ellipse of
the pure-slip peaks), and the cornering stiffness and peak mu against load.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from damperopt.models import magic_formula as mf  # noqa: E402
from damperopt.models.tir import TyreProperties  # noqa: E402

__all__ = ["plot_tyre"]


def plot_tyre(tyre: TyreProperties, path: str | Path, load: float | None = None, camber_deg: float = 0.0) -> Path:
    """Write the four-panel tyre figure to ``path`` (PNG, PDF, SVG by suffix); returns the path."""
    centre = tyre.nominal_load if load is None else float(load)
    g = np.radians(camber_deg)
    loads = [f * centre for f in mf.LOAD_FACTORS]
    fig, axes = plt.subplots(2, 2, figsize=(11, 8.5))
    (ax_y, ax_x), (ax_c, ax_l) = axes

    a = np.radians(np.linspace(-15, 15, 301))
    k = np.linspace(-0.3, 0.3, 301)
    for fz in loads:
        ax_y.plot(np.degrees(a), mf.fy0(tyre, fz, a, g), label=f"Fz = {fz:.0f} N")
        ax_x.plot(k, mf.fx0(tyre, fz, k, g), label=f"Fz = {fz:.0f} N")
    ax_y.set(xlabel="slip angle alpha [deg]", ylabel="Fy [N]", title=f"Pure lateral force, camber {camber_deg:g} deg")
    ax_x.set(xlabel="slip ratio kappa [-]", ylabel="Fx [N]", title="Pure longitudinal force")

    for alpha_deg in (1, 2, 4, 6, 10):
        fx, fy = mf.forces(tyre, centre, np.radians(alpha_deg), np.linspace(-0.3, 0.3, 301), g)
        ax_c.plot(fx, fy, color="tab:blue", lw=1)
        ax_c.annotate(f"{alpha_deg}°", (fx[-1], fy[-1]), fontsize=7, color="tab:blue")
    for kappa in (0.02, 0.05, 0.1, -0.02, -0.05, -0.1):
        fx, fy = mf.forces(tyre, centre, np.radians(np.linspace(0, 15, 301)), kappa, g)
        ax_c.plot(fx, fy, color="tab:orange", lw=1, ls="--")
    fxm = float(mf.peak_mu(tyre, centre, g, "longitudinal")[0]) * centre
    fym = float(mf.peak_mu(tyre, centre, g)[0]) * centre
    th = np.linspace(0, 2 * np.pi, 361)
    ax_c.plot(fxm * np.cos(th), fym * np.sin(th), color="0.5", lw=0.8, label="ellipse of pure-slip peaks")
    ax_c.plot([], [], color="tab:blue", lw=1, label="constant alpha, kappa swept")
    ax_c.plot([], [], color="tab:orange", lw=1, ls="--", label="constant kappa, alpha swept")
    ax_c.set(xlabel="Fx [N]", ylabel="Fy [N]", title=f"Combined slip at Fz = {centre:.0f} N", aspect="equal")

    fz = np.linspace(0.1, 2.5, 60) * tyre.nominal_load
    ax_l.plot(fz, np.abs(mf.cornering_stiffness(tyre, fz, g)) / 1e3, color="tab:blue")
    ax_l.set(xlabel="Fz [N]", ylabel="|cornering stiffness| [kN/rad]", title="Load sensitivity")
    ax_m = ax_l.twinx()
    ax_m.plot(fz, mf.peak_mu(tyre, fz, g), color="tab:red", label="peak mu lateral")
    ax_m.plot(fz, mf.peak_mu(tyre, fz, g, "longitudinal"), color="tab:red", ls="--", label="peak mu longitudinal")
    ax_m.set_ylabel("peak mu [-]", color="tab:red")
    ax_m.legend(loc="upper right", fontsize=8)
    for ax in (ax_y, ax_x, ax_c):
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7, loc="upper center" if ax is ax_c else "best")
    ax_l.grid(True, alpha=0.3)
    fig.suptitle(f"{Path(tyre.source).name}: MF {tyre.version} (FITTYP {tyre.fittyp}), ISO-W axes")
    fig.tight_layout()
    out = Path(path)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out
