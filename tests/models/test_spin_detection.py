"""A step steer that spins, or never reaches a steady state, is reported as such.

References: steady-state cornering at constant speed has no sideslip rate, so in body
axes a_y = dv_y/dt + u r = u r (a kinematic identity, not a model result); a spin is a
body sideslip atan(v_y / u) beyond the scenario's threshold. The full-car case is the
URE05e study's J-turn at its full severity (90 deg at the steering wheel, 58 km/h), which
at the assumed steering ratio 4.5 is a 20 deg road-wheel step, far beyond what the tyres
can hold: the car must be reported as spun with no ISO 7401 numbers.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from damperopt.models import iso7401
from damperopt.models.handling import parse_handling_scenario, step_steer
from damperopt.models.scenario_registry import ScenarioRun
from damperopt.models.vehicle import load_vehicle

ROOT = Path(__file__).resolve().parents[2]
U = 16.1  # [m/s]


def _first_order(t, t0, final, tau=0.15):
    return np.where(t < t0, 0.0, final * (1 - np.exp(-(t - t0) / tau)))


def test_steady_cornering_is_steady():
    t = np.arange(0, 3.0, 1e-3)
    r = _first_order(t, 0.5, 0.6)
    ay = U * r + np.gradient(_first_order(t, 0.5, 0.3, 0.1), t)  # v_y settles: dv_y/dt -> 0
    vy = _first_order(t, 0.5, 0.3, 0.1)
    st = iso7401.limit_state(t, 0.5, U, r, ay, vy)
    assert st["steady"] and not st["spun"] and st["reason"] is None
    assert st["sideslip_peak"] == pytest.approx(np.arctan2(0.3, U), rel=1e-6)


def test_growing_sideslip_is_no_steady_state():
    t = np.arange(0, 3.0, 1e-3)
    r = _first_order(t, 0.5, 0.5)
    beta_rate = 0.05  # [rad/s]: the sideslip keeps growing, 2.6 deg by the end (no spin yet)
    vy = np.where(t < 0.5, 0.0, U * beta_rate * (t - 0.5))
    ay = U * r + np.gradient(vy, t)
    st = iso7401.limit_state(t, 0.5, U, r, ay, vy)
    assert not st["spun"] and not st["steady"]
    assert "no steady state" in st["reason"] and "2.86 deg/s" in st["reason"]  # 0.05 rad/s


def test_sideslip_beyond_the_threshold_is_a_spin():
    t = np.arange(0, 3.0, 1e-3)
    vy = np.where(t < 0.5, 0.0, U * np.tan(np.radians(8.0)) * (t - 0.5))  # reaches 20 deg
    r = _first_order(t, 0.5, 0.5)
    st = iso7401.limit_state(t, 0.5, U, r, U * r, vy, spin_sideslip=np.radians(15))
    assert st["spun"] and not st["steady"] and "the car spun" in st["reason"]
    m = iso7401.step_steer_metrics(t, np.where(t < 0.5, 0, 90.0), {"yaw_rate": r}, state=st)
    assert m["yaw_rate"]["steady_state"] is None and m["yaw_rate"]["overshoot"] is None
    assert m["yaw_rate"]["passes"] is False and m["spun"] is True


@pytest.fixture(scope="module")
def ure05e():
    return load_vehicle(ROOT / "examples" / "ure05e_vehicle.yaml")


def test_the_studys_90_degree_j_turn_is_reported_as_a_spin(ure05e):
    spec = parse_handling_scenario({"kind": "step_steer", "speed": U, "steering_wheel_angle": 90,
                                    "delay": 0.5, "ramp_time": 0.1, "duration": 2.5, "step": 0.001})
    m = step_steer([ure05e], spec)[0]["iso7401"]
    assert m["spun"] is True and m["steady"] is False
    assert m["sideslip_peak"] > np.radians(15)
    for resp in ("yaw_rate", "lateral_acceleration"):
        assert m[resp]["steady_state"] is None and m[resp]["passes"] is False


def test_a_moderate_j_turn_is_steady_with_numbers(ure05e):
    spec = parse_handling_scenario({"kind": "step_steer", "speed": U, "steering_wheel_angle": 20,
                                    "delay": 0.5, "ramp_time": 0.1, "duration": 3.0, "step": 0.001})
    m = step_steer([ure05e], spec)[0]["iso7401"]
    assert m["spun"] is False and m["steady"] is True
    assert m["yaw_rate"]["steady_state"] > 0 and m["yaw_rate"]["overshoot"] is not None


def test_a_spin_makes_the_step_steer_constraint_infeasible_with_its_reason():
    from damperopt.optimizer.evaluate import violations
    from damperopt.optimizer.jobs import load_job

    job = load_job(ROOT / "examples" / "ure05e.yaml")
    jturn = next(s for s in job.scenarios if s.kind == "step_steer")
    nan, ok = np.nan, 0.05
    step = {r: {"overshoot": np.array([nan, ok]), "response_time": np.array([nan, 0.1]),
                "settling_time": np.array([nan, 0.3]), "steady_state": np.array([nan, 0.4])}
            for r in ("yaw_rate", "lateral_acceleration")}
    run = ScenarioRun("step_steer", ("FL", "FR", "RL", "RR"), {"travel_peak": np.full((2, 4), 0.001)},
                      step_steer=step, unsteady=np.array([True, False]))
    v = load_vehicle(ROOT / "examples" / "ure05e_vehicle.yaml")
    (ex_spun, what_spun), (ex_ok, what_ok) = violations(job, jturn, run, [v, v])
    assert ex_spun > 0 and what_spun == "jturn: the car spun or reached no steady state"
    assert ex_ok <= 0 and what_ok is None
