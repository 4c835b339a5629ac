"""Step 8: the report: the windows as coefficients and damping ratios, the revalving
specification, and the :class:`~optimizer.result.JobResult`."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from damperopt.models.damping import critical_damping_physical
from damperopt.models.vehicle import corner_sprung_mass
from damperopt.optimizer.evaluate import searched_damper
from damperopt.optimizer.jobs import scenario_metric, spec_hash
from damperopt.optimizer.pipeline.context import RunContext
from damperopt.optimizer.pipeline.final import Constraints, FinalRuns
from damperopt.optimizer.pipeline.problems import JobOptima
from damperopt.optimizer.result import (AtBound, AxleWindowResult, Baseline, JobResult, LimitResult,
                                        ScenarioResult)
from damperopt.optimizer.revalving import RevalvingSpec, axle_revalving, revalving_header
from damperopt.optimizer.windows import bound_side, coefficient_ranges, damping_ratio_ranges

__all__ = ["Report", "report", "SCENARIO_METRICS", "at_bound", "warnings"]

#: Metrics reported per objective scenario at its optimum (per wheel).
SCENARIO_METRICS = ("fz_rms", "fz_dlc", "body_acc_rms", "travel_rms", "travel_peak", "damper_velocity_rms",
                    "lift_off_fraction", "drift")


@dataclass(frozen=True)
class Report:
    """The job's result document and its revalving specification."""

    result: JobResult
    revalving: RevalvingSpec


def _axle_window(ctx: RunContext, optima: JobOptima, axle: str):
    """The window of one axle as JobResult reports it, and its revalving targets."""
    base, model = ctx.base, ctx.job.search.damper_model
    ax = getattr(base, axle)
    win = optima.windows[axle]
    params = win.params
    fixed_damper = searched_damper(ax.damper, model, dict(optima.optimum[axle]), f"vehicle.{axle}.damper")
    fixed = fixed_damper.model_dump()
    ms = corner_sprung_mass(base, axle)
    c_crit = float(critical_damping_physical(ax.spring_rate, ms, ax.motion_ratio))  # physical, at the damper
    out: dict = {p: [float(v[0]), float(v[1])] for p, v in params.items()}
    if model == "dual_rate":
        coeff = coefficient_ranges(params, fixed)
        out.update({k: [float(v[0]), float(v[1])] for k, v in coeff.items()})
        out["damping_ratio"] = {k: [round(v[0], 4), round(v[1], 4)]
                                for k, v in damping_ratio_ranges(coeff, c_crit).items()}
        out.setdefault("knee", [fixed["knee"], fixed["knee"]])
        out.setdefault("c_high", [fixed["c_high"], fixed["c_high"]])
    elif model == "linear":
        out["damping_ratio"] = {"low_speed": [params["c"][0] / c_crit, params["c"][1] / c_crit]}
    out["critical_damping"] = c_crit
    out["bound_by"] = win.bound_by
    revalving = axle_revalving(
        axle, fixed_damper, {p: (v[0], v[1]) for p, v in params.items()}, ctx.job.revalving.velocities,
        current=ax.damper,
        header=revalving_header(ax.spring_rate, ms, ax.motion_ratio, fixed_damper, ax.damper,
                                out.get("damping_ratio"), ax.click_maps))
    return AxleWindowResult(**out), revalving


def _per_wheel(run, metric: str, i: int) -> dict[str, float]:
    """Member i's metric per wheel (a body metric, one column: ``body``)."""
    v = np.asarray(run[metric], float).reshape(run.batch, -1)[i]
    if v.size == len(run.wheels):
        return {w: float(x) for w, x in zip(run.wheels, v)}
    return {"body" if v.size == 1 else f"{k}": float(x) for k, x in enumerate(v)}


def at_bound(ctx: RunContext, optima: JobOptima) -> list[AtBound]:
    """Each searched parameter whose recommended value, window edge or a scenario's own optimum
    sits on its search bound (within :data:`optimizer.windows.BOUND_TOLERANCE` of the span)."""
    out = []
    for a in ctx.job.search.axles:
        win = optima.windows[a].params
        for p, (lo, hi) in ctx.job.search.parameters.items():
            found: dict[str, list[str]] = {"low": [], "high": []}
            side = bound_side(optima.optimum[a][p], lo, hi)
            if side:
                found[side].append("optimum")
            for k, edge in enumerate(win.get(p, ())):
                side = bound_side(edge, lo, hi)
                if side:
                    found[side].append(f"window {('low', 'high')[k]}")
            for s in ctx.objectives:
                side = bound_side(optima.scenario_optima[s.name][a][p], lo, hi)
                if side:
                    found[side].append(f"scenario {s.name}")
            for side, what in found.items():
                if what:
                    out.append(AtBound(axle=a, parameter=p, side=side, search_bound=(lo, hi)[side == "high"],
                                       what=what))
    return out


def warnings(flags: list[AtBound], limits: list[LimitResult]) -> list[str]:
    """One line per at_bound parameter, and one naming the limits that never bind (what the CLI prints)."""
    lines = [f"at_bound: {f.axle}.{f.parameter} sits on its search {f.side} bound {f.search_bound:g} "
             f"({', '.join(f.what)}); widen search.parameters.{f.parameter} to decide it" for f in flags]
    idle = [lim for lim in limits if not lim.binding]
    if idle:
        lines.append(f"not binding: {'; '.join(lim.label for lim in idle)}: {idle[0].note}")
    return lines


def report(ctx: RunContext, optima: JobOptima, final: FinalRuns, constraints: Constraints,
           version: str, elapsed_s: float) -> Report:
    """Assemble the result document (``artifacts`` empty: the writer adds the plots it writes)."""
    job = ctx.job
    objectives = final.objectives
    base_objs, rec_objs = objectives[0], objectives[1]
    scales = ctx.scales(base_objs)  # on every searched wheel, as the job-level figures
    base_obj, rec_obj = float(ctx.weighted(base_objs, scales)), float(ctx.weighted(rec_objs, scales))
    scenarios = []
    for j, s in enumerate(ctx.objectives):
        r = final.runs[[k for k, sc in enumerate(job.scenarios) if sc.name == s.name][0]]
        names = dict.fromkeys((*SCENARIO_METRICS, scenario_metric(job, s)))
        metrics = {m: _per_wheel(r, m, 2 + j) for m in names if m in r}
        scenarios.append(ScenarioResult(
            name=s.name, weight=s.weight, metric=scenario_metric(job, s),
            normaliser=None if scales is None else float(scales[j]), optimum=optima.scenario_optima[s.name], objective=float(objectives[2 + j, j]),
            baseline_objective=float(base_objs[j]), metrics=metrics, intervals=optima.intervals[s.name]))
    header = {"job": job.name, "spec_hash": spec_hash(job), "vehicle": ctx.base.name or "", "version": version}
    windows, axles_rev = {}, []
    for a in job.search.axles:
        windows[a], rev = _axle_window(ctx, optima, a)
        axles_rev.append(rev)
    revalving = RevalvingSpec(header, tuple(axles_rev))
    flags = at_bound(ctx, optima)
    evaluations = optima.evaluations + final.size + constraints.evaluations + (len(optima.search) if ctx.normalise else 0)
    result = JobResult(
        name=job.name, spec_hash=header["spec_hash"], version=version, model=job.model, method=job.search.method,
        evaluations=evaluations, search=dict(optima.search), elapsed_s=round(elapsed_s, 3),
        baseline=Baseline(objective=base_obj, per_scenario={s.name: float(base_objs[j])
                                                            for j, s in enumerate(ctx.objectives)}),
        optimum=optima.optimum, objective=rec_obj, scenarios=scenarios, constraints=constraints.scenarios,
        limits=constraints.limits, at_bound=flags, warnings=warnings(flags, constraints.limits), windows=windows,
        objective_change=(rec_obj - base_obj) / base_obj if base_obj else None,
        revalving=revalving.to_dict(), artifacts=[])
    return Report(result, revalving)
