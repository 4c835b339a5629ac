"""Bad event input: each an InputError naming the field and its range."""

import pytest

from damperopt.errors import InputError
from damperopt.models.events import simulate_event
from damperopt.models.scenario_registry import parse_for
from damperopt.models.vehicle import load_vehicle

VEHICLE = "examples/ure05e_vehicle.yaml"


@pytest.mark.parametrize("key, value", [("front.anti_dive", 1.2), ("rear.anti_squat", -0.1)])
def test_anti_fractions_outside_0_1(key, value):
    with pytest.raises(InputError) as exc:
        load_vehicle(VEHICLE, [f"{key}={value}"])
    msg = str(exc.value)
    assert key in msg and str(value) in msg and "1" in msg and "0" in msg


def test_a_x_beyond_the_tyres():
    v = load_vehicle(VEHICLE, [])
    spec = parse_for({"kind": "braking", "speed": 15.0, "a_x": 25.0}, "half")
    with pytest.raises(InputError) as exc:
        simulate_event(v, spec, "half")
    assert exc.value.field == "scenario.a_x" and "mu g" in str(exc.value) and "25.0" in str(exc.value)


@pytest.mark.parametrize("height", [0.0, -0.01])
def test_kerb_height_not_positive(height):
    with pytest.raises(InputError) as exc:
        parse_for({"kind": "kerb", "speed": 10.0, "kerb": {"height": height, "length": 0.3}}, "quarter")
    assert "scenario.kerb.height" in str(exc.value) and "0" in str(exc.value)


def test_kerb_shorter_than_two_road_samples():
    with pytest.raises(InputError) as exc:
        parse_for({"kind": "kerb", "speed": 10.0, "kerb": {"height": 0.02, "length": 0.015},
                   "road": {"kind": "flat", "length": 40, "dx": 0.01}}, "full")
    assert exc.value.field == "scenario.kerb.length" and "2 road samples" in str(exc.value) and "0.02" in str(exc.value)


def test_unknown_metric_names_for_an_event_scenario():
    from damperopt.optimizer.jobs import metrics_of

    assert {"settling_time", "pitch_peak", "fz_min", "lift_off_time", "fz_dlc"} <= set(metrics_of("braking", "full"))
    assert "body_jerk" not in metrics_of("kerb", "quarter")


def test_braking_duration_shorter_than_its_profile():
    with pytest.raises(InputError) as exc:
        parse_for({"kind": "braking", "speed": 10.0, "a_x": 5.0, "hold": 3.0, "duration": 2.0}, "half")
    assert exc.value.field == "scenario.duration"


def test_a_job_refuses_an_a_x_beyond_the_tyres_before_it_runs():
    import copy
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "optimizer"))
    from conftest import STRAIGHT, make_job  # the optimiser tests' URE05e job document

    from damperopt.optimizer.jobs import parse_job

    doc = make_job(model="half", scenarios=[copy.deepcopy(STRAIGHT), {"name": "brake", "kind": "braking",
                                                                     "speed": 15.0, "a_x": 25.0}])
    doc["vehicle"].update(wheelbase=1.6, cg_height=0.3, inertia={"roll": 25.0, "pitch": 95.0, "yaw": 110.0})
    with pytest.raises(InputError) as exc:
        parse_job(doc)
    assert exc.value.field == "scenarios.1.a_x" and "mu g" in str(exc.value)
    doc["scenarios"][1]["a_x"] = 9.0
    assert parse_job(doc).scenarios[1].a_x == 9.0
