"""PSD check of a road profile: Welch estimate against the target over the band.

The check reports, for one track, the Welch PSD estimate, the target PSD, the
octave-band ratios of estimated to target variance, and the power law fitted to
the estimate (Gd(n0) and w) with its ISO 8608 class. It works on measured
profiles too (no target): then only the estimate and the fit are reported.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike
from scipy.signal import welch

from damperopt.errors import InputError
from damperopt.roads.iso8608 import N0, classify, psd, psd_band_integral
from damperopt.roads.profile import Road

__all__ = ["PsdCheck", "OctaveBand", "psd_check", "welch_psd", "fit_power_law"]


@dataclass(frozen=True)
class OctaveBand:
    """Variance in one octave [n_lo, n_hi] [cycles/m]: estimated, target and their ratio."""

    n_lo: float
    n_hi: float
    estimate: float
    target: float

    @property
    def ratio(self) -> float:
        return self.estimate / self.target


@dataclass(frozen=True)
class PsdCheck:
    """Result of :func:`psd_check`.

    Attributes
    ----------
    n : numpy.ndarray
        Welch frequencies inside the band [cycles/m].
    estimate, target : numpy.ndarray
        Welch estimate and target PSD at ``n`` [m^3] (target NaN if unknown).
    band : (float, float)
        Band checked [cycles/m].
    fitted_gd_n0, fitted_w : float
        Power law Gd(n0) (n/n0)^-w fitted to the estimate [m^3], [-].
    fitted_class : str
        ISO 8608 class of the fitted Gd(n0).
    target_gd_n0, target_w : float or None
        The target's parameters, if the road has one.
    octaves : tuple of OctaveBand
        Full octaves inside the band, from its lower edge (empty without a target).
    variance, target_variance : float
        Profile variance [m^2], band integral of the target PSD [m^2] (NaN if no target).
    """

    n: np.ndarray
    estimate: np.ndarray
    target: np.ndarray
    band: tuple[float, float]
    fitted_gd_n0: float
    fitted_w: float
    fitted_class: str
    target_gd_n0: float | None
    target_w: float | None
    octaves: tuple[OctaveBand, ...]
    variance: float
    target_variance: float

    def worst_octave_error(self) -> float:
        """Largest |ratio - 1| over the octaves [-] (NaN without a target)."""
        if not self.octaves:
            return float("nan")
        return max(abs(o.ratio - 1.0) for o in self.octaves)

    def summary(self) -> str:
        """A few lines for a person: fitted law against the target, octave ratios."""
        lines = [
            f"PSD check over {self.band[0]:g}-{self.band[1]:g} cycles/m (Welch estimate, left track)",
            f"  fitted Gd(n0) = {self.fitted_gd_n0:.4g} m^3 (ISO 8608 class {self.fitted_class}), w = {self.fitted_w:.3f}",
        ]
        if self.target_gd_n0 is not None and self.target_w is not None:
            lines.append(
                f"  target Gd(n0) = {self.target_gd_n0:.4g} m^3 (class {classify(self.target_gd_n0)}), w = {self.target_w:.3f}"
                f"  -> Gd(n0) {100 * (self.fitted_gd_n0 / self.target_gd_n0 - 1):+.1f} %, w {self.fitted_w - self.target_w:+.3f}"
            )
            lines.append(
                f"  variance {self.variance:.4g} m^2 against band integral {self.target_variance:.4g} m^2"
                f" ({100 * (self.variance / self.target_variance - 1):+.1f} %)"
            )
            lines.append("  octave [cycles/m]      estimate/target")
            for o in self.octaves:
                lines.append(f"  {o.n_lo:8.4f}-{o.n_hi:<8.4f}      {o.ratio:6.3f}")
        return "\n".join(lines)


def welch_psd(z: ArrayLike, dx: float, n_lowest: float, nperseg: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """One-sided Welch PSD [m^3] of profile ``z`` sampled every ``dx`` [m].

    The segment length is the smallest power of two giving at least 16 frequency
    lines below ``n_lowest`` [cycles/m] (so the lowest octave is resolved and the
    Hann window's leakage at the band edge stays small), capped at a quarter of the
    record so that at least seven overlapping segments are averaged.
    """
    z = np.asarray(z, dtype=float)
    if nperseg is None:
        want = 16.0 / (n_lowest * dx)
        nperseg = int(2 ** np.ceil(np.log2(want)))
        nperseg = max(64, min(nperseg, len(z) // 4))
    n, p = welch(z - z.mean(), fs=1.0 / dx, window="hann", nperseg=nperseg, detrend="constant")
    return n, p


def fit_power_law(n: ArrayLike, g: ArrayLike, band: tuple[float, float]) -> tuple[float, float]:
    """Least-squares fit of log10 G = log10 Gd(n0) - w log10(n/n0) on third-octave means.

    Averaging into third-octave bands first weights every part of the band equally
    (the Welch lines are linearly spaced, so a plain fit would be dominated by the
    high frequencies).
    """
    n = np.asarray(n)
    g = np.asarray(g)
    edges = band[0] * 2.0 ** (np.arange(0, 64) / 3.0)
    edges = edges[edges <= band[1] * (1 + 1e-9)]
    xs, ys = [], []
    for lo, hi in zip(edges[:-1], edges[1:]):
        m = (n >= lo) & (n < hi) & (g > 0)
        if m.any():
            xs.append(np.log10(np.sqrt(lo * hi) / N0))
            ys.append(np.log10(np.mean(g[m])))
    if len(xs) < 2:
        raise InputError(
            f"PSD check: band {band[0]:g}-{band[1]:g} cycles/m holds too few Welch lines to fit a power law; "
            "use a longer profile or a wider band"
        )
    slope, intercept = np.polyfit(xs, ys, 1)
    return float(10.0**intercept), float(-slope)


def psd_check(road: Road, track: str = "left", band: tuple[float, float] | None = None) -> PsdCheck:
    """Check one track of ``road`` against its target PSD.

    Parameters
    ----------
    road : Road
        A generated or measured road.
    track : {"left", "right"}
        Which profile to check.
    band : (float, float), optional
        Band [cycles/m]; default the road's synthesis band, or for a measured road
        the ISO 8608 band clipped to what the record resolves.
    """
    if track not in ("left", "right"):
        raise InputError(f"track = {track!r}: must be 'left' or 'right'")
    z = road.z_left if track == "left" else road.z_right
    if band is None:
        nyq = 0.5 / road.dx
        band = road.band or (max(0.011, 8.0 / road.length), min(2.83, 0.8 * nyq))
    if not (0 < band[0] < band[1]):
        raise InputError(f"band = {list(band)}: needs 0 < lower < upper [cycles/m]")
    n_all, p_all = welch_psd(z, road.dx, band[0])
    m = (n_all >= band[0]) & (n_all <= band[1])
    n, est = n_all[m], p_all[m]
    fit_gd, fit_w = fit_power_law(n, est, band)
    octaves: list[OctaveBand] = []
    if road.target is not None:
        gd, w = road.target
        tgt = psd(n, gd, w)
        dn = n_all[1] - n_all[0]
        lo = band[0]
        while lo * 2 <= band[1] * (1 + 1e-9):
            sel = (n >= lo) & (n < 2 * lo)
            if sel.sum() >= 1:
                octaves.append(OctaveBand(lo, 2 * lo, float(est[sel].sum() * dn), float(tgt[sel].sum() * dn)))
            lo *= 2

        target_var = float(psd_band_integral(band[0], band[1], gd, w))
        tgd, tw = float(gd), float(w)
    else:
        tgt = np.full_like(n, np.nan)
        target_var, tgd, tw = float("nan"), None, None
    return PsdCheck(
        n=n, estimate=est, target=tgt, band=(float(band[0]), float(band[1])),
        fitted_gd_n0=fit_gd, fitted_w=fit_w, fitted_class=classify(fit_gd),
        target_gd_n0=tgd, target_w=tw, octaves=tuple(octaves),
        variance=float(np.var(z)), target_variance=target_var,
    )
