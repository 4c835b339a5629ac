"""Full car: dampers change the step-steer response; bad input; a skidpad the tyres cannot hold.

Vehicle: the URE05e example (examples/ure05e_vehicle.yaml) as it was when these values
were measured, without anti-roll bars (the example has since gained the study's bars), with linear dampers
c = 1000 and c = 6000 N s/m on all four corners, step steer of 10 deg at 16.1 m/s
(58 km/h, the study's speed), 0.1 s ramp. Values measured with this model (h = 1 ms)
and asserted with margins:

* peak roll rate falls from 0.196 to 0.100 rad/s (about -49 %); asserted: ratio < 0.6;
* yaw rate: the trace changes by up to 1.06e-3 rad/s (0.27 % of the 0.390 rad/s
  steady state) during the transient, the yaw overshoot falls from 0.082 % to 0.077 %
  and the yaw response time grows from 101.9 to 102.6 ms; the lateral-acceleration
  overshoot rises from 0.16 % to 0.22 %. With the assumed example tyres the car is
  heavily yaw-damped, so the yaw effect is small. Step check (h = 0.5 ms): roll-rate
  peaks and the trace difference move by < 0.05 %, each overshoot by < 3 %; the
  overshoot *difference* (4.8e-5 at 1 ms, 3.2e-5 at 0.5 ms) is barely resolved, only
  its sign is asserted.
  Asserted: trace difference > 5e-4 rad/s, yaw overshoot lower, response time longer,
  steady state unchanged (1e-4).
* contrast: with load-proportional linear tyres (Fy = c Fz alpha, no load
  sensitivity) the yaw effect roughly halves (5.6e-4 rad/s, what remains comes
  from the jacking forces changing the axle loads); asserted: < 0.75 of the
  load-sensitive difference.

Error cases: one parametrized table matching the message (field path and range).
"""

import copy
from pathlib import Path

import numpy as np
import pytest

from damperopt.models.handling import parse_handling_scenario, skidpad, step_steer
from damperopt.models.vehicle import load_vehicle
from damperopt.errors import InputError

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "ure05e_vehicle.yaml"


def _doc():
    doc = load_vehicle(EXAMPLE).model_dump(exclude_none=True)
    for ax in ("front", "rear"):  # the car the reference values were measured on: no anti-roll bars
        doc[ax]["anti_roll_stiffness"] = 0.0
    return doc


def _with_dampers(doc, c):
    d = copy.deepcopy(doc)
    for ax in ("front", "rear"):
        d[ax]["damper"] = {"model": "linear", "c": c}
    return load_vehicle(d)


STEP = {"kind": "step_steer", "speed": 16.1, "steering_wheel_angle": 10.0, "ramp_time": 0.1, "duration": 3.0}


def test_low_speed_damping_changes_roll_and_yaw_response():
    doc = _doc()
    soft, stiff = step_steer([_with_dampers(doc, 1000.0), _with_dampers(doc, 6000.0)],
                             parse_handling_scenario(STEP), keep_traces=True)
    rs, rh = soft["iso7401"]["roll_rate_peak"], stiff["iso7401"]["roll_rate_peak"]
    assert rh / rs < 0.6
    ys, yh = soft["traces"]["yaw_rate"], stiff["traces"]["yaw_rate"]
    diff = np.max(np.abs(ys - yh))
    assert diff > 5e-4
    assert stiff["iso7401"]["yaw_rate"]["overshoot"] < soft["iso7401"]["yaw_rate"]["overshoot"]
    assert stiff["iso7401"]["yaw_rate"]["response_time"] > soft["iso7401"]["yaw_rate"]["response_time"]
    # same steady state: dampers do not change the steady-state yaw gain
    assert stiff["iso7401"]["yaw_rate"]["steady_state"] == pytest.approx(
        soft["iso7401"]["yaw_rate"]["steady_state"], rel=1e-4)

    # contrast: load-proportional linear tyres (no load sensitivity) -> the dampers barely matter
    d = copy.deepcopy(doc)
    for ax in ("front", "rear"):
        d[ax]["tyre"]["lateral"] = {"model": "linear", "nominal_load": 700.0, "cornering_stiffness": 25.0,
                                    "relaxation_length": 0.25}
    s2, h2 = step_steer([_with_dampers(d, 1000.0), _with_dampers(d, 6000.0)], parse_handling_scenario(STEP),
                        keep_traces=True)
    diff2 = np.max(np.abs(s2["traces"]["yaw_rate"] - h2["traces"]["yaw_rate"]))
    assert diff2 < 0.75 * diff


def test_skidpad_beyond_the_tyres_reports_a_slide():
    v = load_vehicle(EXAMPLE)
    spec = parse_handling_scenario({"kind": "skidpad", "radius": 8.3, "lateral_acceleration": 25.0,
                                    "direction": "clockwise", "duration": 3.0})
    m = skidpad(v, spec)["clockwise"][0]
    assert m["slid"] is True
    assert "tyres cannot" in m["slid_reason"] or "left the path" in m["slid_reason"]


def _no_lateral():
    d = _doc()
    del d["front"]["tyre"]["lateral"]
    return load_vehicle(d)


@pytest.mark.parametrize("vehicle, scenario, match", [
    (_no_lateral, {"kind": "skidpad", "radius": 8.3, "speed": 10.0},
     r"front\.tyre\.lateral: required by the skidpad scenario"),
    (_no_lateral, dict(STEP), r"front\.tyre\.lateral: required by the step_steer scenario"),
    (None, {"kind": "skidpad", "speed": 2.0, "lateral_acceleration": 10.0},
     r"scenario\.speed = 2\.0: too low for lateral_acceleration = 10\.0 .* must be > 3\.46"),
    (None, {"kind": "skidpad", "radius": 1.0, "speed": 3.0},
     r"scenario\.radius = 1\.0: must be larger than the track \(1\.2 m\)"),
    (None, {"kind": "skidpad", "radius": 8.3}, r"give exactly two of radius, speed and lateral_acceleration"),
    (None, {"kind": "skid_pad", "radius": 8.3}, r"scenario\.kind = 'skid_pad': must be one of straight_line, skidpad"),
    (None, dict(STEP, ramp_time=-0.1), r"scenario\.ramp_time"),
])
def test_bad_input(vehicle, scenario, match):
    v = vehicle() if vehicle else load_vehicle(EXAMPLE)
    with pytest.raises(InputError, match=match):
        spec = parse_handling_scenario(scenario)
        if spec.kind == "skidpad":
            skidpad(v, spec)
        else:
            step_steer(v, spec)
