"""Full car: straight line (two-track road, rear delay), ramp and pulse steer, sine sweep.

Provenance and tolerances:
* straight line on *identical* left/right tracks: the left and right wheels see the same
  road, so by symmetry their metrics agree to round-off (1e-9), the roll and yaw stay
  zero (1e-9), and the rear axle's input is the front's delayed by wheelbase / speed;
* pulse steer: the response peak lags the input peak (positive lag) and the first lobe
  ends after the input's half period;
* sine sweep: low-frequency yaw gain per degree matches the step-steer steady-state
  gain per degree within 5 % (the H1 estimate at 0.3 Hz of a response whose yaw
  bandwidth is several Hz: the difference is the |H(0.3 Hz)| / |H(0)| roll-off plus
  spectral leakage), and the phase lags.
"""

from pathlib import Path

import numpy as np
import pytest

from damperopt.models.handling import parse_handling_scenario, step_steer, straight_line
from damperopt.models.vehicle import load_vehicle

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "ure05e_vehicle.yaml"


def test_straight_line_identical_tracks_symmetric():
    v = load_vehicle(EXAMPLE)
    spec = parse_handling_scenario({"kind": "straight_line", "speed": 20.0, "settle": 1.0, "duration": 4.0,
                                    "road": {"kind": "psd", "c": 2e-6, "w": 2.0, "length": 120, "dx": 0.05,
                                             "seed": 1, "band": [0.05, 10.0], "tracks": "identical"}})
    m = straight_line(v, spec)[0]
    for left, right in (("FL", "FR"), ("RL", "RR")):
        assert m[left]["fz_rms"] > 1.0
        assert m[left]["fz_rms"] == pytest.approx(m[right]["fz_rms"], rel=1e-9)
    assert abs(m["handling"]["roll_angle_mean"]) < 1e-9 and abs(m["handling"]["yaw_rate_mean"]) < 1e-9


def test_ramp_pulse_and_sweep_run_and_behave():
    v = load_vehicle(EXAMPLE)
    ramp = step_steer(v, parse_handling_scenario({"kind": "ramp_steer", "speed": 16.1, "steering_wheel_angle": 10,
                                                  "steering_wheel_rate": 40, "duration": 3.0}))[0]
    assert ramp["iso7401"]["yaw_rate"]["response_time"] > 0.1  # the ramp lasts 0.25 s
    pulse = step_steer(v, parse_handling_scenario({"kind": "pulse_steer", "speed": 16.1, "steering_wheel_angle": 10,
                                                   "period": 0.4, "duration": 2.5}))[0]
    for key in ("yaw_rate", "lateral_acceleration"):
        p = pulse["pulse"][key]
        assert p["peak_time_lag"] > 0
        assert p["zero_crossing_time"] > 0.2 - 0.4 / 12
    step = step_steer(v, parse_handling_scenario({"kind": "step_steer", "speed": 16.1, "steering_wheel_angle": 2,
                                                  "duration": 3.0}))[0]
    gain0 = step["iso7401"]["yaw_rate"]["steady_state"] / 2.0
    sweep = step_steer(v, parse_handling_scenario({"kind": "sine_sweep", "speed": 16.1, "steering_wheel_angle": 2,
                                                   "f_start": 0.2, "f_end": 2.0, "duration": 20.0,
                                                   "step": 0.002}))[0]
    s = sweep["sweep"]["yaw_rate"]
    f = np.array(s["frequency_hz"])
    g = np.interp(0.3, f, s["gain"])
    assert g == pytest.approx(gain0, rel=0.05)
    assert s["phase_deg"][-1] < 0
