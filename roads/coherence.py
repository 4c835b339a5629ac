"""Left/right coherence of road profiles on two parallel wheel tracks.

Model: the isotropic road surface of Dodds and Robson [1]_ (also Robson [2]_). If the
surface is statistically isotropic and every longitudinal profile has the PSD
:math:`G_d(n) \\propto n^{-w}`, the two-dimensional spectrum is
:math:`\\propto (n^2 + m^2)^{-(w+1)/2}`; integrating it against
:math:`\\cos(2\\pi m B)` over the transverse wavenumber m gives the coherency of two
tracks a distance B apart,

.. math:: \\gamma(n) = \\frac{2^{1-\\nu}}{\\Gamma(\\nu)}\\,x^{\\nu} K_{\\nu}(x),
          \\qquad x = 2\\pi n B,\\quad \\nu = w/2,

with :math:`K_\\nu` the modified Bessel function of the second kind. For w = 2 this is
Dodds and Robson's :math:`\\gamma = x K_1(x)`. The coherency is real (the
cross-spectrum has no phase), tends to 1 as n -> 0 (long waves lift both tracks
together) and falls towards 0 at wavelengths short against the track. The
magnitude-squared coherence that ``scipy.signal.coherence`` estimates is
:math:`\\gamma^2`.

Parameters of the model: the waviness w of the road's PSD and the distance B
between the wheel tracks (the vehicle's track, 1.2 m for a Formula Student car).
Measured roads are often somewhat less coherent than isotropic at short waves
(Bogsjö [3]_); the isotropic model is the standard, parameter-free reference.

References
----------
.. [1] C. J. Dodds and J. D. Robson, "The description of road surface roughness",
   J. Sound Vib. 31(2), 175-183, 1973.
.. [2] J. D. Robson, "Road surface description and vehicle response", Int. J.
   Vehicle Design 1(1), 25-35, 1979.
.. [3] K. Bogsjö, "Coherence of road roughness in left and right wheel-path",
   Vehicle System Dynamics 46(S1), 599-609, 2008.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike
from scipy.special import gamma as gamma_fn
from scipy.special import kv

__all__ = ["isotropic_coherency"]


def isotropic_coherency(n: ArrayLike, track_width: float, waviness: float = 2.0) -> np.ndarray:
    """Coherency gamma(n) [-] of two tracks ``track_width`` apart on an isotropic road.

    Parameters
    ----------
    n : array_like
        Spatial frequency [cycles/m], >= 0.
    track_width : float
        Distance between the wheel tracks B [m], > 0.
    waviness : float
        PSD exponent w [-], > 0.

    Returns
    -------
    numpy.ndarray
        Real coherency in [0, 1]; 1 at n = 0. Square it for the magnitude-squared coherence.
    """
    n = np.asarray(n, dtype=float)
    nu = 0.5 * float(waviness)
    x = 2.0 * np.pi * n * float(track_width)
    out = np.ones_like(x)
    pos = x > 0
    xp = x[pos]
    # For large x, K_nu underflows; the product is then 0 to double precision.
    with np.errstate(under="ignore"):
        val = (2.0 ** (1.0 - nu) / gamma_fn(nu)) * xp**nu * kv(nu, xp)
    out[pos] = np.where(np.isfinite(val), val, 0.0)
    return np.clip(out, 0.0, 1.0)
