"""Scenario specs and runner for the ride models (quarter and half car).

Kinds defined here: ``straight_line`` (ride metrics over a road; the full car runs
the same spec) and ``bump`` (transient response to road events). Every kind, with
the handling kinds of :mod:`models.handling`, is registered in
:mod:`models.scenario_registry`, which validates a scenario for a model and runs it;
an unknown kind, or one the ride models do not run, is refused with the list of
valid ones.
"""

from __future__ import annotations

from typing import Any, Literal

import numpy as np
from pydantic import Field

from damperopt.errors import InputError
from damperopt.spec import Spec, parse

__all__ = ["StraightLine", "BumpScenario", "parse_scenario", "run_scenario", "RIDE_MODELS"]

RIDE_MODELS = ("quarter", "half")


class _Ride(Spec):
    speed: float = Field(gt=0, allow_inf_nan=False, description="[m/s]")
    road: dict
    step: float = Field(0.001, gt=0, le=0.02, description="[s] fixed time step")
    duration: float | None = Field(None, gt=0, description="[s] default: as far as the road reaches")


class StraightLine(_Ride):
    """Straight line at constant speed over a road; ride metrics after ``settle``."""

    kind: Literal["straight_line"]
    settle: float = Field(2.0, ge=0, description="[s] discarded before metrics")


class BumpScenario(_Ride):
    """Quarter or half car over a road with events; settling, overshoot, error."""

    kind: Literal["bump"]
    tolerance: float = Field(0.02, gt=0, lt=1, description="[-] settling band")


def parse_scenario(data: Any, where: str = "scenario"):
    """Validate a ride scenario mapping (``{"kind": ...}``, or ``{"scenario": {...}}``).

    Raises
    ------
    InputError
        Naming the field; a handling kind names the model that runs it.
    """
    from damperopt.models.scenario_registry import parse_for

    return parse_for(data, "quarter", where)


def _wheel_heights(scenario, wheelbase: float, base_dir=None):
    from damperopt.roads.profile import generate, parse_road
    from damperopt.roads.wheel_input import wheel_inputs

    road = generate(parse_road(scenario.road, "scenario.road"), base_dir=base_dir)
    reach = float(road.x[-1] - road.x[0]) - wheelbase
    duration = scenario.duration if scenario.duration is not None else 0.999 * reach / scenario.speed
    steps = int(round(duration / scenario.step))
    if steps < 10:
        raise InputError(f"scenario.duration = {duration!r}: must cover at least 10 steps", field="scenario.duration")
    t = np.arange(steps + 1) * scenario.step
    w = wheel_inputs(road, scenario.speed, t, wheelbase=wheelbase, start=float(road.x[0]))
    return t, w.z  # (4, n): FL, FR, RL, RR


def run_scenario(vehicle, scenario, model: str = "quarter", corner: str = "front", keep_traces: bool = False,
                 base_dir=None) -> dict:
    """Run a ride scenario for one vehicle.

    Parameters
    ----------
    vehicle : Vehicle
    scenario : StraightLine or BumpScenario or dict
    model : {"quarter", "half"}
    corner : {"front", "rear"}
        The quarter car's corner (left track).

    Returns
    -------
    dict
        ``model``, ``scenario`` (kind), ``metrics`` keyed by wheel (``front``/``rear``),
        and ``result`` (the :class:`~models.ride.RideResult`).
    """
    from damperopt.models.half_car import half_car_from_vehicle
    from damperopt.models.metrics import ride_metrics
    from damperopt.models.quarter_car import quarter_car_from_vehicle
    from damperopt.models.ride import simulate

    sc = parse_scenario(scenario)
    if model not in RIDE_MODELS:
        raise InputError(f"model = {model!r}: must be one of {', '.join(RIDE_MODELS)} for simulate", field="model")
    if corner not in ("front", "rear"):
        raise InputError(f"corner = {corner!r}: must be front or rear", field="corner")
    if model == "quarter":
        rm = quarter_car_from_vehicle(vehicle, corner)
        wb = 0.0
        t, z = _wheel_heights(sc, wb, base_dir)
        zr = z[0][:, None]
    else:
        rm = half_car_from_vehicle(vehicle, speed=sc.speed)
        wbs = {float(v.wheelbase) for v in (vehicle if isinstance(vehicle, (list, tuple)) else [vehicle])}
        if len(wbs) != 1:
            raise InputError(f"wheelbase = {sorted(wbs)}: a batch of vehicles on one road must share one wheelbase",
                             field="wheelbase")
        wb = wbs.pop()
        t, z = _wheel_heights(sc, wb, base_dir)
        zr = np.stack([z[0], z[2]], axis=-1)
    is_bump = sc.kind == "bump"
    settle = sc.settle if sc.kind == "straight_line" else 0.0
    res = simulate(rm, zr, sc.step, settle=settle, keep_traces=keep_traces or is_bump)
    metrics = ride_metrics(res.metrics)
    if is_bump:
        from damperopt.models.bump import response_metrics
        body = res.traces[rm.body_names[0]][:, 0]
        moving = np.nonzero(np.abs(zr - zr[0]).max(axis=-1) > 0)[0]
        t0 = float(t[moving[0]]) if moving.size else 0.0
        target = float(np.mean(zr[-1]))  # heave target: mean final road height under the wheels
        bm = response_metrics(res.time, body, target=target, initial=float(np.mean(zr[0])), t_start=t0,
                              tolerance=sc.tolerance)
        metrics["sprung_mass"] = {k: float(v[0]) for k, v in bm.items()} | {"input_start_s": t0}
    return {"model": model, "scenario": sc.kind, "metrics": metrics, "result": res}
