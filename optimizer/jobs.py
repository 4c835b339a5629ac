"""Optimisation jobs: the document of docs/jobs.md, validated, hashed and counted.

A job is one YAML or JSON document; the same document is a CLI job file and the
body of ``POST /v1/jobs``. :func:`parse_job` validates it (errors name the field by
its dotted path), :func:`spec_hash` gives the SHA-256 of its canonical JSON (the
cache key of its result), :func:`count_evaluations` the number of parameter sets
the job will simulate, and :func:`optimizer.run.run_job` runs it.
"""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any, Literal, Union

import pydantic
from pydantic import Field, field_validator, model_validator

from damperopt.models import scenario_registry as registry
from damperopt.models.iso7401 import MILLIKEN_LIMITS
from damperopt.models.vehicle import Vehicle, load_vehicle, parse_vehicle
from damperopt.optimizer.revalving import DEFAULT_VELOCITIES
from damperopt.errors import InputError
from damperopt.spec import Spec, load_document, parse

__all__ = ["Job", "JobScenario", "JOB_SCENARIO_CLASSES", "check_scenario_kind", "SearchSpec", "parse_job", "load_job", "spec_hash", "count_evaluations",
           "SEARCH_PARAMETERS", "METRICS", "PARAMETER_LIMITS", "MetricConstraint", "metrics_of", "scenario_metric",
           "normalised", "known_metrics", "METHOD_OPTIONS", "JobLimits", "JobCost", "job_cost", "check_cost",
           "check_document", "refuse_coercions", "search_evaluations"]

NAME_PATTERN = r"^[a-z0-9][a-z0-9._-]{0,63}$"

# Parameters each searched damper model has, and their physical ranges.
SEARCH_PARAMETERS: dict[str, tuple[str, ...]] = {
    "linear": ("c",),
    "dual_rate": ("c", "e_d", "knee", "c_high", "progressivity"),
    "four_way": ("low_speed_compression", "low_speed_rebound", "high_speed_compression", "high_speed_rebound",
                 "knee_compression", "knee_rebound", "progressivity"),
}
PARAMETER_LIMITS: dict[str, tuple[float, float, str]] = {
    "c": (0.0, 1e6, "0 to 1e6 N s/m"),
    "e_d": (-0.999, 0.999, "strictly between -1 and 1"),
    "knee": (0.0, 5.0, "0 to 5 m/s"),
    "c_high": (0.0, 1e6, "0 to 1e6 N s/m"),
    "progressivity": (0.1, 4.0, "0.1 to 4"),
    "low_speed_compression": (0.0, 1e6, "0 to 1e6 N s/m"),
    "low_speed_rebound": (0.0, 1e6, "0 to 1e6 N s/m"),
    "high_speed_compression": (0.0, 1e6, "0 to 1e6 N s/m"),
    "high_speed_rebound": (0.0, 1e6, "0 to 1e6 N s/m"),
    "knee_compression": (0.0, 5.0, "0 to 5 m/s"),
    "knee_rebound": (0.0, 5.0, "0 to 5 m/s"),
}

# The ride metrics an objective usually names (the default first); any scalar metric the
# registry lists for a kind is accepted (:func:`metrics_of`).
METRICS = ("fz_dlc", "fz_rms", "body_acc_rms", "travel_rms", "damper_velocity_rms", "lift_off_fraction")


def metrics_of(kind: str, model: str) -> tuple[str, ...]:
    """The scalar metrics a scenario kind gives on ``model`` (the registry's, less the histogram):
    what a scenario's ``metric`` and a metric constraint may name."""
    return tuple(m for m in registry.entry(kind, model).metrics if m != registry.HISTOGRAM)


def known_metrics() -> tuple[str, ...]:
    """Every scalar metric of any registered kind (METRICS first): what ``objective.metric`` may name."""
    names = [m for e in registry.KINDS.values() for m in e.metrics if m != registry.HISTOGRAM]
    return tuple(dict.fromkeys((*METRICS, *names)))


class _JobKeys(Spec):
    """The keys a job adds to a scenario spec: its name, role, weight and objective metric.

    ``weight`` is the scenario's share of the weighted objective (>= 0; a weight of 0
    keeps the scenario's optimum in the window but out of the recommendation);
    ``metric`` its objective (a metric of its kind, mean over the problem's wheels;
    default ``objective.metric``). Left out of the canonical JSON when not given, so a
    job without it keeps its hash.
    """

    name: str = Field(pattern=r"^[A-Za-z0-9][A-Za-z0-9._-]{0,63}$")
    role: Literal["objective", "constraint"] = "objective"
    weight: float = Field(1.0, ge=0)
    metric: str | None = Field(None, exclude_if=lambda v: v is None)
    if TYPE_CHECKING:  # every job scenario class has its kind's spec fields, ``kind`` among them
        kind: str

    def scenario_data(self) -> dict:
        """The scenario spec without the job's keys (name, role, weight)."""
        return {k: v for k, v in self.model_dump().items() if k not in ("name", "role", "weight", "metric")}


def _job_scenario_class(spec: type) -> type:
    """The job form of a registered scenario spec: the spec's fields and the job's keys."""
    return pydantic.create_model(f"Job{spec.__name__}", __base__=(_JobKeys, spec), __module__=__name__,
                                 __doc__=f"A job scenario: {(spec.__doc__ or spec.__name__).strip()}")


#: Kind -> its job scenario class (each a subclass of the kind's spec class).
JOB_SCENARIO_CLASSES: dict[str, type] = {kind: _job_scenario_class(spec) for kind, spec in registry.SPECS.items()}
if TYPE_CHECKING:  # every member of the union is a _JobKeys (and its kind's spec)
    JobScenario = _JobKeys
else:
    #: One scenario of a job: the spec of its kind (discriminated on ``kind``), with name, role and weight.
    JobScenario = Annotated[Union[tuple(JOB_SCENARIO_CLASSES.values())], Field(discriminator="kind")]


def check_scenario_kind(data: Any, model: Any, where: str) -> None:
    """A job scenario's kind and role against the registry, before its fields are validated.

    Raises
    ------
    InputError
        The kind is unknown or not run by the job's model, has no optimisation metric, or
        cannot take the role given.
    """
    if not isinstance(data, dict) or not isinstance(model, str) or model not in registry.FAMILIES:
        return  # not a mapping / a bad model: the field validation names it
    if not isinstance(data.get("kind"), str):
        raise InputError(f"{where}.kind = {data.get('kind')!r:.60}: must be a scenario kind (a string)",
                         field=f"{where}.kind")
    e = registry.entry(data.get("kind"), model, where)
    role = data.get("role", "objective")
    if not e.roles:
        obj = registry.job_kinds("objective")
        only = [k for k in registry.job_kinds("constraint") if k not in obj]
        raise InputError(f"{where}.kind = {e.kind!r}: has no optimisation metric; a job takes {', '.join(obj)} "
                         f"(objective) and {', '.join(only)} (constraint)", field=f"{where}.kind")
    if role in ("objective", "constraint") and role not in e.roles:
        raise InputError(f"{where}.role = {role!r}: a {e.kind} scenario is a {' or '.join(e.roles)} only; "
                         f"give role: {e.roles[0]}", field=f"{where}.role")


def _check_kinds(data: Any) -> None:
    if isinstance(data, dict) and isinstance(data.get("scenarios"), (list, tuple)):
        for i, sc in enumerate(data["scenarios"]):
            check_scenario_kind(sc, data.get("model", "quarter"), f"scenarios.{i}")


#: The options each search method reads (optimizer/search.py, optimizer/casadi_qc.py): name ->
#: (type, lowest value). Any other key in ``search.options`` is refused.
METHOD_OPTIONS: dict[str, dict[str, tuple[type, float]]] = {
    "grid": {},
    "scipy": {"seed": (int, 0), "popsize": (int, 1), "maxiter": (int, 1), "tol": (float, 0.0),
              "polish_maxfev": (int, 0)},
    "surrogate": {"samples": (int, 1), "rounds": (int, 1), "seed": (int, 0)},
    "casadi": {"max_iter": (int, 1)},
}


def _check_options(method: str, options: dict) -> None:
    known = METHOD_OPTIONS.get(method, {})
    for k, v in options.items():
        if k not in known:
            raise ValueError(f"options.{k}: unknown option of method {method!r}; allowed: "
                             f"{', '.join(known) or 'none'}")
        kind, low = known[k]
        ok = (isinstance(v, int) and not isinstance(v, bool)) if kind is int else (
            isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v))
        if not ok:
            raise ValueError(f"options.{k} = {v!r}: must be {'an integer' if kind is int else 'a finite number'}")
        if v < low or (kind is float and v <= low):
            raise ValueError(f"options.{k} = {v!r}: must be {'>=' if kind is int else '>'} {low:g}")


class SearchSpec(Spec):
    axles: tuple[Literal["front", "rear"], ...] = ("front", "rear")
    coupled: bool = False
    damper_model: Literal["linear", "dual_rate", "four_way"] = "dual_rate"
    parameters: dict[str, tuple[float, float]]
    method: str = "grid"
    grid: dict[str, int] = {}
    max_evaluations: int = Field(20000, ge=1)
    options: dict[str, Any] = {}

    @field_validator("axles")
    @classmethod
    def _axles(cls, v):
        if not v or len(set(v)) != len(v):
            raise ValueError(f"axles = {list(v)}: give front and/or rear, each once")
        return v

    @model_validator(mode="after")
    def _params(self):
        from damperopt.optimizer.search import METHODS

        if self.method not in METHODS:
            raise ValueError(f"method = {self.method!r}: unknown method; allowed: {', '.join(METHODS)}")
        _check_options(self.method, self.options)
        known = SEARCH_PARAMETERS[self.damper_model]
        if not self.parameters:
            raise ValueError("parameters = {}: name at least one parameter to search with its [low, high] bounds")
        for p, (lo, hi) in self.parameters.items():
            if p not in known:
                raise ValueError(f"parameters.{p}: the {self.damper_model} damper has no parameter {p!r}; "
                                 f"allowed: {', '.join(known)}")
            plo, phi, words = PARAMETER_LIMITS[p]
            if not (plo <= lo <= hi <= phi):
                raise ValueError(f"parameters.{p} = [{lo}, {hi}]: bounds must satisfy low <= high, within {words}")
        for p, n in self.grid.items():
            if p not in self.parameters:
                raise ValueError(f"grid.{p}: not a searched parameter; searched: {', '.join(self.parameters)}")
            if n < 1:
                raise ValueError(f"grid.{p} = {n}: must be >= 1")
        if self.method == "grid":
            missing = [p for p, (lo, hi) in self.parameters.items() if hi > lo and p not in self.grid]
            if missing:
                raise ValueError(f"grid: give a number of points for {', '.join(missing)}")
        return self


class ObjectiveSpec(Spec):
    """The weighted objective: the default metric of the objective scenarios and how terms are combined.

    ``normalise``: ``baseline`` divides each scenario's term by its value with the
    vehicle file's own dampers (so weights are shares of the relative change), ``none``
    takes the weighted mean of the raw metrics, ``auto`` (default) is ``none`` when
    every objective scenario uses the same metric (the behaviour before per-scenario
    metrics) and ``baseline`` otherwise.
    """

    metric: str = "fz_dlc"
    wheels: Literal["searched_axles", "all"] = "searched_axles"
    normalise: Literal["auto", "baseline", "none"] = Field("auto", exclude_if=lambda v: v == "auto")

    @field_validator("metric")
    @classmethod
    def _metric(cls, v):
        known = known_metrics()
        if v not in known:
            raise ValueError(f"metric = {v!r}: unknown metric; allowed: {', '.join(known)}")
        return v


_YAW, _AY = MILLIKEN_LIMITS["yaw_rate"], MILLIKEN_LIMITS["lateral_acceleration"]


class StepSteerLimits(Spec):
    """ISO 7401 acceptance limits of a step-steer constraint; defaults: Milliken's (models.iso7401)."""

    yaw_overshoot: float = Field(_YAW["overshoot"], gt=0)
    yaw_response_time: float = Field(_YAW["response_time"], gt=0)
    yaw_settling_time: float = Field(_YAW["settling_time"], gt=0)
    ay_overshoot: float = Field(_AY["overshoot"], gt=0)
    ay_response_time: float = Field(_AY["response_time"], gt=0)
    ay_settling_time: float = Field(_AY["settling_time"], gt=0)


class MetricConstraint(Spec):
    """A limit on one metric of a named scenario: every wheel of the problem's axles within it.

    ``max`` and/or ``min`` in the metric's unit (docs/scenarios.md); at least one.
    """

    scenario: str
    metric: str
    max: float | None = Field(None, allow_inf_nan=False)
    min: float | None = Field(None, allow_inf_nan=False)

    @model_validator(mode="after")
    def _bounds(self):
        if self.max is None and self.min is None:
            raise ValueError(f"max, min: neither is given; give max and/or min, the limit on {self.metric} in "
                             "its unit (docs/scenarios.md)")
        if self.max is not None and self.min is not None and self.min > self.max:
            raise ValueError(f"min = {self.min}, max = {self.max}: min must be <= max")
        return self

    @property
    def label(self) -> str:
        """How results name it: ``scenario: metric <= max`` (and/or ``>= min``)."""
        parts = [f"<= {self.max:g}" if self.max is not None else "", f">= {self.min:g}" if self.min is not None else ""]
        return f"{self.scenario}: {self.metric} {' and '.join(p for p in parts if p)}"


class ConstraintsSpec(Spec):
    step_steer: StepSteerLimits | None = None
    travel_peak: Literal["stroke"] | float | None = None
    lift_off_fraction: float | None = Field(None, ge=0, le=1)
    metrics: tuple[MetricConstraint, ...] = Field((), exclude_if=lambda v: not v)


class WindowSpec(Spec):
    tolerance: float = Field(0.02, gt=0, lt=1)
    points: int = Field(21, ge=5, le=201)


class RevalvingOptions(Spec):
    velocities: tuple[float, ...] = DEFAULT_VELOCITIES

    @field_validator("velocities")
    @classmethod
    def _v(cls, v):
        if not v or any(x <= 0 for x in v) or list(v) != sorted(set(v)):
            raise ValueError(f"velocities = {list(v)}: must be increasing velocities > 0 m/s")
        return v


class Job(Spec):
    """An optimisation job (docs/jobs.md)."""

    @model_validator(mode="before")
    @classmethod
    def _kinds(cls, data):
        try:
            _check_kinds(data)
        except InputError as exc:
            raise ValueError(str(exc)) from None
        return data

    name: str = Field(pattern=NAME_PATTERN)
    vehicle: dict | None = None
    vehicle_file: str | None = None
    model: Literal["quarter", "half", "full"] = "quarter"
    scenarios: tuple[JobScenario, ...]
    search: SearchSpec
    objective: ObjectiveSpec = ObjectiveSpec()
    constraints: ConstraintsSpec = ConstraintsSpec()
    window: WindowSpec = WindowSpec()
    revalving: RevalvingOptions = RevalvingOptions()

    @model_validator(mode="after")
    def _shape(self):
        if (self.vehicle is None) == (self.vehicle_file is None):
            raise ValueError("vehicle: give exactly one of vehicle (inline) and vehicle_file (a path, CLI only)")
        names = [s.name for s in self.scenarios]
        if len(set(names)) != len(names):
            raise ValueError(f"scenarios: names must be unique, got {names}")
        if not any(s.role == "objective" for s in self.scenarios):
            raise ValueError("scenarios: at least one scenario needs role objective")
        return self

    def vehicle_spec(self) -> Vehicle:
        """The validated inline vehicle (``vehicle_file`` is resolved by :func:`load_job`)."""
        if self.vehicle is None:
            raise InputError("vehicle_file: resolve it with load_job (files are read by the CLI only)")
        return parse_vehicle(self.vehicle, "vehicle")


def _check_semantics(job: Job) -> None:
    """Checks that need the vehicle and the scenario specs."""
    vehicle = job.vehicle_spec()
    for i, s in enumerate(job.scenarios):
        registry.check_for(s, job.model, f"scenarios.{i}", vehicle=vehicle)
        allowed = metrics_of(s.kind, job.model)
        if s.metric is not None and s.metric not in allowed:
            raise InputError(f"scenarios.{i}.metric = {s.metric!r}: unknown metric for a {s.kind} scenario; "
                             f"allowed: {', '.join(allowed)}", field=f"scenarios.{i}.metric")
        if s.metric is not None and s.role != "objective":
            raise InputError(f"scenarios.{i}.metric = {s.metric!r}: only an objective scenario has an objective "
                             "metric; limit a constraint scenario's metric under constraints.metrics",
                             field=f"scenarios.{i}.metric")
        if s.role == "objective" and s.metric is None and job.objective.metric not in allowed:
            raise InputError(f"objective.metric = {job.objective.metric!r}: scenario {s.name!r} ({s.kind}) does "
                             f"not give it; give the scenario its own metric (allowed: {', '.join(allowed)})",
                             field="objective.metric")
    if not sum(s.weight for s in job.scenarios if s.role == "objective") > 0:
        raise InputError("scenarios: the objective scenarios' weights are all 0; give at least one a weight > 0 "
                         "(weights are shares of the weighted objective)", field="scenarios")
    by_name = {s.name: s for s in job.scenarios}
    for i, c in enumerate(job.constraints.metrics):
        where = f"constraints.metrics.{i}"
        if c.scenario not in by_name:
            raise InputError(f"{where}.scenario = {c.scenario!r}: the job has no such scenario; its scenarios: "
                             f"{', '.join(by_name)}", field=f"{where}.scenario")
        allowed = metrics_of(by_name[c.scenario].kind, job.model)
        if c.metric not in allowed:
            raise InputError(f"{where}.metric = {c.metric!r}: unknown metric for scenario {c.scenario!r} "
                             f"({by_name[c.scenario].kind}); allowed: {', '.join(allowed)}", field=f"{where}.metric")
    for axle in job.search.axles:
        if getattr(vehicle, axle) is None:
            raise InputError(f"search.axles: the vehicle has no {axle!r} axle", field="search.axles")
    if job.constraints.travel_peak == "stroke":
        for axle in job.search.axles:
            if getattr(vehicle, axle).damper_stroke is None:
                raise InputError(f"constraints.travel_peak = 'stroke': vehicle.{axle}.damper_stroke is not given",
                                 field=f"vehicle.{axle}.damper_stroke")
    if job.constraints.step_steer is not None and not any(s.kind == "step_steer" for s in job.scenarios):
        raise InputError("constraints.step_steer: the job has no step_steer scenario to apply the limits to",
                         field="constraints.step_steer")
    n = count_evaluations(job)
    if n > job.search.max_evaluations:
        raise InputError(f"search: the job needs {n} evaluations, more than search.max_evaluations = "
                         f"{job.search.max_evaluations}; reduce {_evaluation_field(job)} or raise the limit",
                         field="search.max_evaluations")


#: Deepest nesting of lists and mappings a job document may have.
MAX_DEPTH = 32


def check_document(data: Any, where: str = "", max_depth: int = MAX_DEPTH) -> None:
    """A document's shape before its fields are validated: finite numbers only, nesting at most
    ``max_depth`` (iterative: a deep document never exhausts the stack).

    Raises
    ------
    InputError
        Naming the first non-finite number or the first too-deep value by its dotted path.
    """
    stack: list[tuple[Any, str, int]] = [(data, where, 0)]
    while stack:
        value, path, depth = stack.pop()
        if isinstance(value, float) and not math.isfinite(value):
            raise InputError(f"{path or 'document'} = {value!r}: must be a finite number", field=path or None)
        if isinstance(value, (dict, list, tuple)):
            if depth >= max_depth:
                raise InputError(f"{(path or 'document')[:200]}: nested deeper than {max_depth} levels",
                                 field=(path or "document")[:200])
            items = value.items() if isinstance(value, dict) else enumerate(value)
            for k, v in items:
                stack.append((v, f"{path}.{k}" if path else str(k), depth + 1))


def _bare_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def refuse_coercions(raw: Any, clean: Any, where: str, units: bool = False) -> None:
    """Refuse what validation silently converted: a boolean or a quoted number where a number
    is expected, a number or a string where a boolean is; ``raw`` is the document given,
    ``clean`` its validated dump (by alias). With ``units``, a string with a unit (``"61 N/mm"``,
    :func:`damperopt.units.quantity`) is a number's accepted form; a quoted bare number is not.

    Raises
    ------
    InputError
        Naming the first such field by its dotted path.
    """
    stack: list[tuple[Any, Any, str]] = [(raw, clean, where)]
    while stack:
        r, c, path = stack.pop()
        number = isinstance(c, (int, float)) and not isinstance(c, bool)
        if isinstance(r, bool) and number:
            raise InputError(f"{path} = {r!r}: must be a number, not a boolean", field=path)
        if isinstance(r, str) and number and (not units or _bare_number(r)):
            raise InputError(f"{path} = {r[:40]!r}: must be a number, not a string", field=path)
        if isinstance(c, bool) and not isinstance(r, bool):
            raise InputError(f"{path} = {r!r}: must be true or false", field=path)
        if isinstance(r, dict) and isinstance(c, dict):
            stack.extend((v, c[k], f"{path}.{k}" if path else str(k)) for k, v in r.items() if k in c)
        elif isinstance(r, (list, tuple)) and isinstance(c, (list, tuple)) and len(r) == len(c):
            stack.extend((rv, cv, f"{path}.{i}" if path else str(i)) for i, (rv, cv) in enumerate(zip(r, c)))


def _inline_roads(data: dict, base_dir: str | Path | None) -> dict:
    """A ``csv`` road's ``path``: refused without ``base_dir`` (a request never names a server
    file), else read (relative to ``base_dir``) into the road's ``content``, so the job carries
    the profile itself (its hash covers it; the service never reads the path)."""
    scenarios = data.get("scenarios")
    if not isinstance(scenarios, (list, tuple)):
        return data
    out = []
    for i, sc in enumerate(scenarios):
        road = sc.get("road") if isinstance(sc, dict) else None
        if isinstance(road, dict) and road.get("kind") == "csv" and road.get("path") is not None:
            field = f"scenarios.{i}.road.path"
            shown = repr(road["path"])[:80]
            if base_dir is None:
                raise InputError(f"{field} = {shown}: a request cannot name a file on the server; send the CSV "
                                 f"text as scenarios.{i}.road.content", field=field)
            if not isinstance(road["path"], str):
                raise InputError(f"{field} = {shown}: must be a file name", field=field)
            p = Path(base_dir) / road["path"]
            try:
                text = p.read_text(encoding="utf-8")
            except (OSError, UnicodeDecodeError) as exc:
                raise InputError(f"{field} = {shown}: cannot be read ({p}: {exc})", field=field) from None
            road = {k: v for k, v in road.items() if k != "path"} | {"content": text}
            sc = {**sc, "road": road}
        out.append(sc)
    return {**data, "scenarios": out}


def _check_strict(data: dict, job: Job) -> None:
    refuse_coercions(data, job.model_dump(mode="python", by_alias=True), "")
    refuse_coercions(data["vehicle"], job.vehicle_spec().model_dump(mode="python", by_alias=True), "vehicle",
                     units=True)
    from damperopt.roads.profile import parse_road

    for i, sc in enumerate(data["scenarios"]):
        road = sc.get("road") if isinstance(sc, dict) else None
        if isinstance(road, dict):
            refuse_coercions(road, parse_road(road, f"scenarios.{i}.road").model_dump(mode="python", by_alias=True),
                             f"scenarios.{i}.road")


def parse_job(data: Any, base_dir: str | Path | None = None) -> Job:
    """Validate a job document.

    Parameters
    ----------
    data : mapping
        The job (docs/jobs.md).
    base_dir : path, optional
        Folder a ``vehicle_file`` and a csv road's ``path`` are resolved against (the
        files are read into the job); without it a job must carry its vehicle and
        measured roads inline (as over HTTP).

    Raises
    ------
    InputError
        Naming the field by its dotted path, the value and the allowed range.
    """
    check_document(data)
    if isinstance(data, dict) and data.get("vehicle_file") is not None:
        if base_dir is None:
            raise InputError("vehicle_file: a path is not accepted here; send the vehicle inline as 'vehicle'",
                             field="vehicle_file")
        path = Path(base_dir) / data["vehicle_file"]
        vehicle = load_vehicle(path)
        data = {k: v for k, v in data.items() if k != "vehicle_file"}
        data["vehicle"] = vehicle.model_dump(exclude_none=True)
    if isinstance(data, dict):
        data = _inline_roads(data, base_dir)
    _check_kinds(data)  # before the fields, so the error names its field
    job = parse(Job, data)
    job.vehicle_spec()
    _check_strict(data, job)
    _check_semantics(job)
    return job


def load_job(path: str | Path, limits: "JobLimits | None" = None) -> Job:
    """Read and validate a job file (YAML/JSON); ``vehicle_file`` and csv road paths are relative
    to the job file. Its cost is checked against ``limits`` (default :class:`JobLimits`)."""
    p = Path(path)
    data = load_document(p)
    try:
        job = parse_job(data, base_dir=p.resolve().parent)
        check_cost(job, limits or JobLimits())
        return job
    except InputError as exc:
        raise InputError(f"{p}: {exc}", field=exc.field) from None


def canonical_json(job: Job) -> str:
    """Canonical JSON of a job: defaults filled in, keys sorted, no whitespace."""
    return json.dumps(job.model_dump(mode="json", by_alias=True), sort_keys=True, separators=(",", ":"),
                      allow_nan=False)


def spec_hash(job: Job) -> str:
    """SHA-256 (hex) of the job's canonical JSON: equal jobs, equal hashes."""
    return hashlib.sha256(canonical_json(job).encode()).hexdigest()


def scenario_metric(job: Job, scenario) -> str:
    """The objective metric of an objective scenario: its own ``metric``, else ``objective.metric``."""
    return scenario.metric or job.objective.metric


def normalised(job: Job) -> bool:
    """Whether the weighted objective divides each term by its baseline value (``objective.normalise``)."""
    if job.objective.normalise != "auto":
        return job.objective.normalise == "baseline"
    return len({scenario_metric(job, s) for s in job.scenarios if s.role == "objective"}) > 1


def _span(job: Job) -> dict[str, tuple[float, float]]:
    return {p: b for p, b in job.search.parameters.items()}


def _active_axes(job: Job) -> tuple[int, int]:
    """(searched axes of one parameter set, of one search problem)."""
    s = job.search
    n_axes = len([p for p, (lo, hi) in s.parameters.items() if hi > lo])
    return n_axes, n_axes * (len(s.axles) if s.coupled else 1)


def search_evaluations(job: Job) -> int:
    """Evaluations one search of a non-grid method makes (its real count, from its options):

    * ``scipy``: differential evolution's population, ``popsize`` x the active parameters
      rounded up to a power of two (Sobol initialisation, at least 5), for ``maxiter + 1``
      generations, plus at most ``polish_maxfev`` of the Powell polish;
    * ``surrogate``: ``rounds`` x (``samples`` + the previous centre + the true check);
    * ``casadi``: ``max_iter`` IPOPT iterations (each about one simulation with its gradient)
      plus the true evaluation at the optimum.
    """
    o = job.search.options
    _, d = _active_axes(job)
    if job.search.method == "scipy":
        pop = 2 ** math.ceil(math.log2(max(5, int(o.get("popsize", 8)) * max(1, d))))
        return pop * (int(o.get("maxiter", 30)) + 1) + int(o.get("polish_maxfev", 200))
    if job.search.method == "surrogate":
        samples = int(o.get("samples", 2 ** math.ceil(math.log2(max((d + 1) * (d + 2), 8)))))
        return int(o.get("rounds", 3)) * (samples + 2)
    if job.search.method == "casadi":
        return int(o.get("max_iter", 50)) + 1
    raise InputError(f"search.method = {job.search.method!r}: not a budgeted method", field="search.method")


def count_evaluations(job: Job) -> int:
    """Parameter sets the job simulates (each on all of its scenarios).

    Grid: the grid points per searched-axle problem (one problem per axle when
    uncoupled, one for all axles when coupled), plus the interval lines through each
    scenario's optimum and the weighted optimum, the sub-grid candidates and the
    feasibility lines of the window, plus the final runs (baseline, recommendation,
    each scenario's optimum), the window corners of the constraints step, the baseline runs
    that normalise the terms, and (a job with limits) the regula-falsi steps that move
    optima and window edges onto a limit's boundary. An upper bound: repeated points are
    simulated once.
    Other methods: :func:`search_evaluations` for the weighted objective and each
    objective scenario, plus the same lines and final runs.
    """
    s = job.search
    n_axes, per_problem_axes = _active_axes(job)
    problems = 1 if s.coupled else len(s.axles)
    n_obj = sum(1 for sc in job.scenarios if sc.role == "objective")
    lines = (n_obj + 1) * per_problem_axes * job.window.points
    final = 2 + n_obj  # baseline, recommendation, each scenario's optimum
    # the constraints step: each searched axle's window corners, the other axles at the recommendation
    final += len(s.axles) * 2 ** n_axes
    # optima and window edges moved onto a limit's boundary (grid), when the job has limits
    # (its constraints, a constraint scenario, or a full-car scenario the car can slide off)
    c = job.constraints
    limited = (c.travel_peak is not None or c.lift_off_fraction is not None or bool(c.metrics) or job.model == "full"
               or any(sc.role == "constraint" for sc in job.scenarios))
    from damperopt.optimizer.pipeline.boundary import BOUNDARY_ITERATIONS

    boundary = 2 * per_problem_axes * (n_obj + 2) * BOUNDARY_ITERATIONS if limited else 0
    if normalised(job):
        final += problems  # the baseline of each problem, the terms' normalisers
    if s.method == "grid":
        pts = 1
        for p, (lo, hi) in s.parameters.items():
            pts *= s.grid.get(p, 1) if hi > lo else 1
        pts = pts ** (len(s.axles) if s.coupled else 1)
        # + the weighted optimum's lines and the sub-grid candidates
        return problems * (pts + lines + per_problem_axes * job.window.points + n_obj + 1 + boundary) + final
    return problems * ((n_obj + 1) * search_evaluations(job) + lines + boundary) + final


# -- cost ------------------------------------------------------------------------------

#: Largest batch of parameter sets simulated at once (optimizer.search.Evaluator.batch_size).
BATCH_SIZE = 256
_WHEELS = {"quarter": 1, "half": 2, "full": 4}
_DEFAULT_STEP = 0.001


@dataclass(frozen=True)
class JobLimits:
    """What a job may cost (the service's settings of the same names; the CLI uses the defaults).

    Attributes
    ----------
    max_evaluations : int
        Parameter sets simulated (:func:`count_evaluations`).
    max_simulation_steps : int
        Time steps of one run of one scenario (its duration / step).
    max_road_samples : int
        Samples of one generated road (length / dx).
    max_total_steps : float
        Evaluations x the steps of every scenario: the job's whole stepping work.
    max_batch_bytes : int
        Estimated memory of one batch's simulation [bytes].
    """

    max_evaluations: int = 200_000
    max_simulation_steps: int = 10_000_000
    max_road_samples: int = 2_000_000
    max_total_steps: float = 5e10
    max_batch_bytes: int = 2 * 1024 ** 3


@dataclass(frozen=True)
class JobCost:
    """A job's cost: ``evaluations``, simulated seconds and time steps over all of them, and the
    estimated memory of its largest batch [bytes]."""

    evaluations: int
    simulated_s: float
    total_steps: float
    batch_bytes: float


def _road_length(road: dict | None, where: str) -> tuple[float, float, str]:
    """(length [m], samples, the field driving them) of a scenario's road."""
    from damperopt.roads.profile import CsvRoad, parse_road, read_csv_text

    spec = parse_road(road, where)
    if isinstance(spec, CsvRoad):
        if spec.content is None:
            return 0.0, 0.0, f"{where}.path"
        r = read_csv_text(spec.content, f"{where}.content")
        return r.length, float(r.x.size), f"{where}.content"
    return spec.length, spec.length / spec.dx, f"{where}.length"


def job_cost(job: Job) -> JobCost:
    """The cost of a job (see :class:`JobCost`), from its scenarios and :func:`count_evaluations`."""
    return _cost(job)[0]


def _cost(job: Job) -> tuple[JobCost, list[tuple[float, float, float, str, str]]]:
    n = count_evaluations(job)
    runs = []  # (duration, steps, road samples, steps field, road field) per scenario
    for i, sc in enumerate(job.scenarios):
        where = f"scenarios.{i}"
        road = getattr(sc, "road", None)
        length, samples, road_field = _road_length(road, f"{where}.road") if road is not None else (0.0, 0.0, "")
        duration = getattr(sc, "duration", None)
        step = float(getattr(sc, "step", _DEFAULT_STEP))
        if duration is None:
            speed = getattr(sc, "speed", None) or 1.0
            duration, field = length / speed, road_field
        else:
            field = f"{where}.duration"
        if step < _DEFAULT_STEP and duration / step > duration / _DEFAULT_STEP:
            field = f"{where}.step"
        runs.append((float(duration), float(duration) / step, samples, field, road_field))
    wheels = _WHEELS.get(job.model, 4)
    members = min(BATCH_SIZE, n)
    # per run: the road (x, two tracks) and the wheel inputs (height, velocity per wheel, time)
    # for every step, plus the members' states; one scenario runs at a time
    batch = max((24 * r[2] + 8 * r[1] * (2 * wheels + 1) + 8 * members * 4 * wheels * 3 for r in runs), default=0.0)
    cost = JobCost(evaluations=n, simulated_s=n * sum(r[0] for r in runs), total_steps=n * sum(r[1] for r in runs),
                   batch_bytes=float(batch))
    return cost, runs


def _evaluation_field(job: Job) -> str:
    s = job.search
    if s.method == "grid":
        active = {p: n for p, n in s.grid.items() if s.parameters[p][1] > s.parameters[p][0]}
        return f"search.grid.{max(active, key=active.get)}" if active else "search.grid"
    given = [k for k in METHOD_OPTIONS[s.method] if k in s.options and k != "seed"]
    return f"search.options.{given[0]}" if given else "search.method"


def check_cost(job: Job, limits: JobLimits = JobLimits()) -> JobCost:
    """The job's cost, checked against ``limits``.

    Raises
    ------
    InputError
        Over a limit: the message and ``field`` name what drives the cost and the limit.
    """
    cost, runs = _cost(job)
    for duration, steps, samples, field, road_field in runs:
        if samples > limits.max_road_samples:
            raise InputError(f"{road_field}: the road has {samples:.3g} samples; this server allows at most "
                             f"{limits.max_road_samples} (max_road_samples): shorten the road or widen dx",
                             field=road_field)
        if steps > limits.max_simulation_steps:
            raise InputError(f"{field}: {duration:.6g} s simulated in {steps:.3g} time steps; this server allows "
                             f"at most {limits.max_simulation_steps} steps per simulation (max_simulation_steps): "
                             "shorten the duration or the road, or take a larger step", field=field)
    if cost.evaluations > limits.max_evaluations:
        field = _evaluation_field(job)
        raise InputError(f"{field}: the job needs {cost.evaluations} model evaluations; this server allows at most "
                         f"{limits.max_evaluations} (max_evaluations): use a coarser grid, a smaller population "
                         "or fewer iterations, or fewer scenarios", field=field)
    if cost.batch_bytes > limits.max_batch_bytes:
        field = max(runs, key=lambda r: r[1])[3]
        raise InputError(f"{field}: a batch of simulations needs about {cost.batch_bytes / 2**30:.3g} GiB; this "
                         f"server allows at most {limits.max_batch_bytes / 2**30:.3g} GiB (max_batch_bytes)",
                         field=field)
    if cost.total_steps > limits.max_total_steps:
        longest = max(runs, key=lambda r: r[1])
        field = longest[3] if longest[1] >= 1e6 else _evaluation_field(job)
        raise InputError(f"{field}: the job steps {cost.evaluations} evaluations x {sum(r[1] for r in runs):.3g} "
                         f"time steps = {cost.total_steps:.3g}; this server allows at most "
                         f"{limits.max_total_steps:.3g} (max_total_steps): fewer evaluations or shorter "
                         "simulations", field=field)
    return cost
