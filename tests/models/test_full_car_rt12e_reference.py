"""RT12e (examples/rt12e_vehicle.yaml) against the thesis' step steer (Kostrzewski 2021, section 5).

Published: 35 deg steering-wheel angle at 30 km/h with a 0.15 s input "targets an 8 m
radius" (11 deg front wheel angle); yaw-rate overshoot 2.78-3.1 % and lateral
acceleration overshoot 12.5-14.5 % over the damper settings (table 8); damper
velocities stay below 100 mm/s in the manoeuvres (figure 31).

Model result (h = 1 ms): radius u/r = 7.89 m, yaw overshoot 2.8 %, lateral
acceleration overshoot 11.3 %, peak damper velocity 29 mm/s. Tolerances are wide
on purpose: the thesis' tyre (MF 5.2 fitted to TTC data) and inertias are not
published and are assumed in the example, so only the agreement in kind and
magnitude is checked: radius within 5 %, yaw overshoot 1-6 %, lateral-acceleration
overshoot 5-20 %, damper velocities < 100 mm/s. The roll gradient is *not* checked:
with the printed anti-roll-bar rates the model gives 0.43 deg/g against 0.69
(see the example's header).
"""

from pathlib import Path

import pytest

from damperopt.models.handling import parse_handling_scenario, step_steer
from damperopt.models.vehicle import load_vehicle

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "rt12e_vehicle.yaml"


def test_rt12e_step_steer_matches_thesis_in_kind():
    v = load_vehicle(EXAMPLE)
    u = 30 / 3.6
    spec = parse_handling_scenario({"kind": "step_steer", "speed": u, "steering_wheel_angle": 35.0,
                                    "ramp_time": 0.15, "duration": 3.0})
    m = step_steer(v, spec)[0]
    iso = m["iso7401"]
    radius = u / iso["yaw_rate"]["steady_state"]
    assert radius == pytest.approx(8.0, rel=0.05)
    assert 0.01 < iso["yaw_rate"]["overshoot"] < 0.06
    assert 0.05 < iso["lateral_acceleration"]["overshoot"] < 0.20
    assert max(m["damper_velocity_peak"].values()) < 0.1
