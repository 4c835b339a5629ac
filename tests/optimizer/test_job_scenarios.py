"""Job scenarios are validated against their own kind's spec when the job is parsed, and run
through the registry with no branch on the kind."""

import copy
import inspect
from pathlib import Path

import pytest

from damperopt.errors import InputError
from damperopt.models.handling import Skidpad
from damperopt.models.scenarios import BumpScenario, StraightLine
from damperopt.models.vehicle import load_vehicle
from damperopt.optimizer.jobs import parse_job

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "ure05e_vehicle.yaml"
FLAT = {"kind": "flat", "length": 100}


def _three(third: dict):
    """A quarter-car job whose third scenario is ``third`` (built from the job_doc fixture)."""
    def build(make_job):
        doc = make_job()
        a = doc["scenarios"][0]
        doc["scenarios"] = [a, {**copy.deepcopy(a), "name": "slow", "speed": 12.0}, {"name": "third", **third}]
        return doc
    return build


def _full(*scenarios):
    """A full-car job (the URE05e example vehicle): the straight line and ``scenarios``."""
    def build(make_job):
        doc = make_job(model="full", vehicle=load_vehicle(EXAMPLE).model_dump(exclude_none=True))
        doc["scenarios"] = [doc["scenarios"][0], *(copy.deepcopy(s) for s in scenarios)]
        return doc
    return build


STRAIGHT = {"name": "straight", "kind": "straight_line", "speed": 20.0, "settle": 1.0, "road": FLAT}


@pytest.mark.parametrize("doc, message, field", [
    (_three({"kind": "bump", "speed": -1, "road": FLAT}), r"^scenarios\.2\.speed = -1: Input should be greater than 0",
     "scenarios.2.speed"),
    (_three({"kind": "bump", "speed": 3, "road": FLAT, "tolerance": 2}), r"^scenarios\.2\.tolerance = 2: ",
     "scenarios.2.tolerance"),
    (_three({"kind": "straight_line", "speed": 3, "road": FLAT, "radius": 8}),
     r"^scenarios\.2\.radius: unknown key \(allowed keys: duration, kind, metric, name, road, role, settle, speed, step, weight\)",
     "scenarios.2.radius"),
    (_three({"kind": "straight_line", "speed": 3, "road": {"kind": "flatt"}}), r"^scenarios\.2\.road\.kind = 'flatt'",
     "scenarios.2.road.kind"),
    (_three({"kind": "skidpad", "radius": 8.3, "speed": 10}), r"^scenarios\.2\.kind = 'skidpad': needs the full-car",
     "scenarios.2.kind"),
    (_full({"name": "sk", "kind": "skidpad", "radius": 8.3, "speed": 10, "radiuss": 1}),
     r"^scenarios\.1\.radiuss: unknown key \(allowed keys: direction, duration, kind, lateral_acceleration, metric, name, "
     r"radius, road, role, settle, speed, step, transition, weight\)", "scenarios.1.radiuss"),
    (_full({"name": "sk", "kind": "skidpad", "radius": 8.3, "speed": 10, "step": 0.02}),
     r"^scenarios\.1\.step = 0\.02: Input should be less than or equal to 0\.01", "scenarios.1.step"),
    (_full({**copy.deepcopy(STRAIGHT), "name": "coarse", "step": 0.015}),
     r"^scenarios\.1\.step = 0\.015: must be <= 0\.01 s for model: full", "scenarios.1.step"),
    (_full({"name": "sw", "kind": "sine_sweep", "speed": 16, "steering_wheel_angle": 10, "role": "constraint"}),
     r"^scenarios\.1\.kind = 'sine_sweep': has no optimisation metric", "scenarios.1.kind"),
    (_full({"name": "j", "kind": "step_steer", "speed": 16, "steering_wheel_angle": 10}),
     r"^scenarios\.1\.role = 'objective': a step_steer scenario is a constraint only", "scenarios.1.role"),
])
def test_each_scenario_is_validated_against_its_own_schema_at_parse_time(doc, message, field, job_doc,
                                                                         monkeypatch):
    import damperopt.optimizer.evaluate as ev

    monkeypatch.setattr(ev, "scenario_batch", lambda *a, **k: pytest.fail("simulated a bad job"))
    with pytest.raises(InputError, match=message) as info:
        parse_job(doc(job_doc))
    assert info.value.field == field


def test_job_scenarios_are_their_kinds_specs(job_doc):
    job = parse_job(_three({"kind": "bump", "speed": 3, "road": FLAT, "role": "constraint"})(job_doc))
    assert [type(s).__mro__[2] for s in job.scenarios] == [StraightLine, StraightLine, BumpScenario]
    assert job.scenarios[2].tolerance == 0.02 and job.scenarios[2].role == "constraint"  # the spec's default
    full = parse_job(_full({"name": "sk", "kind": "skidpad", "radius": 8.3, "speed": 10})(job_doc))
    assert isinstance(full.scenarios[1], Skidpad) and full.scenarios[1].direction == "clockwise"
    assert full.scenarios[1].scenario_data()["kind"] == "skidpad" and "name" not in full.scenarios[1].scenario_data()


def test_the_evaluator_never_branches_on_a_scenario_kind():
    import damperopt.optimizer.evaluate as ev

    assert ".kind" not in inspect.getsource(ev)


def test_a_half_car_job_runs_through_the_registry(job_doc):
    """The half car's batch runner (both axles from one run) gives one window per axle,
    each containing its recommendation."""
    from damperopt.optimizer.run import run_job

    doc = job_doc(model="half", vehicle=load_vehicle(EXAMPLE).model_dump(exclude_none=True),
                   search={"axles": ["front", "rear"], "grid": {"c": 5}}, window={"points": 5})
    doc["scenarios"][0]["duration"] = 10.0
    res = run_job(parse_job(doc), None, plots=False)
    for a in ("front", "rear"):
        lo, hi = res["windows"][a]["c"]
        assert lo <= res["optimum"][a]["c"] <= hi
    assert set(res["scenarios"][0]["metrics"]["fz_dlc"]) == {"front", "rear"}
