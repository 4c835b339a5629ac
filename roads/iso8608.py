"""ISO 8608 road-roughness classes and power-law displacement PSDs.

The displacement PSD of a road profile, one-sided, per spatial frequency n
[cycles/m], is the power law

.. math:: G_d(n) = G_d(n_0) \\left(\\frac{n}{n_0}\\right)^{-w}, \\qquad n_0 = 0.1\\ \\mathrm{cycles/m}

with waviness w (ISO 8608 uses w = 2). The same law written as
:math:`S(n) = c\\,n^{-w}` (the URE05e study's form) has :math:`c = G_d(n_0)\\,n_0^{w}`.

References
----------
.. [1] ISO 8608:2016, Mechanical vibration -- Road surface profiles -- Reporting
   of measured data. Table 1 (class limits of Gd(n0)).
.. [2] S. van Rijk, *Optimization of the Damper Settings of the URE05e*, TU
   Eindhoven, 2010, eq. 3.1 (S(n) = c/n^2 with c = 2e-6 m).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from damperopt.errors import InputError

__all__ = ["N0", "RoughnessClass", "CLASSES", "class_gd_n0", "classify", "psd", "psd_band_integral", "c_to_gd_n0"]

N0 = 0.1
"""Reference spatial frequency n0 [cycles/m]."""


@dataclass(frozen=True)
class RoughnessClass:
    """One ISO 8608 class: Gd(n0) [m^3] at its lower limit, geometric mean and upper limit.

    ``lower`` is None for class A (the standard gives it no lower bound) and
    ``upper`` is None for class H (no upper bound).
    """

    name: str
    lower: float | None
    mean: float
    upper: float | None


# ISO 8608 Table 1, displacement PSD Gd(n0) at n0 = 0.1 cycles/m [m^3].
# Each class spans a factor 4, its "mean" is the geometric mean of its limits.
# Two errors common in public code are avoided here: values 16x too small (the
# PSD per rad/m at Omega0 = 1 rad/m taken as the PSD per cycles/m) and upper
# limits used as class values.
CLASSES: dict[str, RoughnessClass] = {
    "A": RoughnessClass("A", None, 16e-6, 32e-6),
    "B": RoughnessClass("B", 32e-6, 64e-6, 128e-6),
    "C": RoughnessClass("C", 128e-6, 256e-6, 512e-6),
    "D": RoughnessClass("D", 512e-6, 1024e-6, 2048e-6),
    "E": RoughnessClass("E", 2048e-6, 4096e-6, 8192e-6),
    "F": RoughnessClass("F", 8192e-6, 16384e-6, 32768e-6),
    "G": RoughnessClass("G", 32768e-6, 65536e-6, 131072e-6),
    "H": RoughnessClass("H", 131072e-6, 262144e-6, None),
}


def class_gd_n0(name: str) -> float:
    """Geometric-mean Gd(n0) [m^3] of ISO 8608 class ``name`` (A-H).

    Raises
    ------
    InputError
        For an unknown class; the message lists the known ones.
    """
    key = str(name).upper()
    if key not in CLASSES:
        raise InputError(
            f"road.class = {name!r}: unknown ISO 8608 class; allowed: {', '.join(CLASSES)}",
            field="road.class",
        )
    return CLASSES[key].mean


def c_to_gd_n0(c: float, waviness: float) -> float:
    """Gd(n0) [m^3] of the law S(n) = c n^-w: Gd(n0) = c n0^-w."""
    return float(float(c) * N0 ** (-float(waviness)))


def psd(n: ArrayLike, gd_n0: float, waviness: float = 2.0) -> np.ndarray:
    """One-sided displacement PSD Gd(n) [m^3] at spatial frequencies ``n`` [cycles/m].

    Parameters
    ----------
    n : array_like
        Spatial frequency [cycles/m], > 0.
    gd_n0 : float
        Gd(n0) at n0 = 0.1 cycles/m [m^3].
    waviness : float
        Exponent w [-].
    """
    n = np.asarray(n, dtype=float)
    return gd_n0 * (n / N0) ** (-waviness)


def psd_band_integral(n_lo: ArrayLike, n_hi: ArrayLike, gd_n0: float, waviness: float = 2.0) -> np.ndarray:
    """Exact integral of Gd(n) from ``n_lo`` to ``n_hi`` [m^2]: the variance in that band.

    Notes
    -----
    :math:`\\int G_d\\,dn = G_d(n_0) n_0^{w} \\frac{n^{1-w}}{1-w}` for w != 1 and
    :math:`G_d(n_0) n_0 \\ln n` for w = 1.
    """
    n_lo = np.asarray(n_lo, dtype=float)
    n_hi = np.asarray(n_hi, dtype=float)
    k = gd_n0 * float(N0**waviness)
    if abs(waviness - 1.0) < 1e-12:
        out: np.ndarray = k * np.log(n_hi / n_lo)
        return out
    e = 1.0 - waviness
    return k * (n_hi**e - n_lo**e) / e


def classify(gd_n0: float) -> str:
    """The ISO 8608 class (A-H) whose limits contain ``gd_n0`` [m^3].

    A class includes its lower limit; values below A's upper limit are A, values at or
    above H's lower limit are H.
    """
    for rc in CLASSES.values():
        if rc.upper is None or gd_n0 < rc.upper:
            return rc.name
    return "H"  # pragma: no cover - H has no upper limit
