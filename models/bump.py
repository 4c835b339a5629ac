"""Transient response metrics of the sprung mass after steps and bumps.

Definitions (the half-car smart-damper thesis and docs/scenarios.md):

- ``settling_time`` [s]: from the start of the input until the response stays
  within +-2 % (``tolerance``) of its final value; the band is 2 % of the step
  height for a step, of the peak excursion for a bump (whose final value is the
  initial one);
- ``peak_overshoot`` [-]: (peak - final) / step height for a step, in the
  direction of the step; for a bump, peak excursion / bump height;
- a road whose final level differs from the initial one by less than
  :data:`STEP_SHARE` of the response's excursion counts as level (a bump), so
  round-off residue is never taken for a step;
- ``steady_state_error`` [m]: final value (mean of the last ``tail`` share of the
  record) minus the target (the road height the wheels end on).

References
----------
.. [1] K. Ogata, *Modern Control Engineering*, 5th ed., Prentice Hall, 2010, section 5-3.
.. [2] Half-car smart-damper thesis (docs/references.md), chapter 6: settling time after a
   0.1 m front step and a 0.34 m x 0.06 m half-sine bump.
"""

from __future__ import annotations

import numpy as np

from damperopt.errors import InputError

__all__ = ["response_metrics", "STEP_SHARE"]

#: A target differing from the initial value by less than this share of the response's
#: largest excursion (or of the bump height) is the same level, not a step [-].
STEP_SHARE = 1.0e-6


def response_metrics(t, x, target: float, initial: float = 0.0, t_start: float = 0.0,
                     height: float | None = None, tolerance: float = 0.02, tail: float = 0.05) -> dict:
    """Settling time, peak overshoot and steady-state error of a response.

    Parameters
    ----------
    t : array_like (n,)
        Time [s].
    x : array_like (n,) or (n, batch)
        Response (sprung-mass displacement) [m].
    target : float
        Final road height, the response's static target [m].
    initial : float
        Value before the input [m].
    t_start : float
        When the input starts [s].
    height : float, optional
        Bump height [m] for a bump (target == initial); default: the peak excursion.
    tolerance : float
        Settling band as a share of the step (or peak) [-].
    tail : float
        Share of the record averaged for the final value [-].

    Returns
    -------
    dict
        ``settling_time`` [s] (inf if never settled), ``peak_overshoot`` [-],
        ``steady_state_error`` [m], ``peak`` [m], ``final`` [m].
    """
    t = np.asarray(t, float)
    x = np.asarray(x, float)
    if x.ndim == 1:
        x = x[:, None]
    if t.ndim != 1 or t.size != x.shape[0] or t.size < 10:
        raise InputError("response: t and x need the same length (at least 10 samples)")
    n_tail = max(int(round(tail * t.size)), 1)
    final = x[-n_tail:].mean(axis=0)
    step = target - initial
    after = t >= t_start
    dev = x - initial
    # a step only when it is a visible share of the response: a road that returns to its
    # level leaves round-off residue (~1e-11 m after interpolation), never a step
    excursion = float(np.max(np.abs(dev[after]))) if after.any() else 0.0
    if abs(step) > STEP_SHARE * max(excursion, abs(height or 0.0)):
        sign = np.sign(step)
        peak = initial + sign * np.max(sign * dev[after], axis=0)
        overshoot = (peak - final) * sign / abs(step)
        band = tolerance * abs(step)
    else:
        k = np.argmax(np.abs(dev[after]), axis=0)
        peak = initial + dev[after][k, np.arange(x.shape[1])]
        ref = abs(height) if height else np.abs(peak - initial)
        overshoot = np.abs(peak - initial) / ref
        band = tolerance * np.abs(peak - initial)
    outside = np.abs(x - final) > band
    settling = np.empty(x.shape[1])
    for b in range(x.shape[1]):
        idx = np.nonzero(outside[:, b] & after)[0]
        if idx.size == 0:
            settling[b] = 0.0
        elif idx[-1] >= t.size - n_tail:
            settling[b] = np.inf
        else:
            settling[b] = t[idx[-1] + 1] - t_start
    return {"settling_time": settling, "peak_overshoot": np.asarray(overshoot, float),
            "steady_state_error": final - target, "peak": np.asarray(peak, float), "final": final}
