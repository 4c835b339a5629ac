"""The scenario registry: one entry per kind and model family, one result shape, typed outcomes.

References: the shapes and names are the registry's contract (docs/scenarios.md); the
quarter-car column of a batch run is checked against the quarter car run alone
(models.scenarios.run_scenario), the member of a batch against a batch of one, and the
skidpad's slide on divergence against the exception type the stepping core raises
(damperopt.errors.SimulationDiverged), never its message.
"""

import copy
from pathlib import Path

import numpy as np
import pytest

import damperopt.models.handling as H
from damperopt.errors import InputError, SimulationDiverged
from damperopt.models import scenario_registry as reg
from damperopt.models.scenarios import run_scenario
from damperopt.models.vehicle import load_vehicle, parse_vehicle

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "ure05e_vehicle.yaml"
ROAD = {"kind": "psd", "c": 2e-6, "w": 2, "length": 120, "dx": 0.05, "seed": 1, "tracks": "identical"}
STRAIGHT = {"kind": "straight_line", "speed": 20.0, "settle": 0.5, "duration": 2.0, "road": ROAD}


def _vehicles(cs=(2000.0, 5000.0)):
    """The URE05e example with linear dampers c [N s/m] on all four corners, one vehicle per c."""
    doc = load_vehicle(EXAMPLE).model_dump(exclude_none=True)
    out = []
    for c in cs:
        d = copy.deepcopy(doc)
        for a in ("front", "rear"):
            d[a]["damper"] = {"model": "linear", "c": c}
        out.append(parse_vehicle(d))
    return out


def test_every_kind_is_registered_once_per_family_with_its_spec_runner_and_metrics():
    events = ("kerb", "braking", "acceleration")
    assert reg.kinds_for("quarter") == reg.kinds_for("half") == ("straight_line", "bump") + events
    assert reg.kinds_for("full") == ("straight_line", "skidpad", "step_steer", "ramp_steer", "pulse_steer",
                                     "sine_sweep") + events
    for (kind, family), e in reg.KINDS.items():
        assert e.kind == kind and e.family == family
        assert reg.SPECS[kind] is e.spec  # one spec class per kind, shared by the families
        assert set(reg.RIDE_METRICS) <= set(e.metrics)
        assert family == "ride" or callable(e.simulate)
    assert reg.job_kinds("objective") == ("straight_line", "bump", "skidpad") + events
    assert reg.job_kinds("constraint") == ("straight_line", "bump", "skidpad", "step_steer") + events


@pytest.mark.parametrize("model, data, message", [
    ("quarter", {"kind": "skidpad", "radius": 8.3}, r"scenario\.kind = 'skidpad': needs the full-car handling models"),
    ("full", {"kind": "bump", "speed": 3, "road": ROAD}, r"scenario\.kind = 'bump': must be one of straight_line, "
                                                          r"skidpad.* for the full car \(bump runs on model: quarter, half\)"),
    ("half", {"kind": "drag_race"}, r"scenario\.kind = 'drag_race': must be one of straight_line, bump, kerb, braking, acceleration$"),
    ("full", {**STRAIGHT, "step": 0.015}, r"scenario\.step = 0\.015: must be <= 0\.01 s for model: full"),
    ("quarter", {**STRAIGHT, "step": 0.015, "road": {"kind": "flatt"}}, r"scenario\.road\.kind = 'flatt'"),
])
def test_a_scenario_is_validated_for_its_model(model, data, message):
    with pytest.raises(InputError, match=message):
        reg.parse_for(data, model)


def test_the_same_straight_line_spec_runs_on_the_quarter_step_limit_but_not_the_full_car():
    spec = reg.parse_for({**STRAIGHT, "step": 0.015}, "quarter")
    assert spec.step == 0.015
    with pytest.raises(InputError, match=r"scenario\.step = 0\.015"):
        reg.parse_for(spec, "full")


def test_one_result_shape_for_quarter_half_and_full_car():
    vs = _vehicles()
    spec = reg.parse_for(STRAIGHT, "quarter")
    runs = {m: reg.run(vs, spec, m, ("front", "rear")) for m in ("quarter", "half", "full")}
    assert runs["quarter"].wheels == runs["half"].wheels == ("front", "rear")
    assert runs["full"].wheels == ("FL", "FR", "RL", "RR")
    for m, r in runs.items():
        assert isinstance(r, reg.ScenarioRun) and r.kind == "straight_line" and r.batch == 2
        assert set(r.metrics) == set(reg.RIDE_METRICS) | {reg.HISTOGRAM}
        for k in reg.RIDE_METRICS:
            assert r[k].shape == (2, len(r.wheels)) and np.all(np.isfinite(r[k])), (m, k)
        assert r[reg.HISTOGRAM].shape[:2] == (2, len(r.wheels))
        assert r.slid is None and r.step_steer is None
    # the quarter-car columns are the quarter car of each corner run alone
    for j, corner in enumerate(("front", "rear")):
        alone = run_scenario(vs, spec, model="quarter", corner=corner)["result"].metrics
        np.testing.assert_array_equal(runs["quarter"]["fz_dlc"][:, j], alone["fz_dlc"][:, 0])
    # harder dampers: less body motion on every model (the second member has c = 5000 N s/m)
    for r in runs.values():
        assert np.all(r["travel_rms"][1] < r["travel_rms"][0])
    # a member of the batch is the batch of one
    one = runs["quarter"].member(1)
    assert one.batch == 1 and one.wheels == runs["quarter"].wheels
    np.testing.assert_array_equal(one["fz_dlc"][0], runs["quarter"]["fz_dlc"][1])


SKIDPAD = {"kind": "skidpad", "radius": 8.3, "speed": 10.0, "direction": "both", "duration": 0.5, "settle": 0.2,
           "transition": 0.2}


def test_a_skidpad_that_diverges_slid_by_the_exception_type(monkeypatch):
    """The core raises SimulationDiverged for any batch holding the c = 5000 N s/m car: that
    member alone slid (NaN metrics), the other keeps the result it has alone; the slide is a
    field of the run (ScenarioRun.slid)."""
    real_car, real_sim = H.full_car_from_vehicle, H.simulate_full_car
    dampers: dict = {}  # id(car) -> the front damper coefficient of each member

    def car_of(vs, *a, **k):
        car = real_car(vs, *a, **k)
        dampers[id(car)] = [v.front.damper.c for v in vs]
        return car

    def diverge_with_stiff(car, *a, **k):
        calls.append(car.batch)
        if max(dampers[id(car)]) > 4000:
            raise SimulationDiverged("state unbounded before t = 0.3 s with step = 0.001 s", time=0.3, step=0.001)
        return real_sim(car, *a, **k)

    calls: list = []
    monkeypatch.setattr(H, "full_car_from_vehicle", car_of)
    monkeypatch.setattr(H, "simulate_full_car", diverge_with_stiff)
    vs = _vehicles()
    spec = reg.parse_for({**SKIDPAD, "direction": "clockwise"}, "full")
    soft_alone = H.skidpad(vs[:1], spec)["clockwise"][0]
    calls.clear()
    both = H.skidpad(vs, spec)["clockwise"]
    assert calls[0] == 2 and calls[1:] == [1, 1]  # the batch, then each member alone
    assert both[1]["slid"] is True and "diverged" in both[1]["slid_reason"]
    assert np.isnan(both[1]["FL"]["fz_dlc"]) and np.isnan(both[1]["handling"]["yaw_rate_mean"])
    assert both[0]["FL"]["fz_dlc"] == soft_alone["FL"]["fz_dlc"] and both[0]["slid"] == soft_alone["slid"]
    run = reg.run(vs, reg.parse_for(SKIDPAD, "full"), "full", ("front",))
    assert run.slid.tolist() == [soft_alone["slid"], True]
    assert run.wheels == ("FL", "FR") and np.all(np.isnan(run["fz_dlc"][1])) and np.all(np.isfinite(run["fz_dlc"][0]))


def test_an_input_error_in_a_skidpad_is_not_a_slide(monkeypatch):
    """Only the divergence type is a slide: any other InputError, whatever its text, propagates."""
    def bad(*a, **k):
        raise InputError("step = 0.01: the run diverged from the spec (not a SimulationDiverged)", field="step")

    monkeypatch.setattr(H, "simulate_full_car", bad)
    with pytest.raises(InputError, match="not a SimulationDiverged"):
        H.skidpad(_vehicles(), reg.parse_for(SKIDPAD, "full"))
