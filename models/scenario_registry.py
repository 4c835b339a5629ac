"""The scenario registry: every scenario kind, its spec, its runner and its metrics, in one place.

A scenario kind is registered once per model family it runs on: the ride family
(``quarter``, ``half``; :mod:`models.scenarios`) and the full car (``full``;
:mod:`models.handling`). Each entry names

- its spec class (one per kind, shared by the families that run it: a
  ``straight_line`` is the same document for the quarter car and the full car);
- its runner: ``run(vehicles, spec, model, axles, traces) -> ScenarioRun``, one
  batch of vehicles on one scenario;
- the metrics the run gives per wheel, and what a job may do with the kind
  (``roles``: objective, constraint, or nothing: a scenario without an
  optimisation metric);
- the family's own limits on the spec (the full car's fixed step).

Callers never branch on a kind: :func:`parse_for` validates a scenario for a
model, :func:`run` runs it, :class:`ScenarioRun` is the one result shape.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from types import MappingProxyType
from typing import Any, Callable, Mapping, Sequence

import numpy as np

from damperopt.errors import InputError
from damperopt.spec import Spec, parse

__all__ = ["ScenarioRun", "ScenarioKind", "FAMILIES", "RIDE_METRICS", "HISTOGRAM", "KINDS", "SPECS",
           "family_of", "entry", "kinds_for", "job_kinds", "parse_for", "check_for", "run"]

#: Vehicle model -> scenario family.
FAMILIES: Mapping[str, str] = MappingProxyType({"quarter": "ride", "half": "ride", "full": "full"})

#: Per-wheel ride metrics every runner gives, each (batch, n_wheels) (models.metrics.RideAccumulator).
RIDE_METRICS = ("fz_rms", "fz_dlc", "fz_mean", "lift_off_fraction", "body_acc_rms", "travel_rms", "travel_peak",
                "damper_velocity_rms", "drift")
#: The damper-velocity histogram, (batch, n_wheels, bins) (models.metrics.VELOCITY_BIN_EDGES).
HISTOGRAM = "damper_velocity_histogram"
#: ISO 7401 step-steer responses and their metrics, each (batch,).
STEP_STEER_RESPONSES = ("yaw_rate", "lateral_acceleration")
STEP_STEER_METRICS = ("overshoot", "response_time", "settling_time", "steady_state")


@dataclass(frozen=True)
class ScenarioRun:
    """One scenario simulated for a batch of vehicles: the one result shape of every kind.

    Attributes
    ----------
    kind : str
        The scenario kind.
    wheels : tuple of str
        Wheel names of the metric columns (quarter and half car: the axles; full car:
        ``FL, FR`` for front, ``RL, RR`` for rear).
    metrics : mapping
        Metric name -> array (batch, n_wheels) (the histogram: (batch, n_wheels, bins)).
        NaN for a member whose run diverged.
    slid : ndarray of bool (batch,), optional
        The car could not hold the skidpad circle (the tyres saturate, it left the path,
        or the run diverged). None where the kind has no such outcome.
    step_steer : mapping, optional
        ISO 7401 metrics: response (``yaw_rate``, ``lateral_acceleration``) -> metric
        (``overshoot`` [-], ``response_time`` [s], ``settling_time`` [s], ``steady_state``) -> (batch,);
        NaN for a member that spun or reached no steady state.
    unsteady : ndarray of bool (batch,), optional
        A step steer that spun or reached no steady state (``models.iso7401.limit_state``):
        it has no ISO 7401 numbers, and a step-steer constraint counts it as violated.
    traces : mapping, optional
        ``time`` (n,) [s] and ``yaw_rate`` [rad/s], ``lateral_acceleration`` [m/s^2], each (batch, n).
    """

    kind: str
    wheels: tuple[str, ...]
    metrics: Mapping[str, np.ndarray]
    slid: np.ndarray | None = None
    step_steer: Mapping[str, Mapping[str, np.ndarray]] | None = None
    traces: Mapping[str, np.ndarray] | None = None
    unsteady: np.ndarray | None = None

    def __getitem__(self, metric: str) -> np.ndarray:
        """A metric's array, (batch, n_wheels)."""
        return self.metrics[metric]

    def __contains__(self, metric: object) -> bool:
        return metric in self.metrics

    @property
    def batch(self) -> int:
        return int(next(iter(self.metrics.values())).shape[0])

    def member(self, i: int) -> "ScenarioRun":
        """The run of batch member ``i`` alone (a batch of one)."""
        sl = slice(i, i + 1)
        cut = lambda v: None if v is None else v[sl]  # noqa: E731
        return replace(
            self, metrics={k: v[sl] for k, v in self.metrics.items()}, slid=cut(self.slid),
            unsteady=cut(self.unsteady),
            step_steer=None if self.step_steer is None else
            {r: {k: v[sl] for k, v in m.items()} for r, m in self.step_steer.items()},
            traces=None if self.traces is None else
            {k: (v if k == "time" else v[sl]) for k, v in self.traces.items()})


Runner = Callable[[Sequence[Any], Spec, str, Sequence[str], bool], ScenarioRun]


@dataclass(frozen=True)
class ScenarioKind:
    """A registered scenario kind on one model family.

    Attributes
    ----------
    kind : str
    family : {"ride", "full"}
    spec : type
        The spec class (frozen, unknown keys refused).
    runner : callable
        ``runner(vehicles, spec, model, axles, traces) -> ScenarioRun``: the batch in the
        one result shape.
    simulate : callable
        The model's own runner, ``simulate(vehicles, spec, keep_traces)``: per-member
        metric documents (full car), as ``damperopt simulate`` prints them.
    metrics : tuple of str
        Per-wheel metrics of the run.
    roles : tuple of str
        Roles a job may give it (``objective``, ``constraint``); empty: the kind has no
        optimisation metric and is for ``damperopt simulate`` only.
    max_step : float, optional
        The family's largest time step [s], when below the spec's own limit.
    """

    kind: str
    family: str
    spec: type[Spec]
    runner: Runner
    simulate: Callable | None = None
    metrics: tuple[str, ...] = RIDE_METRICS + (HISTOGRAM,)
    roles: tuple[str, ...] = ("objective", "constraint")
    max_step: float | None = None
    check: Callable | None = None
    """``check(spec, where, vehicle)``: the kind's own checks beyond its fields (at parse time;
    ``vehicle`` when the caller has one, e.g. a job, else None)."""


# --- runners ---------------------------------------------------------------------------------

def _run_ride(vehicles, spec, model: str, axles: Sequence[str], traces: bool) -> ScenarioRun:
    """Quarter car (one run per axle, its left corner) or half car (one run), columns = ``axles``."""
    from damperopt.models.scenarios import run_scenario

    names = RIDE_METRICS + (HISTOGRAM,)
    if model == "quarter":
        per_axle = [run_scenario(vehicles, spec, model="quarter", corner=a)["result"].metrics for a in axles]
        metrics = {k: np.concatenate([m[k] for m in per_axle], axis=1) for k in names}
    else:
        m = run_scenario(vehicles, spec, model="half")["result"].metrics
        cols = [("front", "rear").index(a) for a in axles]
        metrics = {k: m[k][:, cols] for k in names}
    return ScenarioRun(spec.kind, tuple(axles), metrics)


def _wheels_of(axles: Sequence[str]) -> tuple[str, ...]:
    return tuple(w for a in axles for w in (("FL", "FR") if a == "front" else ("RL", "RR")))


def _run_full(vehicles, spec, model: str, axles: Sequence[str], traces: bool) -> ScenarioRun:
    """Full car: per-wheel metrics of ``axles``' wheels.

    A skidpad with ``direction: both`` counts as one scenario: its metrics are the mean
    of the two directions (the wheels keep their names, so the outer wheel of one
    direction is the inner of the other), and it slid if either direction did.
    """
    simulate = KINDS[(spec.kind, "full")].simulate
    assert simulate is not None  # every full-car kind registers its model runner
    out = simulate(vehicles, spec, traces)
    runs = list(out.values()) if isinstance(out, dict) else [out]
    wheels = _wheels_of(axles)
    metrics = {k: np.mean([[[m[w][k] for w in wheels] for m in r] for r in runs], axis=0) for k in RIDE_METRICS}
    metrics[HISTOGRAM] = np.mean([[[m[w][HISTOGRAM]["fraction"] for w in wheels] for m in r] for r in runs], axis=0)
    n = len(runs[0])
    slid = np.array([any(bool(r[i]["slid"]) for r in runs) for i in range(n)]) if "slid" in runs[0][0] else None
    step = trace = unsteady = None
    first = runs[0]
    if "iso7401" in first[0]:
        step = {resp: {k: np.array([np.nan if m["iso7401"][resp][k] is None else m["iso7401"][resp][k]
                                    for m in first], float) for k in STEP_STEER_METRICS}
                for resp in STEP_STEER_RESPONSES}
        unsteady = np.array([not m["iso7401"].get("steady", True) for m in first], bool)
        if traces and all("traces" in m for m in first):
            trace = {"time": first[0]["traces"]["t"],
                     **{resp: np.array([m["traces"][resp] for m in first]) for resp in STEP_STEER_RESPONSES}}
    return ScenarioRun(spec.kind, wheels, metrics, slid=slid, step_steer=step, traces=trace, unsteady=unsteady)


# --- the registry ----------------------------------------------------------------------------

def _entries() -> dict[tuple[str, str], ScenarioKind]:
    from damperopt.models import handling as H
    from damperopt.models.scenarios import BumpScenario, StraightLine

    full_step = 0.01  # [s] the full car's fixed-step limit, as for every handling spec
    steer = H.step_steer  # step, ramp, pulse steer and sine sweep share one runner
    entries = [
        ScenarioKind("straight_line", "ride", StraightLine, _run_ride),
        ScenarioKind("bump", "ride", BumpScenario, _run_ride),
        ScenarioKind("straight_line", "full", StraightLine, _run_full, max_step=full_step,
                     simulate=lambda vehicles, spec, keep_traces=False: H.straight_line(vehicles, spec)),
        ScenarioKind("skidpad", "full", H.Skidpad, _run_full,
                     simulate=lambda vehicles, spec, keep_traces=False: H.skidpad(vehicles, spec)),
        ScenarioKind("step_steer", "full", H.StepSteer, _run_full, simulate=steer, roles=("constraint",)),
        ScenarioKind("ramp_steer", "full", H.RampSteer, _run_full, simulate=steer, roles=()),
        ScenarioKind("pulse_steer", "full", H.PulseSteer, _run_full, simulate=steer, roles=()),
        ScenarioKind("sine_sweep", "full", H.SineSweep, _run_full, simulate=steer, roles=()),
    ]
    from damperopt.models import events as EV

    event_metrics = RIDE_METRICS + (HISTOGRAM,) + EV.EVENT_METRICS
    for kind, spec in (("kerb", EV.KerbScenario), ("braking", EV.BrakingScenario),
                       ("acceleration", EV.AccelerationScenario)):
        for fam in ("ride", "full"):
            entries.append(ScenarioKind(kind, fam, spec, EV.registry_runner, metrics=event_metrics,
                                        simulate=EV.simulate_members if fam == "full" else None,
                                        max_step=full_step if fam == "full" else None, check=EV.check_event))
    return {(e.kind, e.family): e for e in entries}


KINDS: Mapping[tuple[str, str], ScenarioKind] = MappingProxyType(_entries())
#: Kind -> its spec class (one per kind), in registration order.
SPECS: Mapping[str, type] = MappingProxyType({k: e.spec for (k, _), e in KINDS.items()})


def family_of(model: str) -> str:
    if model not in FAMILIES:
        raise InputError(f"model = {model!r}: must be one of {', '.join(FAMILIES)}", field="model")
    return FAMILIES[model]


def kinds_for(model: str) -> tuple[str, ...]:
    """The kinds a vehicle model runs, in registration order."""
    fam = family_of(model)
    return tuple(k for (k, f) in KINDS if f == fam)


def job_kinds(role: str) -> tuple[str, ...]:
    """Kinds a job may give ``role`` (on any model), in registration order."""
    return tuple(dict.fromkeys(k for (k, _), e in KINDS.items() if role in e.roles))


def entry(kind: Any, model: str, where: str = "scenario") -> ScenarioKind:
    """The registry entry of ``kind`` on ``model``.

    Raises
    ------
    InputError
        The kind is unknown, or not run by that model (naming the models that run it).
    """
    fam = family_of(model)
    if isinstance(kind, str) and (kind, fam) in KINDS:
        return KINDS[(kind, fam)]
    if not isinstance(kind, str):  # e.g. a JSON object over HTTP: unhashable, never a kind
        raise InputError(f"{where}.kind = {kind!r}: must be one of {', '.join(kinds_for(model))}",
                         field=f"{where}.kind")
    if kind in SPECS:
        other = [m for m, f in FAMILIES.items() if (kind, f) in KINDS]
        if fam == "ride":
            raise InputError(f"{where}.kind = {kind!r}: needs the full-car handling models (model: "
                             f"{', '.join(other)}); the ride models take {', '.join(kinds_for(model))}",
                             field=f"{where}.kind")
        raise InputError(f"{where}.kind = {kind!r}: must be one of {', '.join(kinds_for(model))} for the full car "
                         f"({kind} runs on model: {', '.join(other)})", field=f"{where}.kind")
    suffix = " for the full car" if fam == "full" else ""
    raise InputError(f"{where}.kind = {kind!r}: must be one of {', '.join(kinds_for(model))}{suffix}",
                     field=f"{where}.kind")


def _check_step(spec, model: str, where: str) -> None:
    e = entry(spec.kind, model, where)
    if e.max_step is not None and spec.step > e.max_step:
        raise InputError(f"{where}.step = {spec.step!r}: must be <= {e.max_step} s for model: {model}",
                         field=f"{where}.step")


def check_for(spec, model: str, where: str = "scenario", vehicle=None) -> None:
    """The checks of a validated spec that depend on the model and on the road layer.

    Raises
    ------
    InputError
        The kind is not run by ``model``, the step is beyond the model's limit, the
        road is invalid (naming ``{where}.road...``), or the kind's own check refuses
        it (given ``vehicle``, the checks that need the car, e.g. an event's a_x).
    """
    _check_step(spec, model, where)
    road = getattr(spec, "road", None)
    if road is not None:
        from damperopt.roads.profile import parse_road

        parse_road(road, f"{where}.road")
    own = entry(spec.kind, model, where).check
    if own is not None:
        own(spec, where, vehicle)


def parse_for(data: Any, model: str, where: str = "scenario"):
    """Validate a scenario for ``model``: a mapping (``{"kind": ...}`` or ``{"scenario": {...}}``)
    is parsed and checked (:func:`check_for`); an instance of a registered spec class
    passes through once its kind and step suit the model.
    """
    if isinstance(data, tuple(SPECS.values())):
        _check_step(data, model, where)
        return data
    if isinstance(data, dict) and set(data) == {"scenario"}:
        data = data["scenario"]
    if not isinstance(data, dict):
        raise InputError(f"{where}: expected a mapping with a 'kind'", field=where)
    spec = parse(entry(data.get("kind"), model, where).spec, data, where)
    check_for(spec, model, where)
    return spec


def run(vehicles, spec, model: str, axles: Sequence[str], traces: bool = False) -> ScenarioRun:
    """Simulate one scenario for a batch of vehicles on ``model``: the registered runner."""
    from damperopt.models.vehicle import Vehicle

    vehicles = [vehicles] if isinstance(vehicles, Vehicle) else list(vehicles)
    return entry(spec.kind, model).runner(vehicles, spec, model, tuple(axles), traces)
