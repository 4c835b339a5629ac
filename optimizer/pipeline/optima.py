"""Steps 2 and 4: each objective scenario's optimum, and the sub-grid refinement of the optima."""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Mapping

import numpy as np

from damperopt.optimizer.pipeline.context import JobFailed, RunContext
from damperopt.optimizer.pipeline.intervals import Lines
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
    """

    scenario: Mapping[str, tuple[np.ndarray, float]]
    weighted: np.ndarray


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
    """Sub-grid optima (grid search): the parabola vertices along each line, kept where a true
    evaluation confirms them (feasible and better than the grid point); other methods: unchanged."""
    if ctx.job.search.method != "grid":
        return optima
    names = [sc.name for sc in ctx.objectives]
    assert lines.weighted_vertex is not None  # interval_lines gives it for a grid search
    cand = np.array([lines.vertices[n] for n in names] + [lines.weighted_vertex])
    F, V, _ = s.evaluator(cand)
    xs = dict(optima.scenario)
    for j, n in enumerate(names):
        if V[j] <= 0 and F[j, j] < xs[n][1]:
            xs[n] = (cand[j].copy(), float(F[j, j]))
    x_w = lines.weighted_vertex if V[-1] <= 0 and s.evaluator.weighted(F[-1]) < s.fun else optima.weighted
    return replace(optima, scenario=xs, weighted=x_w)
