"""Event metrics: robust to road round-off, the kerb shapes, a rough road around the kerb, jobs."""

import copy

import numpy as np
import pytest

from damperopt.errors import InputError
from damperopt.models.bump import response_metrics
from damperopt.models.events import ax_profile, simulate_event
from damperopt.models.scenario_registry import parse_for
from damperopt.models.vehicle import load_vehicle
from damperopt.roads.events import KerbEvent, event_height

VEHICLE = "examples/ure05e_vehicle.yaml"


def _decay(t, t0=1.0):
    s = np.clip(t - t0, 0, None)
    return 0.03 * np.exp(-3 * s) * np.sin(8 * s)


def test_round_off_residue_is_not_a_step():
    """A road that returns to its level leaves ~1e-11 m of residue: the same metrics as level."""
    t = np.linspace(0, 3, 3001)
    x = _decay(t)
    level = response_metrics(t, x, target=0.0, t_start=1.0)
    for residue in (1.1e-11, -3e-12):
        r = response_metrics(t, x, target=residue, t_start=1.0)
        assert r["peak_overshoot"][0] == pytest.approx(level["peak_overshoot"][0])
        assert r["settling_time"][0] == pytest.approx(level["settling_time"][0])
        assert np.isfinite(r["settling_time"][0]) and r["peak_overshoot"][0] == pytest.approx(1.0)
    # a real step is still a step
    step = response_metrics(t, 0.01 * (1 - np.exp(-5 * np.clip(t - 1, 0, None))), target=0.01, t_start=1.0)
    assert step["peak_overshoot"][0] == pytest.approx(0.0, abs=1e-3) and np.isfinite(step["settling_time"][0])


def test_the_bump_example_on_a_flat_road_reports_finite_metrics():
    from damperopt.models.scenarios import run_scenario
    import yaml

    doc = yaml.safe_load(open("examples/scenarios/bump.yaml"))
    m = run_scenario(load_vehicle(VEHICLE, []), doc, "quarter")["metrics"]["sprung_mass"]
    assert m["peak_overshoot"] == pytest.approx(1.0) and 0 < m["settling_time"] < 3.0


@pytest.mark.parametrize("shape, mid, quarter", [("half_sine", 1.0, np.sin(np.pi / 4)), ("step", 1.0, 1.0),
                                                 ("ramp", 1.0, 0.5)])
def test_kerb_shapes(shape, mid, quarter):
    ev = KerbEvent(kind="kerb", at=2.0, shape=shape, height=0.02, length=0.4)
    h = event_height(ev, [1.9, 2.1, 2.2, 2.5])
    np.testing.assert_allclose(h, [0.0, 0.02 * quarter, 0.02 * mid, 0.0], atol=1e-15)


def test_ax_profile_ramp_hold_release():
    spec = parse_for({"kind": "braking", "speed": 10.0, "a_x": 8.0, "start": 0.2, "ramp": 0.2, "hold": 1.0,
                      "release": 0.4}, "half")
    a = ax_profile(spec, [0.1, 0.3, 0.5, 1.3, 1.5, 1.9])
    np.testing.assert_allclose(a, [0.0, -4.0, -8.0, -8.0, -6.0, 0.0], atol=1e-12)  # release 1.4-1.8 s
    acc = parse_for({"kind": "acceleration", "speed": 10.0, "a_x": 8.0}, "full")
    assert ax_profile(acc, [0.5])[0] == pytest.approx(8.0)


def test_a_kerb_on_a_rough_road_runs_and_the_kerb_dominates():
    v = load_vehicle(VEHICLE, [])
    road = {"kind": "iso8608", "class": "A", "length": 60, "dx": 0.01, "seed": 3}
    rough = simulate_event(v, parse_for({"kind": "kerb", "speed": 12.0, "road": road,
                                         "kerb": {"height": 0.02, "length": 0.3}}, "half"), "half")
    plain = simulate_event(v, parse_for({"kind": "kerb", "speed": 12.0, "road": {**road, "events": []},
                                         "kerb": {"height": 1e-6, "length": 0.3}}, "half"), "half")
    assert np.all(rough.metrics["body_acc_peak"] > 3 * plain.metrics["body_acc_peak"])
    assert np.all(np.isfinite(rough.metrics["fz_dlc"]))


def test_a_road_too_short_for_the_run_names_the_duration():
    v = load_vehicle(VEHICLE, [])
    spec = parse_for({"kind": "kerb", "speed": 12.0, "duration": 3.0, "kerb": {"height": 0.02, "length": 0.3},
                      "road": {"kind": "flat", "length": 20, "dx": 0.01}}, "half")
    with pytest.raises(InputError) as exc:
        simulate_event(v, spec, "half")
    assert exc.value.field == "scenario.duration"


def _job(**scenario):
    import sys
    from pathlib import Path
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "optimizer"))
    from conftest import STRAIGHT, make_job  # the optimiser tests' URE05e job document

    return make_job(scenarios=[copy.deepcopy(STRAIGHT), scenario])


def test_jobs_take_event_metrics_and_refuse_unknown_ones():
    from damperopt.optimizer.jobs import parse_job

    kerb = {"name": "kerb", "kind": "kerb", "speed": 12.0, "kerb": {"height": 0.02, "length": 0.3},
            "metric": "settling_time", "weight": 1.0}
    doc = _job(**kerb)
    doc["constraints"] = {"metrics": [{"scenario": "kerb", "metric": "body_acc_peak", "max": 30.0}]}
    job = parse_job(doc)
    assert job.scenarios[1].metric == "settling_time"
    with pytest.raises(InputError) as exc:
        parse_job(_job(**{**kerb, "metric": "body_jerk"}))
    assert exc.value.field == "scenarios.1.metric" and "settling_time" in str(exc.value)
    doc["constraints"] = {"metrics": [{"scenario": "kerb", "metric": "pitch_jerk", "max": 1.0}]}
    with pytest.raises(InputError) as exc:
        parse_job(doc)
    assert exc.value.field == "constraints.metrics.0.metric"
    with pytest.raises(InputError) as exc:
        parse_job(_job(**{**kerb, "kerb": {"height": 0.02, "length": 0.001}}))
    assert exc.value.field == "scenarios.1.kerb.length"


def test_braking_on_a_rough_road_holds_the_closed_form_pitch_on_average():
    """On a class-A road the hold's mean pitch stays at the flat-road equilibrium: the road adds a
    pitch motion whose mean over 2.5 s is not zero for one profile (measured for seeds 4, 5, 6:
    0.01 %, 2.2 %, 1.2 % of the equilibrium); 3 % allowed, so any seed's profile passes."""
    from damperopt.models.events import pitch_equilibrium

    v = load_vehicle(VEHICLE, ["front.anti_dive=0.3"])
    spec = parse_for({"kind": "braking", "speed": 12.0, "a_x": 9.0, "start": 0.1, "ramp": 0.2, "hold": 3.0,
                      "release": 0.2, "duration": 4.0,
                      "road": {"kind": "iso8608", "class": "A", "length": 60, "dx": 0.02, "seed": 4}}, "full")
    r = simulate_event(v, spec, "full", traces=True)
    t, th = r.traces["t"], r.traces["theta"][:, 0]
    hold = (t > 0.8) & (t < 3.3)
    assert np.std(th[hold]) > 1e-5  # the road moves the body
    assert np.mean(th[hold]) == pytest.approx(pitch_equilibrium(v, -9.0, "full"), rel=0.03)
