"""Statistical (equivalent) linearisation of nonlinear dampers for fast RMS.

For a damper law F(v) driven by a zero-mean Gaussian damper velocity of standard
deviation sigma, the linear coefficient that minimises the mean-square error of
``F(v) - c v`` is

.. math::
    c_{eq} = \\frac{E[v F(v)]}{\\sigma^2} = E[F'(v)]

(Gaussian closure). The RMS of the equivalent linear model gives sigma, which
gives c_eq: the two are iterated to a fixed point, all corners and batch members
at once. E[v F(v)] is taken by Gauss-Hermite quadrature over the damper law
itself (any law of :class:`~models.dampers.DamperBatch`). The static offset (gas
force) and the mean shift of an asymmetric law (jacking) do not enter the RMS in
this approximation; bump stops and tyre lift-off are not represented.

References
----------
.. [1] J. B. Roberts and P. D. Spanos, *Random Vibration and Statistical
   Linearization*, Wiley, 1990, ch. 5.
.. [2] A. G. Thompson, "Design of active suspensions", Proc. IMechE 185 (1970),
   and the quarter-car equivalent-damping literature that follows it.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from damperopt.models.linear import lyapunov_rms, spectral_rms
from damperopt.models.ride import OUTPUT_KINDS, RideModel, state_space
from damperopt.errors import InputError

__all__ = ["EquivalentResult", "equivalent_damping", "equivalent_linearisation"]

_X, _W = np.polynomial.hermite.hermgauss(40)


def equivalent_damping(damper, sigma) -> np.ndarray:
    """Gaussian equivalent damping coefficient :math:`E[vF(v)]/\\sigma^2` [N s/m].

    Parameters
    ----------
    damper : object
        Damper law with ``force(v)`` over a batch, v (batch, n) [m/s].
    sigma : ndarray (batch,)
        Standard deviation of the damper velocity [m/s], > 0.
    """
    sigma = np.asarray(sigma, float)
    v = np.sqrt(2.0) * sigma[:, None] * _X[None, :]
    F = np.asarray(damper.force(v), float)
    return (F * v * _W).sum(axis=-1) / np.sqrt(np.pi) / sigma**2


@dataclass(frozen=True)
class EquivalentResult:
    """Result of :func:`equivalent_linearisation`.

    Attributes
    ----------
    damping : ndarray (batch, nc)
        Equivalent damper coefficients [N s/m].
    rms : ndarray (batch, p)
        RMS of every output of the equivalent linear model.
    output_names : tuple of str
    iterations : int
    converged : bool
    """

    damping: np.ndarray
    rms: np.ndarray
    output_names: tuple
    iterations: int
    converged: bool

    def get(self, kind: str, corner: str) -> np.ndarray:
        """RMS of output ``kind`` (``fz``, ``body_acc``...) at ``corner``, shape (batch,)."""
        return self.rms[:, self.output_names.index(f"{kind}_{corner}")]


def equivalent_linearisation(model: RideModel, intensity=None, psd=None, band=None, coherence=None,
                             tol: float = 1e-4, max_iter: int = 50) -> EquivalentResult:
    """RMS of a ride model with nonlinear dampers by statistical linearisation.

    Parameters
    ----------
    model : RideModel
        With a damper law (``model.damper``).
    intensity : float, optional
        White road-velocity intensity [m^2/s] (w = 2; exact Lyapunov RMS).
    psd, band, coherence : optional
        Road-velocity PSD callable, band [Hz] and input coherence for
        :func:`models.linear.spectral_rms` (any waviness).
    tol : float
        Relative change of c_eq at convergence.

    Returns
    -------
    EquivalentResult
    """
    if model.damper is None:
        raise InputError("equivalent_linearisation: the model has no damper law to linearise")
    if (intensity is None) == (psd is None):
        raise InputError("equivalent_linearisation: give either intensity (w = 2) or psd and band")
    nb, nc = model.batch, model.n_corners
    c = np.array(model.damping, float)
    no = len(OUTPUT_KINDS)
    converged = False
    for it in range(1, max_iter + 1):
        lin_model = dataclasses.replace(model, damping=c, damper=None)
        lin, _ = state_space(lin_model)
        if intensity is not None:
            rms = lyapunov_rms(lin, intensity)
        else:
            rms = spectral_rms(lin, psd, band, coherence=coherence)
        sigma = np.maximum(rms[:, 1::no], 1e-9)  # damper velocity RMS per corner
        c_new = equivalent_damping(model.damper, sigma.reshape(-1)).reshape(nb, nc)
        change = np.max(np.abs(c_new - c) / np.maximum(c_new, 1e-9))
        c = c_new
        if change < tol:
            converged = True
            break
    lin, _ = state_space(dataclasses.replace(model, damping=c, damper=None))
    rms = lyapunov_rms(lin, intensity) if intensity is not None else spectral_rms(lin, psd, band, coherence=coherence)
    return EquivalentResult(c, rms, lin.output_names, it, converged)
