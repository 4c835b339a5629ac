"""Steps 2 and 4: each objective scenario's optimum, and the sub-grid refinement of the optima.

Refinement (grid search): each optimum moves to the vertex of the parabola through its
line's best points, and an optimum a limit stops (its neighbour on a line is better but
infeasible) moves onto that limit's boundary (:func:`optimizer.pipeline.boundary.to_boundary`),
each kept where a true evaluation confirms it (feasible and better).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Mapping

import numpy as np

from damperopt.optimizer.pipeline.boundary import to_boundary
from damperopt.optimizer.pipeline.context import JobFailed, RunContext
from damperopt.optimizer.pipeline.intervals import Lines, line
from damperopt.optimizer.pipeline.search import Searched

__all__ = ["Optima", "scenario_optima", "refine"]


@dataclass(frozen=True)
class Optima:
    """The optima of one problem.

    Attributes
    ----------
    scenario : mapping
        Objective scenario name -> (x, f): its optimum and its objective there.
    weighted : ndarray
        The recommended setting (the weighted optimum).
    pressed : mapping
        Objective scenario name -> coordinate (``axle.param``) -> (limit label, side):
        the limit its optimum sits on, stopping it from moving to the ``low`` or ``high``
        side along that coordinate.
    """

    scenario: Mapping[str, tuple[np.ndarray, float]]
    weighted: np.ndarray
    pressed: Mapping[str, Mapping[str, tuple[str, str]]] = field(default_factory=dict)


def scenario_optima(ctx: RunContext, s: Searched) -> Optima:
    """Each objective scenario's own optimum (the grid already holds them; other methods search again).

    Raises
    ------
    JobFailed
        A scenario has no feasible point.
    """
    xs = {}
    for j, sc in enumerate(ctx.objectives):
        if ctx.job.search.method != "grid":  # grid: every scenario's optimum is already on the grid
            s.method(s.evaluator, j, s.options)
        x_s, f_s = s.evaluator.best(j)
        if x_s is None:
            raise JobFailed(f"{s.label}: scenario {sc.name!r} has no feasible optimum in the search box")
        xs[sc.name] = (x_s, f_s)
    return Optima(xs, s.x)


def refine(ctx: RunContext, s: Searched, optima: Optima, lines: Lines) -> Optima:
    """Sub-grid optima (grid search): the parabola vertices along each line, and optima a limit
    stops moved onto its boundary, each kept where a true evaluation confirms it (feasible and
    better than the grid point); other methods: the scenario optima a limit stops, moved onto
    its boundary."""
    if ctx.job.search.method != "grid":  # the scenario optima onto a limit's boundary only
        xs, _, pressed = _onto_boundaries(ctx, s, optima, dict(optima.scenario), (optima.weighted, s.fun),
                                          weighted_too=False)
        return replace(optima, scenario=xs, pressed=pressed)
    names = [sc.name for sc in ctx.objectives]
    assert lines.weighted_vertex is not None  # interval_lines gives it for a grid search
    cand = np.array([lines.vertices[n] for n in names] + [lines.weighted_vertex])
    F, V, _ = s.evaluator(cand)
    xs = dict(optima.scenario)
    for j, n in enumerate(names):
        if V[j] <= 0 and F[j, j] < xs[n][1]:
            xs[n] = (cand[j].copy(), float(F[j, j]))
    x_w = lines.weighted_vertex if V[-1] <= 0 and s.evaluator.weighted(F[-1]) < s.fun else optima.weighted
    f_w = float(s.evaluator.weighted(F[-1:])[0]) if x_w is lines.weighted_vertex else s.fun
    xs, (x_w, _), pressed = _onto_boundaries(ctx, s, optima, xs, (x_w, f_w))
    return replace(optima, scenario=xs, weighted=x_w, pressed=pressed)


def _onto_boundaries(ctx: RunContext, s: Searched, optima: Optima, xs: dict, weighted: tuple,
                     weighted_too: bool = True):
    """Optima a limit stops, moved onto its boundary: along each free coordinate, where the
    line through the optimum (the interval lines, already simulated) has a better but
    infeasible neighbour. Returns the optima, the weighted optimum (moved too when
    ``weighted_too``: the grid search, whose weighted lines are simulated) and the limits
    that stop each scenario's optimum where it ends."""
    ev, problem, points = s.evaluator, s.problem, ctx.job.window.points
    free = [i for i in range(len(problem.names)) if problem.upper[i] > problem.lower[i]]
    names = [sc.name for sc in ctx.objectives]
    targets = [(j, optima.scenario[n][0]) for j, n in enumerate(names)] + ([(None, optima.weighted)] if weighted_too
                                                                          else [])
    brackets = []  # (target, coordinate, x_ok, x_bad, label, side)
    for j, x0 in targets:
        for i in free:
            grid, X = line(ev, x0, i, points)
            F, V, by = ev(X)
            f = ev.weighted(F) if j is None else F[:, j]
            k = int(np.argmin(np.abs(grid - x0[i])))
            if not V[k] <= 0:
                continue
            for nb, side in ((k - 1, "low"), (k + 1, "high")):
                if 0 <= nb < grid.size and not V[nb] <= 0 and f[nb] < f[k]:
                    brackets.append((j, i, X[k], X[nb], by[nb], side))
    pressed: dict = {}
    if not brackets:
        return xs, weighted, pressed
    B = to_boundary(ev, np.array([b[2] for b in brackets]), np.array([b[3] for b in brackets]))
    F, V, _ = ev(B)
    xs = dict(xs)
    for (j, i, x_ok, _, label, side), xb, f, v in zip(brackets, B, F, V):
        if not v <= 0:
            continue
        if j is None:
            fw = float(ev.weighted(f[None, :])[0])
            if fw < weighted[1]:
                weighted = (xb.copy(), fw)
        elif f[j] < xs[names[j]][1]:
            xs[names[j]] = (xb.copy(), float(f[j]))
    for (j, i, x_ok, _, label, side), xb in zip(brackets, B):  # the limit stops the optimum where it ends
        if j is not None and (np.array_equal(xs[names[j]][0], x_ok) or np.array_equal(xs[names[j]][0], xb)):
            pressed.setdefault(names[j], {})[problem.names[i]] = (label or "constraint", side)
    return xs, weighted, pressed
