"""Damper plots: force–velocity curves with constant-damping-ratio lines, and dyno fits.

Compression is positive on both axes (docs/vehicle-file.md). Lines of constant damping
ratio are ``F = zeta * C_crit * v`` for the corner's physical critical damping as a
coefficient at the damper, ``C_crit = 2 MR sqrt(k m_s)``
(:func:`models.damping.critical_damping_physical`): the ``zeta = 1`` line is critical
damping of the sprung mass on its suspension. The URE05e study's at-the-damper ratio
(``2 sqrt(k m_s)``) is not drawn.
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

__all__ = ["plot_force_velocity", "draw_force_velocity", "plot_fit", "ZETA_LINES", "draw_sheet_axle"]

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
            ax.annotate(f"ζ = {z:g} (physical)", (v_max * 1e3, z * critical_damping * v_max), fontsize=8, color="0.35",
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
        The corner's physical critical damping at the damper, ``2 MR sqrt(k m_s)``
        [N s/m] (:func:`models.damping.critical_damping_physical`); draws
        ``F = zeta C_crit v``.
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


def draw_sheet_axle(ax, axle, zetas: Sequence[float] = ZETA_LINES) -> None:
    """One axle of a revalving sheet (:class:`optimizer.revalving.SheetAxle`) on an axis:
    the recommended forces at the sheet's velocities, the tolerance band, the current
    damper, and lines of constant physical damping ratio (compression +, rebound -)."""
    rows = axle.rows
    v = np.array([r["velocity_m_s"] for r in rows])
    col = lambda k: np.array([r[k] for r in rows])  # noqa: E731
    vv = np.concatenate([-v[::-1], v]) * 1e3
    both = lambda c, r: np.concatenate([-col(r)[::-1], col(c)])  # noqa: E731
    ax.fill_between(vv, both("compression_min_N", "rebound_max_N"), both("compression_max_N", "rebound_min_N"),
                    color="C2", alpha=0.3, lw=0, label="tolerance band")
    ax.plot(vv, both("compression_N", "rebound_N"), "o-", color="C2", ms=3, lw=1.8, label="recommended")
    ax.plot(vv, both("current_compression_N", "current_rebound_N"), "s--", color="C0", ms=2.5, lw=1.2,
            label=f"current ({axle.header['current_damper_model']})")
    cc = axle.header["critical_damping_N_s_m"]
    vmax = float(v.max())
    for z in zetas:
        ax.plot([-vmax * 1e3, vmax * 1e3], [-z * cc * vmax, z * cc * vmax], ls=":", lw=0.8, color="0.5")
        ax.annotate(f"ζ = {z:g} (physical)", (vmax * 1e3, z * cc * vmax), fontsize=6, color="0.35",
                    ha="right", va="bottom")
    ax.axhline(0, color="k", lw=0.5)
    ax.axvline(0, color="k", lw=0.5)
    ax.set_xlabel("damper velocity [mm/s] (compression +)", fontsize=7)
    ax.set_ylabel("damper force [N]", fontsize=7)
    ax.set_title(f"{axle.axle} axle, MR {axle.header['motion_ratio']:g}", fontsize=8)
    ax.tick_params(labelsize=6)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper left", fontsize=6)
