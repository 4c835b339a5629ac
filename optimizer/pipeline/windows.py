"""Step 5: each axle's window: the envelope of the scenario optima, shrunk to its feasible part.

The feasibility lines of every axle and parameter (the others at the recommended
setting, clipped into the envelope) are simulated first in one batch;
:func:`optimizer.windows.shrink_to_feasible`'s own calls then hit the evaluator's memory.
"""

from __future__ import annotations

import numpy as np

from damperopt.optimizer.pipeline.boundary import to_boundary
from damperopt.optimizer.pipeline.context import RunContext
from damperopt.optimizer.pipeline.optima import Optima
from damperopt.optimizer.pipeline.search import Searched
from damperopt.optimizer.result import SEARCH_BOUND
from damperopt.optimizer.windows import AxleWindow, envelope, mark_search_bounds, shrink_to_feasible

__all__ = ["windows"]


def _feasibility_rows(ctx: RunContext, s: Searched, optima: Optima) -> list[np.ndarray]:
    problem, x_w, points = s.problem, optima.weighted, ctx.job.window.points
    rows = []
    for a in problem.axles:
        env = envelope({n: problem.split(x)[a] for n, (x, _) in optima.scenario.items()})
        for p_name, (lo, hi) in env.params.items():
            if hi <= lo:
                continue
            k = problem.names.index(f"{a}.{p_name}")
            anchor = np.clip(x_w, problem.lower, problem.upper)
            anchor[k] = np.clip(x_w[k], lo, hi)
            g = np.unique(np.concatenate([np.linspace(lo, hi, points), [anchor[k]]]))
            for i_other, n_other in enumerate(problem.names):  # others at the anchor, clipped into the window
                a2, p2 = n_other.split(".", 1)
                if a2 == a and p2 in env.params and i_other != k:
                    anchor[i_other] = np.clip(x_w[i_other], *env.params[p2])
            X = np.tile(anchor, (g.size, 1))
            X[:, k] = g
            rows.append(X)
    return rows


def _pressed(w: AxleWindow, optima: Optima, axle: str) -> AxleWindow:
    """The envelope with each end set by a scenario optimum that a limit stops on that side
    naming the limit instead (the limit, not the scenario's own optimum, decides the end)."""
    bound_by = {p: list(v) for p, v in w.bound_by.items()}
    for p, ends in bound_by.items():
        for k, side in enumerate(("low", "high")):
            label, at = optima.pressed.get(ends[k], {}).get(f"{axle}.{p}", (None, None))
            if label is not None and at == side:
                ends[k] = label
    return AxleWindow(dict(w.params), bound_by)


def windows(ctx: RunContext, s: Searched, optima: Optima) -> dict[str, AxleWindow]:
    """The window of each axle of the problem, ``bound_by`` naming the scenario or the
    constraint that sets each end, or ``search_bound`` for an end on its search bound."""
    problem, ev, x_w = s.problem, s.evaluator, optima.weighted
    pre = _feasibility_rows(ctx, s, optima)
    if pre:
        ev(np.vstack(pre))
    out = {}
    recommended = problem.split(x_w)
    for a in problem.axles:
        w = _pressed(envelope({n: problem.split(x)[a] for n, (x, _) in optima.scenario.items()}), optima, a)
        free = {p: b for p, b in w.params.items()
                if ctx.job.search.parameters[p][1] > ctx.job.search.parameters[p][0]}

        def feasible(cands, a=a):
            X = np.array([[c.get(n.split(".", 1)[1], x_w[k]) if n.startswith(a + ".") else x_w[k]
                           for k, n in enumerate(problem.names)] for c in cands])
            _, V, by = ev(X)
            return [(bool(v <= 0), b) for v, b in zip(V, by)]

        def edge(ok, bad, p, a=a):
            X = np.array([[c.get(n.split(".", 1)[1], x_w[k]) if n.startswith(a + ".") else x_w[k]
                           for k, n in enumerate(problem.names)] for c in (ok, bad)])
            return to_boundary(ev, X[:1], X[1:])[0, problem.names.index(f"{a}.{p}")]

        shrunk = shrink_to_feasible(AxleWindow(free, {p: w.bound_by[p] for p in free}), recommended[a], feasible,
                                    points=ctx.job.window.points, edge=edge)
        out[a] = mark_search_bounds(AxleWindow({**w.params, **shrunk.params}, {**w.bound_by, **shrunk.bound_by}),
                                    ctx.job.search.parameters, SEARCH_BOUND)
    return out
