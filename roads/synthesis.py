"""Synthesis of two-track random road profiles with a given PSD and coherence.

Method: the spectral representation (sum of cosines with random phases, Shinozuka
and Deodatis [1]_, used for roads by Cebon [2]_), evaluated with one inverse FFT.
On a profile of N = L/dx points the spectral lines sit at n_k = k/L. Each line
carries exactly the variance of the target PSD integrated over its bin
[n_k - 1/(2L), n_k + 1/(2L)] clipped to the synthesis band, so the profile's
variance equals the band integral of the PSD to rounding error, whatever the
band edges, and its periodogram equals the target line by line. Amplitudes are
deterministic, phases uniform on [0, 2 pi) from ``numpy.random.default_rng(seed)``.
The profile is periodic with period L and Gaussian in the limit of many lines.

Two tracks follow Liu et al. [3]_: each track is the sum of a common part, with
PSD gamma(n) G(n), and a perturbed part of its own, with PSD (1 - gamma(n)) G(n),
independent between the tracks. Both tracks then have PSD G(n) and their
coherency is gamma(n) (magnitude-squared coherence gamma^2). ``identical`` is
gamma = 1, ``independent`` gamma = 0, ``correlated`` the isotropic model of
:mod:`roads.coherence`.

References
----------
.. [1] M. Shinozuka and G. Deodatis, "Simulation of stochastic processes by
   spectral representation", Appl. Mech. Rev. 44(4), 191-204, 1991.
.. [2] D. Cebon, *Handbook of Vehicle-Road Interaction*, Swets & Zeitlinger, 1999, ch. 2.
.. [3] X. Liu, H. Wang, Y. Shan, T. He, "Construction of road roughness in left
   and right wheel paths based on PSD and coherence function", Mech. Syst.
   Signal Process. 60-61, 668-677, 2015.
"""

from __future__ import annotations

from typing import Callable

import numpy as np

from damperopt.roads.iso8608 import psd_band_integral

__all__ = ["line_variances", "synthesize_two_tracks"]


def line_variances(
    n_points: int, dx: float, band: tuple[float, float], gd_n0: float, waviness: float
) -> tuple[np.ndarray, np.ndarray]:
    """Spatial frequencies n_k [cycles/m] of the rfft lines and the variance [m^2] each carries.

    Parameters
    ----------
    n_points : int
        Number of profile samples N (the period is N dx).
    dx : float
        Sample spacing [m].
    band : (float, float)
        Synthesised band [cycles/m].
    gd_n0, waviness : float
        PSD parameters (:func:`roads.iso8608.psd`).
    """
    length = n_points * dx
    dn = 1.0 / length
    k = np.arange(n_points // 2 + 1)
    n_k = k * dn
    lo = np.clip(n_k - dn / 2, band[0], band[1])
    hi = np.clip(n_k + dn / 2, band[0], band[1])
    var = np.zeros_like(n_k)
    m = (hi > lo) & (k > 0)
    var[m] = psd_band_integral(lo[m], hi[m], gd_n0, waviness)
    if n_points % 2 == 0:
        var[-1] = 0.0  # the Nyquist line cannot carry a random-phase cosine
    return n_k, var


def _track(rng_phases: np.ndarray, amplitude: np.ndarray, n_points: int) -> np.ndarray:
    spec = 0.5 * n_points * amplitude * np.exp(1j * rng_phases)
    return np.fft.irfft(spec, n=n_points)


def synthesize_two_tracks(
    n_points: int,
    dx: float,
    band: tuple[float, float],
    gd_n0: float,
    waviness: float,
    coherency: Callable[[np.ndarray], np.ndarray],
    seed: int,
) -> tuple[np.ndarray, np.ndarray]:
    """Left and right profiles [m], N samples each, periodic with period N dx.

    Parameters
    ----------
    coherency : callable
        gamma(n) in [0, 1] for spatial frequency n [cycles/m].
    seed : int
        Seed of the phases; equal seeds give equal profiles.
    """
    n_k, var = line_variances(n_points, dx, band, gd_n0, waviness)
    gam = np.clip(np.asarray(coherency(n_k), dtype=float) * np.ones_like(n_k), 0.0, 1.0)
    rng = np.random.default_rng(seed)
    phases = rng.uniform(0.0, 2.0 * np.pi, size=(3, n_k.size))
    amp = np.sqrt(2.0 * var)  # a cosine of amplitude A has variance A^2 / 2
    common = _track(phases[0], amp * np.sqrt(gam), n_points)
    left = common + _track(phases[1], amp * np.sqrt(1.0 - gam), n_points)
    right = common + _track(phases[2], amp * np.sqrt(1.0 - gam), n_points)
    return left, right
