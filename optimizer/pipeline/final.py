"""Steps 6 and 7: the final batch (baseline, recommendation, each scenario's optimum on every
scenario), and the constraints: each constraint scenario at the recommended setting, and every
limit of the job at the recommendation and at the corners of each searched axle's window."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from damperopt.models.scenario_registry import ScenarioRun
from damperopt.models.vehicle import Vehicle
from damperopt.optimizer.evaluate import LimitTerm, evaluator_json, limit_terms, vehicle_with, violations
from damperopt.optimizer.pipeline.context import RunContext
from damperopt.optimizer.pipeline.problems import JobOptima
from damperopt.optimizer.result import ConstraintResult, LimitAt, LimitResult
from damperopt.optimizer.windows import box_corners

__all__ = ["FinalRuns", "final_batch", "constraints", "Constraints", "ACTIVE_MARGIN"]

#: A limit whose margin at the recommendation is at most this is active [-].
ACTIVE_MARGIN = 0.01


@dataclass(frozen=True)
class FinalRuns:
    """One batch on every scenario of the job: member 0 the baseline, 1 the recommendation,
    2 + j objective scenario j's optimum.

    Attributes
    ----------
    recommended : Vehicle
    scenario_vehicles : tuple of Vehicle
    objectives : ndarray (2 + n_objectives, n_objectives)
        Each member's objective on each objective scenario.
    runs : tuple of ScenarioRun
        Per scenario of the job (job order), the whole batch (with traces of the steer runs).
    """

    recommended: Vehicle
    scenario_vehicles: tuple[Vehicle, ...]
    objectives: np.ndarray
    runs: tuple[ScenarioRun, ...]

    @property
    def size(self) -> int:
        return 2 + len(self.scenario_vehicles)

    def member(self, i: int) -> tuple[ScenarioRun, ...]:
        """Member ``i``'s run of every scenario."""
        return tuple(r.member(i) for r in self.runs)


def final_batch(ctx: RunContext, optima: JobOptima) -> FinalRuns:
    """Simulate the baseline, the recommendation and each scenario's optimum on every scenario."""
    searched = list(ctx.job.search.axles)
    model = ctx.job.search.damper_model
    rec = vehicle_with(ctx.base, {a: dict(optima.optimum[a]) for a in searched}, model)
    scen = tuple(vehicle_with(ctx.base, {a: dict(v) for a, v in optima.scenario_optima[s.name].items()}, model)
                 for s in ctx.objectives)
    ev, runs = evaluator_json(ctx.job, ctx.memory)([ctx.base, rec, *scen], searched, traces=True)
    return FinalRuns(rec, scen, ev.objectives, tuple(runs))


@dataclass(frozen=True)
class Constraints:
    """The constraints step's output.

    Attributes
    ----------
    scenarios : dict
        Constraint scenario name -> its figures at the recommendation.
    limits : list of LimitResult
        Every limit of the job (job order of scenarios, then of limits).
    evaluations : int
        Parameter sets simulated for the corners.
    """

    scenarios: dict[str, ConstraintResult]
    limits: list[LimitResult]
    evaluations: int


def _at(terms: list[LimitTerm], i: int, **where) -> LimitAt:
    """The term of a label nearest its limit (largest excess; NaN first) at batch member i."""
    t = max(terms, key=lambda t: np.inf if np.isnan(t.excess[i]) else t.excess[i])
    return LimitAt(value=float(t.value[i]), bound=float(t.bound[i]), margin=-float(t.excess[i]), **where)


def _terms_by_label(ctx: RunContext, runs, vehicles) -> dict[str, list[LimitTerm]]:
    out: dict[str, list[LimitTerm]] = {}
    for s, r in zip(ctx.job.scenarios, runs):
        for t in limit_terms(ctx.job, s, r, vehicles):
            out.setdefault(t.label, []).append(t)
    return out


def _window_corners(ctx: RunContext, optima: JobOptima) -> list[tuple[str, dict[str, float]]]:
    """(axle, corner) of each searched axle's window, its searched parameters only."""
    out: list[tuple[str, dict[str, float]]] = []
    for a in ctx.job.search.axles:
        win = optima.windows[a].params
        out.extend((a, c) for c in box_corners({p: win[p] for p in ctx.job.search.parameters if p in win}))
    return out


def constraints(ctx: RunContext, optima: JobOptima, final: FinalRuns) -> Constraints:
    """Each constraint scenario at the recommended setting (feasible, the worst violated limit,
    its ISO 7401 figures and peak travel per wheel), and every limit of the job at the
    recommendation and at the corners of each searched axle's window (the other axles at the
    recommendation): value, limit, margin; active (it cuts a window edge, or the margin at the
    recommendation is at most :data:`ACTIVE_MARGIN`) and binding (violated somewhere the search
    evaluated)."""
    job = ctx.job
    rec = final.member(1)
    out = {}
    for k, s in enumerate(job.scenarios):
        if s.role != "constraint":
            continue
        r = rec[k]
        ex, what = violations(job, s, r, [final.recommended])[0]
        entry: dict = {"feasible": bool(ex <= 0), "violated": what}
        if r.step_steer is not None:
            ss = r.step_steer
            entry.update({"yaw_overshoot": float(ss["yaw_rate"]["overshoot"][0]),
                          "yaw_response_time": float(ss["yaw_rate"]["response_time"][0]),
                          "ay_overshoot": float(ss["lateral_acceleration"]["overshoot"][0])})
        if "travel_peak" in r:
            entry["travel_peak"] = {w: float(r["travel_peak"][0, i]) for i, w in enumerate(r.wheels)}
        out[s.name] = ConstraintResult(**entry)

    at_rec = _terms_by_label(ctx, rec, [final.recommended])
    if not at_rec:
        return Constraints(out, [], 0)
    searched = list(job.search.axles)
    model = job.search.damper_model
    corners = _window_corners(ctx, optima)
    vehicles = [vehicle_with(ctx.base, {**{b: dict(optima.optimum[b]) for b in searched},
                                        a: {**optima.optimum[a], **c}}, model) for a, c in corners]
    _, runs = evaluator_json(job, ctx.memory)(vehicles, searched)
    at_corners = _terms_by_label(ctx, runs, vehicles)
    edges: dict[str, list[str]] = {}
    for a, win in optima.windows.items():
        for p, ends in win.bound_by.items():
            for side, what in zip(("low", "high"), ends):
                edges.setdefault(what, []).append(f"{a}.{p} {side}")
    limits = []
    for label, terms in at_rec.items():
        r_at = _at(terms, 0)
        c_at = [_at(at_corners[label], i, axle=a, setting=c) for i, (a, c) in enumerate(corners)]
        margins = [m.margin for m in (r_at, *c_at)]
        worst = min(margins, key=lambda m: -np.inf if m is None or np.isnan(m) else m)
        t = max(terms, key=lambda t: np.inf if np.isnan(t.excess[0]) else t.excess[0])
        binding = bool(optima.binding.get(label, True))
        active = label in edges or not (r_at.margin is not None and r_at.margin > ACTIVE_MARGIN)
        n_points = optima.evaluations
        note = None if binding else (f"never binds: satisfied at every one of the {n_points} points the search "
                                     "evaluated" + (" (the whole grid)" if job.search.method == "grid" else ""))
        limits.append(LimitResult(label=label, scenario=t.scenario, metric=t.metric, sense=t.sense,
                                  recommendation=r_at, corners=c_at, worst_margin=worst, active=active,
                                  binding=binding, bounds=edges.get(label, []), note=note))
    return Constraints(out, limits, len(vehicles))
