"""From parameter vectors to objectives and constraint violations, through the models.

A job is split into search *problems*: one per searched axle when uncoupled (the
other axle keeps its file damper), one for all searched axles when coupled. A
problem's parameter vector is ``[axle.param, ...]``; :func:`vehicles_for` turns rows
of it into vehicles whose searched dampers carry those values, and
:func:`make_simulate` returns the batch function the search methods call: every
scenario of the job simulated for the whole batch (split over joblib workers), the
objective of each objective scenario (the mean of the job's metric over the
problem's wheels) and the normalised constraint violation.

No physics here and no branch on a scenario kind: every simulation is the
registered runner of :mod:`models.scenario_registry` (the same model functions the
CLI calls), and every run comes back as one :class:`~models.scenario_registry.ScenarioRun`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np
import pydantic

from damperopt.models import scenario_registry as registry
from damperopt.models.dampers import DualRateDamper, FourWayDamper, LinearDamper, parse_damper, to_dual_rate, to_four_way
from damperopt.models.vehicle import Vehicle
from damperopt.optimizer.jobs import Job, JobScenario
from damperopt.optimizer.search import Evaluation
from damperopt.errors import InputError

__all__ = ["Problem", "problems_for", "searched_damper", "vehicle_with", "vehicles_for", "scenario_batch", "make_simulate",
           "evaluate_vehicles", "evaluate_json", "evaluator_json", "violations", "LimitTerm", "limit_terms",
           "limit_excess"]

_MODEL_CLASS: dict[str, type[pydantic.BaseModel]] = {"linear": LinearDamper, "dual_rate": DualRateDamper, "four_way": FourWayDamper}


@dataclass(frozen=True)
class Problem:
    """One search problem.

    Attributes
    ----------
    axles : tuple of str
        Axles whose dampers this problem searches.
    params : tuple of str
        Damper parameters searched on each of those axles.
    names : tuple of str
        ``axle.param`` for every coordinate of the vector.
    lower, upper : ndarray
        Bounds of each coordinate.
    """

    axles: tuple
    params: tuple
    names: tuple
    lower: np.ndarray
    upper: np.ndarray

    def split(self, x) -> dict[str, dict[str, float]]:
        """A vector as {axle: {param: value}}."""
        out: dict[str, dict[str, float]] = {a: {} for a in self.axles}
        for name, v in zip(self.names, np.asarray(x, float)):
            a, p = name.split(".", 1)
            out[a][p] = float(v)
        return out


def problems_for(job: Job) -> list[Problem]:
    """The search problems of a job (one per axle when uncoupled)."""
    params = tuple(job.search.parameters)
    groups = [tuple(job.search.axles)] if job.search.coupled else [(a,) for a in job.search.axles]
    out = []
    for axles in groups:
        names = tuple(f"{a}.{p}" for a in axles for p in params)
        lo = np.array([job.search.parameters[p][0] for a in axles for p in params], float)
        hi = np.array([job.search.parameters[p][1] for a in axles for p in params], float)
        out.append(Problem(axles, params, names, lo, hi))
    return out


def searched_damper(current, damper_model: str, values: dict, where: str = "damper"):
    """The searched damper: the current law in ``damper_model`` form with ``values`` set.

    Raises
    ------
    InputError
        If the current damper has no ``damper_model`` form (e.g. a table searched as
        dual_rate) and not every parameter of that model is searched.
    """
    current = parse_damper(current)
    cls = _MODEL_CLASS[damper_model]
    try:
        if damper_model == "dual_rate":
            base = to_dual_rate(current).model_dump()
        elif damper_model == "four_way":
            base = to_four_way(current).model_dump()
        else:
            if isinstance(current, LinearDamper):
                base = current.model_dump()
            else:
                base = {k: v for k, v in current.model_dump().items() if k in ("friction", "gas_force")}
                base["model"] = "linear"
    except InputError:
        base = {k: v for k, v in current.model_dump().items() if k in ("friction", "gas_force", "friction_velocity")}
        base["model"] = damper_model
    base.update(values)
    base["model"] = damper_model
    missing = [f for f, info in cls.model_fields.items() if info.is_required() and f not in base]
    if missing:
        raise InputError(f"{where}.model = {current.model!r}: has no {damper_model} form; search every "
                         f"{damper_model} parameter ({', '.join(missing)} missing) or give a {damper_model} damper",
                         field=f"{where}.model")
    return parse_damper(base, where)


def vehicle_with(base: Vehicle, values: dict[str, dict[str, float]], damper_model: str) -> Vehicle:
    """``base`` with each axle of ``values`` carrying the searched damper with those parameters."""
    upd = {}
    for axle, vals in values.items():
        ax = getattr(base, axle)
        upd[axle] = ax.model_copy(update={"damper": searched_damper(ax.damper, damper_model, vals,
                                                                  f"vehicle.{axle}.damper")})
    return base.model_copy(update=upd)


def vehicles_for(base: Vehicle, problem: Problem, X, damper_model: str) -> list[Vehicle]:
    """One vehicle per row of ``X``, the problem's axles carrying the searched dampers."""
    return [vehicle_with(base, problem.split(x), damper_model) for x in np.atleast_2d(X)]


def scenario_batch(vehicles: Sequence[Vehicle], scenario: JobScenario, job: Job, axles: Sequence[str],
                   traces: bool = False) -> registry.ScenarioRun:
    """Simulate one scenario of a job for a batch of vehicles (its registered runner).

    Returns
    -------
    ScenarioRun
        Metric arrays of shape (batch, n_wheels) for the wheels of ``axles`` (quarter and
        half car: one wheel per axle, named by the axle; full car: FL, FR for front, RL,
        RR for rear), and the kind's outcomes (``slid``, ``step_steer``, ``traces``).
    """
    return registry.run(vehicles, scenario, job.model, axles, traces)


@dataclass(frozen=True)
class LimitTerm:
    """One limit of the job on one scenario's batch: its value, its bound and its normalised excess.

    Attributes
    ----------
    label : str
        How results name it (``straight: travel_peak``, ``jturn: yaw_rate overshoot``,
        ``kerb: body_acc_peak <= 12``); terms of several wheels share a label.
    scenario, metric : str
    sense : {"max", "min"}
    value, bound : ndarray (batch,)
        The metric (the wheel that matters) and its limit, in the metric's unit.
    excess : ndarray (batch,)
        Normalised excess, > 0 where violated (value over bound minus 1 for the step-steer
        limits and travel, the excess over ``|bound|`` for a metric constraint (over 1 when
        the bound is 0), over max(bound, 1e-3) for the lift-off share; 1 where the car slid
        and -1 where it held the circle).
    """

    label: str
    scenario: str
    metric: str
    sense: str
    value: np.ndarray
    bound: np.ndarray
    excess: np.ndarray


def limit_terms(job: Job, scenario: JobScenario, res: registry.ScenarioRun,
                vehicles: Sequence[Vehicle]) -> list[LimitTerm]:
    """Every limit of the job on one scenario's results, in a fixed order for the job."""
    n = len(vehicles)
    cons = job.constraints
    terms: list[LimitTerm] = []
    name = scenario.name

    def term(label, metric, sense, value, bound, excess):
        terms.append(LimitTerm(label, name, metric, sense, np.asarray(value, float),
                               np.broadcast_to(np.asarray(bound, float), (n,)), np.asarray(excess, float)))

    if cons.travel_peak is not None and "travel_peak" in res:
        for j, w in enumerate(res.wheels):
            axle = w if w in ("front", "rear") else ("front" if w.startswith("F") else "rear")
            if cons.travel_peak == "stroke":
                limit = np.array([getattr(v, axle).damper_stroke for v in vehicles], float)
            else:
                limit = np.full(n, float(cons.travel_peak))
            v = res["travel_peak"][:, j]
            term(f"{name}: travel_peak", "travel_peak", "max", v, limit, v / limit - 1.0)
    if cons.lift_off_fraction is not None and "lift_off_fraction" in res:
        lim = cons.lift_off_fraction
        v = res["lift_off_fraction"].max(axis=1)
        term(f"{name}: lift_off_fraction", "lift_off_fraction", "max", v, lim, (v - lim) / max(lim, 1e-3))
    if res.slid is not None:
        s = res.slid.astype(float)  # an outcome: excess 1 where it slid, -1 where it held the circle
        term(f"{name}: the car slid (the tyres cannot hold the circle)", "slid", "max", s, 0.0, 2.0 * s - 1.0)
    if scenario.role == "constraint" and res.step_steer is not None:
        from damperopt.optimizer.jobs import StepSteerLimits

        limits = cons.step_steer or StepSteerLimits()  # the Milliken limits by default
        ss = res.step_steer
        if res.unsteady is not None:  # an outcome: a spin or no steady state has no ISO 7401 numbers
            u = res.unsteady.astype(float)
            term(f"{name}: the car spun or reached no steady state", "steady_state", "max", u, 0.0, 2.0 * u - 1.0)
        for key, resp in (("yaw", "yaw_rate"), ("ay", "lateral_acceleration")):
            for metric in ("overshoot", "response_time", "settling_time"):
                limit = getattr(limits, f"{key}_{metric}")
                v = np.asarray(ss[resp][metric], float)
                # NaN (no steady state) is judged by the outcome term above, not here
                term(f"{name}: {resp} {metric}", f"{resp}.{metric}", "max", v, limit,
                     np.where(np.isfinite(v), v / limit - 1.0, 0.0))
    for c in cons.metrics:
        if c.scenario != name:
            continue
        m = np.asarray(res[c.metric], float).reshape(n, -1)
        if c.max is not None:
            v = m.max(axis=1)
            term(c.label, c.metric, "max", v, c.max, (v - c.max) / (abs(c.max) or 1.0))
        if c.min is not None:
            v = m.min(axis=1)
            term(c.label, c.metric, "min", v, c.min, (c.min - v) / (abs(c.min) or 1.0))
    return terms


def violations(job: Job, scenario: JobScenario, res: registry.ScenarioRun,
               vehicles: Sequence[Vehicle]) -> list[tuple[float, str | None]]:
    """(normalised excess, what) per vehicle for the job's constraints on one scenario's results:
    the sum of the positive excesses of :func:`limit_terms`, and the label of the largest."""
    return _violations(limit_terms(job, scenario, res, vehicles), len(vehicles))


def _violations(terms: Sequence[LimitTerm], n: int) -> list[tuple[float, str | None]]:
    excess = np.zeros(n)
    what: list[str | None] = [None] * n
    for t in terms:
        ex = np.maximum(t.excess, 0.0)
        for i in np.flatnonzero(ex > excess):
            what[i] = t.label
        excess = excess + ex
    return list(zip(excess, what))


def limit_excess(terms: Sequence[LimitTerm], n: int) -> tuple[tuple[str, ...], np.ndarray]:
    """Labels (in order) and the largest signed excess of each over its terms, (n, n_labels);
    NaN where a term's value is not a number (a diverged run)."""
    labels = tuple(dict.fromkeys(t.label for t in terms))
    out = np.full((n, len(labels)), -np.inf)
    for t in terms:
        k = labels.index(t.label)
        out[:, k] = np.where(np.isnan(t.excess) | np.isnan(out[:, k]), np.nan, np.maximum(out[:, k], t.excess))
    return labels, out


def evaluate_vehicles(job: Job, vehicles: Sequence[Vehicle], axles: Sequence[str],
                      traces: bool = False) -> tuple[Evaluation, list]:
    """Objectives and violations of a batch of vehicles, and each scenario's raw batch results
    (with time histories of the steer scenarios when ``traces``).

    The objective of an objective scenario is the mean of its metric (its own ``metric``,
    else ``objective.metric``) over the wheels of ``axles``.
    """
    from damperopt.optimizer.jobs import scenario_metric

    obj_cols = []
    n = len(vehicles)
    violation = np.zeros(n)
    worst = np.zeros(n)
    by: list = [None] * n
    raw = []
    terms: list[LimitTerm] = []
    for sc in job.scenarios:
        res = scenario_batch(vehicles, sc, job, axles, traces)
        raw.append(res)
        if sc.role == "objective":
            obj_cols.append(np.asarray(res[scenario_metric(job, sc)], float).reshape(n, -1).mean(axis=1))
        sc_terms = limit_terms(job, sc, res, vehicles)
        terms.extend(sc_terms)
        for i, (ex, what) in enumerate(_violations(sc_terms, n)):
            violation[i] += ex
            if ex > worst[i]:
                worst[i], by[i] = ex, what
    labels, excess = limit_excess(terms, n)
    return Evaluation(np.stack(obj_cols, axis=1), violation, by, labels, excess), raw


def evaluate_json(job_json: str, vehicles_json: tuple, axles: tuple, traces: bool = False) -> tuple[Evaluation, list]:
    """:func:`evaluate_vehicles` on JSON arguments: the form joblib ships to workers and caches on."""
    import json as _json

    from damperopt.models.vehicle import parse_vehicle

    job = Job.model_validate_json(job_json)
    vehicles = [parse_vehicle(_json.loads(v)) for v in vehicles_json]
    return evaluate_vehicles(job, vehicles, axles, traces)


def evaluator_json(job: Job, memory=None):
    """``f(vehicles, axles) -> (Evaluation, raw)``, cached by ``memory`` (a joblib.Memory) if given."""
    job_json = job.model_dump_json()
    fn = memory.cache(evaluate_json) if memory is not None else evaluate_json

    def f(vehicles, axles, traces=False):
        return fn(job_json, tuple(v.model_dump_json(exclude_none=True) for v in vehicles), tuple(axles), traces)

    return f


def make_simulate(job: Job, base: Vehicle, problem: Problem, n_jobs: int = 1, backend: str = "loky",
                  memory=None) -> Callable[[np.ndarray], Evaluation]:
    """The batch function of a problem: X (batch, d) -> :class:`Evaluation`.

    Parameters
    ----------
    n_jobs : int
        joblib workers; the batch is split into that many chunks.
    backend : str
        joblib backend (``loky``; ``dask`` inside a ``joblib.parallel_config`` with a
        dask client).
    memory : joblib.Memory, optional
        Caches evaluations keyed by the job's canonical JSON, the vehicles' JSON and the
        axles (and the package version through the cache folder), so a rerun
        recomputes nothing.
    """
    import joblib

    job_json = job.model_dump_json()
    fn = memory.cache(evaluate_json) if memory is not None else evaluate_json

    def simulate(X: np.ndarray) -> Evaluation:
        X = np.atleast_2d(X)
        parts = max(1, min(n_jobs, X.shape[0]))
        chunks = [tuple(v.model_dump_json(exclude_none=True) for v in vehicles_for(base, problem, c,
                                                                                 job.search.damper_model))
                  for c in np.array_split(X, parts)]
        if parts == 1:
            evs = [fn(job_json, chunks[0], problem.axles)[0]]
        else:
            # the dask backend is set by the caller's joblib.parallel_config; naming it here
            # again makes joblib 1.6 fail ("unexpected keyword argument 'nesting_level'")
            kw = {} if backend == "dask" else {"backend": backend}
            evs = [r[0] for r in joblib.Parallel(n_jobs=parts, **kw)(
                joblib.delayed(fn)(job_json, c, problem.axles) for c in chunks)]
        return Evaluation(np.concatenate([e.objectives for e in evs]), np.concatenate([e.violation for e in evs]),
                          [b for e in evs for b in e.violated_by], evs[0].limits,
                          np.concatenate([e.excess for e in evs]))

    return simulate
