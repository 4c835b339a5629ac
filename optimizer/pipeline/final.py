"""Steps 6 and 7: the final batch (baseline, recommendation, each scenario's optimum on every
scenario) and the constraint scenarios at the recommended setting."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from damperopt.models.scenario_registry import ScenarioRun
from damperopt.models.vehicle import Vehicle
from damperopt.optimizer.evaluate import evaluator_json, vehicle_with, violations
from damperopt.optimizer.pipeline.context import RunContext
from damperopt.optimizer.pipeline.problems import JobOptima
from damperopt.optimizer.result import ConstraintResult

__all__ = ["FinalRuns", "final_batch", "constraints"]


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


def constraints(ctx: RunContext, final: FinalRuns) -> dict[str, ConstraintResult]:
    """Each constraint scenario at the recommended setting: feasible, the worst violated
    limit, and its figures (ISO 7401 step-steer metrics, peak travel per wheel)."""
    rec = final.member(1)
    out = {}
    for k, s in enumerate(ctx.job.scenarios):
        if s.role != "constraint":
            continue
        r = rec[k]
        ex, what = violations(ctx.job, s, r, [final.recommended])[0]
        entry: dict = {"feasible": bool(ex <= 0), "violated": what}
        if r.step_steer is not None:
            ss = r.step_steer
            entry.update({"yaw_overshoot": float(ss["yaw_rate"]["overshoot"][0]),
                          "yaw_response_time": float(ss["yaw_rate"]["response_time"][0]),
                          "ay_overshoot": float(ss["lateral_acceleration"]["overshoot"][0])})
        if "travel_peak" in r:
            entry["travel_peak"] = {w: float(r["travel_peak"][0, i]) for i, w in enumerate(r.wheels)}
        out[s.name] = ConstraintResult(**entry)
    return out
