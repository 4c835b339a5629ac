"""Where a limit cuts a line: the feasible side of a bracket moved onto the limit's boundary.

A line point that is feasible and its neighbour that is not bracket the place where
the first limit crosses its bound. :func:`to_boundary` closes every bracket of a batch
at once by the Illinois variant of regula falsi on the largest signed excess of the
job's limits (:func:`optimizer.evaluate.limit_excess`), one evaluator batch per
iteration, and returns the feasible end of each bracket: a point that meets every
limit, as close to the boundary as the iterations get (superlinear for a smooth
excess; a limit with no number, e.g. a diverged run, falls back to bisection).
"""

from __future__ import annotations

import numpy as np

from damperopt.optimizer.search import Evaluator

__all__ = ["to_boundary", "largest_excess", "BOUNDARY_ITERATIONS"]

#: Regula-falsi iterations per bracket (one evaluation each).
BOUNDARY_ITERATIONS = 6


def largest_excess(ev: Evaluator, X: np.ndarray, mask: np.ndarray | None = None) -> np.ndarray:
    """The largest signed normalised excess over the job's limits (those of ``mask`` (n, n_limits)
    when given) at rows of X: +inf where one is not a number, -inf where there is none."""
    E = ev.excess(X)
    if E.shape[1] == 0:
        return np.full(E.shape[0], -np.inf)
    if mask is not None:
        E = np.where(mask, E, -np.inf)
    return np.where(np.isnan(E).any(axis=1), np.inf, E.max(axis=1))


def to_boundary(ev: Evaluator, x_ok: np.ndarray, x_bad: np.ndarray,
                iterations: int = BOUNDARY_ITERATIONS) -> np.ndarray:
    """Move each feasible ``x_ok`` towards its infeasible ``x_bad`` onto the first limit's boundary.

    The interpolated excess is the largest over the limits violated at ``x_bad`` (a
    limit far inside its bound elsewhere does not flatten it); where that excess is 0
    at the feasible end (an outcome such as sliding, 0 or 1) the bracket is bisected.

    Parameters
    ----------
    ev : Evaluator
        The problem's evaluator (points are remembered; the brackets' ends cost nothing).
    x_ok, x_bad : ndarray (n, d)
        Feasible and infeasible ends of each bracket.
    iterations : int

    Returns
    -------
    ndarray (n, d)
        The feasible end of each bracket after the iterations (``x_ok`` itself where
        nothing better was found).
    """
    x_ok, x_bad = np.atleast_2d(np.asarray(x_ok, float)), np.atleast_2d(np.asarray(x_bad, float))
    n = x_ok.shape[0]
    if n == 0:
        return x_ok
    E_bad = ev.excess(x_bad)
    mask = ~(E_bad <= 0)  # the limits violated (or not a number) at the infeasible end
    t_ok, t_bad = np.zeros(n), np.ones(n)
    g_ok, g_bad = np.minimum(largest_excess(ev, x_ok, mask), 0.0), largest_excess(ev, x_bad, mask)
    side = np.zeros(n, int)  # which end moved last: +1 ok, -1 bad (Illinois halving)
    for _ in range(iterations):
        secant = np.isfinite(g_bad) & (g_bad > 0) & (g_ok < 0)
        frac = np.where(secant, g_ok / np.where(secant, g_ok - g_bad, -1.0), 0.5)
        frac = np.clip(frac, 0.02, 0.98)  # always strictly inside the bracket
        t = t_ok + frac * (t_bad - t_ok)
        X = x_ok + t[:, None] * (x_bad - x_ok)
        _, V, _ = ev(X)
        g = largest_excess(ev, X, mask)
        ok = V <= 0
        # Illinois: halve the excess of the end that stays, when the same end stayed last time
        g_bad = np.where(ok & (side == 1), g_bad / 2, g_bad)
        g_ok = np.where(~ok & (side == -1), g_ok / 2, g_ok)
        t_ok, g_ok = np.where(ok, t, t_ok), np.where(ok, np.minimum(g, 0.0), g_ok)
        t_bad, g_bad = np.where(ok, t_bad, t), np.where(ok, g_bad, g)
        side = np.where(ok, 1, -1)
    return x_ok + t_ok[:, None] * (x_bad - x_ok)
