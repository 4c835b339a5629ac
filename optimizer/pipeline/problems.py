"""One search problem through steps 1-5, and the problems of a job collected into one set of optima."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping, Sequence

import numpy as np

from damperopt.optimizer.evaluate import Problem
from damperopt.optimizer.pipeline.context import RunContext
from damperopt.optimizer.pipeline.intervals import interval_lines
from damperopt.optimizer.pipeline.optima import refine, scenario_optima
from damperopt.optimizer.pipeline.search import search
from damperopt.optimizer.pipeline.windows import windows
from damperopt.optimizer.result import SearchInfo
from damperopt.optimizer.windows import AxleWindow

__all__ = ["ProblemResult", "JobOptima", "solve_problem", "collect", "binding_limits"]

Values = Mapping[str, Mapping[str, float]]  # axle -> parameter -> value


@dataclass(frozen=True)
class ProblemResult:
    """Steps 1-5 of one problem, as values per axle.

    Attributes
    ----------
    label : str
    info : SearchInfo
    optimum : mapping
        The recommended setting of the problem's axles.
    scenario_optima : mapping
        Scenario -> its optimum on the problem's axles.
    intervals : mapping
        Scenario -> axle -> param -> (low, high).
    lines : mapping
        ``axle.param`` -> scenario -> (grid, objective, feasible), for the plots.
    windows : mapping
        Axle -> its window.
    evaluations : int
        Parameter sets simulated for the problem.
    binding : mapping
        Limit label -> whether it is violated at some point the problem's search evaluated.
    """

    label: str
    info: SearchInfo
    optimum: Values
    scenario_optima: Mapping[str, Values]
    intervals: Mapping[str, Mapping[str, Mapping[str, tuple[float, float]]]]
    lines: Mapping[str, Mapping[str, tuple]]
    windows: Mapping[str, AxleWindow]
    evaluations: int
    binding: Mapping[str, bool] = field(default_factory=dict)


def binding_limits(ev) -> dict[str, bool]:
    """Limit label -> violated (or not a number) at some point of the evaluator's history."""
    E = ev.excess_history()
    return {lab: bool(E.shape[0] and np.any(~(E[:, k] <= 0))) for k, lab in enumerate(ev.limits)}


def solve_problem(ctx: RunContext, problem: Problem) -> ProblemResult:
    """search -> scenario optima -> interval lines -> refinement -> windows, for one problem."""
    searched = search(ctx, problem)
    optima = scenario_optima(ctx, searched)
    lines = interval_lines(ctx, searched, optima)
    optima = refine(ctx, searched, optima, lines)
    wins = windows(ctx, searched, optima)
    return ProblemResult(
        label=searched.label, info=searched.info, optimum=problem.split(optima.weighted),
        scenario_optima={n: problem.split(x) for n, (x, _) in optima.scenario.items()},
        intervals=lines.intervals, lines=lines.lines, windows=wins, evaluations=searched.evaluator.nfev,
        binding=binding_limits(searched.evaluator))


@dataclass(frozen=True)
class JobOptima:
    """Every problem of a job, per axle (each axle belongs to one problem).

    Attributes
    ----------
    search : mapping
        Problem label -> how its search went.
    optimum : mapping
        Axle -> parameter -> value of the recommended setting (``{}`` for an axle not searched).
    scenario_optima, intervals : mapping
        Scenario -> axle -> ... (as in :class:`ProblemResult`).
    lines : mapping
    windows : mapping
        Searched axle -> its window.
    evaluations : int
    binding : mapping
        Limit label -> violated at some point any problem's search evaluated.
    """

    search: Mapping[str, SearchInfo]
    optimum: Values
    scenario_optima: Mapping[str, Values]
    intervals: Mapping[str, Mapping[str, Mapping[str, tuple[float, float]]]]
    lines: Mapping[str, Mapping[str, tuple]]
    windows: Mapping[str, AxleWindow]
    evaluations: int
    binding: Mapping[str, bool] = field(default_factory=dict)


def collect(ctx: RunContext, results: Sequence[ProblemResult]) -> JobOptima:
    """Merge the problems' results (their axles are disjoint)."""
    optimum: dict = {a: {} for a in ("front", "rear")}
    per_sc: dict = {s.name: {} for s in ctx.objectives}
    intervals: dict = {s.name: {} for s in ctx.objectives}
    lines: dict = {}
    wins: dict = {}
    binding: dict = {}
    for r in results:
        for lab, b in r.binding.items():
            binding[lab] = binding.get(lab, False) or b
        for a, vals in r.optimum.items():
            optimum[a].update(vals)
        for n, opt_by_axle in r.scenario_optima.items():
            for a, vals in opt_by_axle.items():
                per_sc[n].setdefault(a, {}).update(vals)
        for n, int_by_axle in r.intervals.items():
            for a, ranges in int_by_axle.items():
                intervals[n].setdefault(a, {}).update(ranges)
        for p, by_sc in r.lines.items():
            lines.setdefault(p, {}).update(by_sc)
        wins.update(r.windows)
    return JobOptima({r.label: r.info for r in results}, optimum, per_sc, intervals, lines, wins,
                     sum(r.evaluations for r in results), binding)
