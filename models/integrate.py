"""Batched fixed-step time integration of ride models.

Method
------
Each model is split into a linear part ``x' = A x + B u + E r`` and a residual
force ``r(x, u)`` (damper law minus its linear reference, bump stop, tyre
lift-off). One step of length h is

.. math::
    x_{k+1} = \\Phi x_k + \\Gamma_u u_k + \\Gamma_r r(x_k, u_k),\\quad
    [\\Phi\\ \\Gamma_u\\ \\Gamma_r] = [I\\ 0\\ 0]\\,
    \\exp\\!\\left(h\\begin{bmatrix}A & B & E\\\\ 0 & 0 & 0\\end{bmatrix}\\right)

(exact discretisation with the inputs held over the step). The road input u is
the road velocity ``(z_r[k+1] - z_r[k]) / h``, constant over the step, so the
linear part is integrated *exactly* for a road that is linear between samples:
no stability limit and no error from the stiff tyre mode, at any step.

Error and step-size rule: only the residual force is held at its start-of-step
value (first order). It acts like a stiffness or damping of size ``omega_nl``
(tyre rate over unsprung mass when the tyre is off the ground, bump-stop rate at
the wheel over unsprung mass, the damper law's departure from its linear
reference over unsprung mass), which gives a relative error of order
``h * omega_nl / 2`` in the residual's effect. Held explicitly, a stiffness-like
residual adds a spurious growth rate of about ``h * omega_nl**2 / 4`` [1/s] that the
model's own damping must absorb (it does for short contacts such as lift-off and
bump-stop strikes), and the step becomes useless beyond ``h * omega_nl ~ 2``. The rule used: ``h <= 0.2 / omega_nl`` is recommended
(:func:`models.ride.step_rule`), ``h > 2 / omega_nl`` is rejected, and a run that
diverges or turns non-finite raises :class:`~damperopt.errors.SimulationDiverged`
with one suggested step (:func:`models.core.suggested_step`). For a Formula Student
corner (kt 124.5 kN/m, mu 8.5 kg) the rule gives 1.6 ms; 1 ms is the default.

All arrays are shaped ``(batch, ...)``. The time loop of every model is the compiled
one of :mod:`models.core`; :func:`integrate` here is the NumPy loop for a residual
written in Python, in chunks whose states are handed to a callback.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from damperopt.errors import InputError
from damperopt.models.core import diverged

__all__ = ["Discrete", "discretise", "integrate"]


@dataclass(frozen=True)
class Discrete:
    """Exact zero-order-hold discretisation of ``x' = A x + B u + E r``.

    Attributes
    ----------
    step : float
        [s]
    Phi : ndarray (batch, n, n)
    Gu : ndarray (batch, n, m)
    Gr : ndarray (batch, n, q)
    """

    step: float
    Phi: np.ndarray
    Gu: np.ndarray
    Gr: np.ndarray


def expm_batch(M: np.ndarray) -> np.ndarray:
    """Matrix exponential of a batch of small matrices (..., k, k).

    Scaling and squaring with a degree-18 Taylor polynomial: the batch is scaled by
    2^-s so that every member's 1-norm is <= 1/2 (truncation error below
    0.5^19/19! ~ 2e-23, i.e. round-off), the polynomial is evaluated by Horner's
    rule with batched matrix products and squared s times. For one matrix it
    agrees with :func:`scipy.linalg.expm` to round-off (tested); for a batch it is
    one vectorised computation instead of one Pade evaluation per member.
    """
    M = np.asarray(M, float)
    if M.ndim == 2:
        return scipy.linalg.expm(M)
    norm = float(np.max(np.abs(M).sum(axis=-2))) if M.size else 0.0
    s = max(0, int(np.ceil(np.log2(norm / 0.5)))) if norm > 0.5 else 0
    X = M / 2.0**s
    eye = np.broadcast_to(np.eye(M.shape[-1]), M.shape)
    E = eye + X / 18.0
    for k in range(17, 0, -1):
        E = eye + (X @ E) / k
    for _ in range(s):
        E = E @ E
    return E


def discretise(A, B, E, step: float) -> Discrete:
    """Exact discretisation by the matrix exponential of the augmented matrix.

    Parameters
    ----------
    A : ndarray (batch, n, n)
    B : ndarray (batch, n, m)
    E : ndarray (batch, n, q)
    step : float
        Time step h [s].
    """
    if not (np.isfinite(step) and step > 0):
        raise InputError(f"step = {step!r}: must be > 0 [s]", field="step")
    A = np.asarray(A, float)
    nb, n, m, q = A.shape[0], A.shape[1], B.shape[-1], E.shape[-1]
    M = np.zeros((nb, n + m + q, n + m + q))
    M[:, :n, :n] = A
    M[:, :n, n:n + m] = B
    M[:, :n, n + m:] = E
    X = expm_batch(M * step)
    return Discrete(step, X[:, :n, :n].copy(), X[:, :n, n:n + m].copy(), X[:, :n, n + m:].copy())


def integrate(disc: Discrete, x0, road_velocity, residual, on_chunk, chunk: int = 500,
              limit: float = 1.0e3, suggest_step: float | None = None):
    """Integrate a batch with a residual written in Python (NumPy loop).

    The models step through the compiled core (:func:`models.core.run`); this loop
    remains for residuals the core does not know (a damper law evaluated by its own
    ``force`` every step, ``simulate(..., tabulate=False)``), with the same step
    rule and the same divergence check (:func:`models.core.diverged`).

    Internally the batch is the *last* axis (structure of arrays), so every state
    is a contiguous row and one step costs a handful of vector operations.

    Parameters
    ----------
    disc : Discrete
    x0 : ndarray (batch, n)
        Initial state.
    road_velocity : ndarray (steps, m) or (steps, batch, m)
        Input held over each step [m/s].
    residual : callable
        ``residual(x, u) -> (r, aux)`` with ``x`` (n, batch), ``u`` (m, batch or 1):
        the residual forces ``r`` (q, batch) at the start of a step and any
        auxiliary outputs ``aux`` (a, batch) worth keeping (damper velocity, tyre load).
    on_chunk : callable
        ``on_chunk(k0, Z, AUX)`` with ``Z`` (T, n+m+q, batch) = states, inputs and
        residual forces at the start of steps ``k0 .. k0+T-1`` and ``AUX`` (T, a, batch).
    chunk : int
        Steps per chunk.
    limit : float
        A state beyond this magnitude counts as divergence.
    suggest_step : float, optional
        The step rule's recommended step [s] (the suggestion on divergence, see
        :func:`models.core.suggested_step`).

    Returns
    -------
    ndarray (batch, n)
        The final state.

    Raises
    ------
    InputError
        If the run diverges or turns non-finite (step too large).
    """
    x = np.ascontiguousarray(np.asarray(x0, float).T)  # (n, B)
    n, nb = x.shape
    u_all = np.asarray(road_velocity, float)
    steps = u_all.shape[0]
    u_all = u_all[:, :, None] if u_all.ndim == 2 else np.swapaxes(u_all, 1, 2)  # (steps, m, B or 1)
    m = u_all.shape[1]
    q = disc.Gr.shape[-1]
    K = n + m + q
    Mt = np.ascontiguousarray(np.concatenate([disc.Phi, disc.Gu, disc.Gr], axis=-1).transpose(1, 2, 0))
    prod = np.empty((n, K, nb))
    Z = np.empty((chunk, K, nb))
    AUX = None
    with np.errstate(over="ignore", invalid="ignore"):
        for k0 in range(0, steps, chunk):
            T = min(chunk, steps - k0)
            for j in range(T):
                z = Z[j]
                z[:n] = x
                z[n:n + m] = u_all[k0 + j]
                r, aux = residual(x, z[n:n + m])
                z[n + m:] = r
                if AUX is None:
                    AUX = np.empty((chunk, aux.shape[0], nb))
                AUX[j] = aux
                np.multiply(Mt, z[None], out=prod)
                x = prod.sum(axis=1)
            if not np.all(np.isfinite(x)) or np.max(np.abs(x)) > limit or not np.all(np.isfinite(Z[:T])):
                raise diverged((k0 + T) * disc.step, disc.step, suggest_step)
            on_chunk(k0, Z[:T], AUX[:T])
    return np.ascontiguousarray(x.T)
