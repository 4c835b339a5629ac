"""Full car: the front/rear split of roll damping moves the step-steer transient the way physics says.

During a step steer, before the body reaches its steady roll angle, part of the lateral load
transfer of each axle goes through its dampers (force = c * roll rate at that axle). The axle
with the stiffer dampers carries more of the transient load transfer; with load-sensitive
tyres (cornering stiffness per load falls with load) that axle loses cornering force for the
transient. Stiff rear dampers therefore make the car transiently more oversteering: the yaw
rate rises earlier and overshoots more than with the reverse split; in the steady state the
dampers carry nothing, so the steady yaw rate is the same.

Vehicle: the URE05e example with linear dampers, 1000 / 6000 N s/m (soft front / stiff rear)
against 6000 / 1000; step steer 10 deg at 16.1 m/s, 0.1 s ramp. Measured with this model
(h = 1 ms; h = 0.5 ms in brackets): yaw response time 103.14 against 103.63 ms (103.13 /
103.62), yaw overshoot 0.057 % against 0.051 % (0.059 / 0.052 %), the soft-front car's yaw
rate leads by up to 7.0e-4 rad/s (6.98e-4) and trails by at most 1.9e-4; steady states equal
to 1e-6 rad/s. Asserted with margins: the lead > 4e-4 and at least twice the trail, the
response time shorter by > 0.2 ms, the overshoot larger, the steady state equal to 1e-5.
"""

import copy
from pathlib import Path

import numpy as np

from damperopt.models.handling import parse_handling_scenario, step_steer
from damperopt.models.vehicle import load_vehicle

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "ure05e_vehicle.yaml"
STEP = {"kind": "step_steer", "speed": 16.1, "steering_wheel_angle": 10.0, "ramp_time": 0.1, "duration": 3.0}


def _car(doc, c_front, c_rear):
    d = copy.deepcopy(doc)
    d["front"]["damper"] = {"model": "linear", "c": c_front}
    d["rear"]["damper"] = {"model": "linear", "c": c_rear}
    return load_vehicle(d)


def test_stiff_rear_damping_makes_the_transient_more_oversteering():
    doc = load_vehicle(EXAMPLE).model_dump(exclude_none=True)
    soft_front, stiff_front = step_steer([_car(doc, 1000.0, 6000.0), _car(doc, 6000.0, 1000.0)],
                                         parse_handling_scenario(STEP), keep_traces=True)
    a, b = soft_front["iso7401"]["yaw_rate"], stiff_front["iso7401"]["yaw_rate"]
    assert soft_front["iso7401"]["steady"] and stiff_front["iso7401"]["steady"]
    diff = soft_front["traces"]["yaw_rate"] - stiff_front["traces"]["yaw_rate"]
    assert diff.max() > 4e-4 and diff.max() > 2 * -diff.min()
    assert b["response_time"] - a["response_time"] > 2e-4
    assert a["overshoot"] > b["overshoot"]
    assert abs(a["steady_state"] - b["steady_state"]) < 1e-5
    assert np.isfinite(diff).all()
