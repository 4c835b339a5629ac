"""Bump scenario metrics: settling time, overshoot, steady-state error.

References: the closed-form second-order step (Ogata, Modern Control Engineering,
section 5-3: overshoot exp(-pi zeta / sqrt(1 - zeta^2))); the half-car test rig of
the smart-damper thesis (200 kg, 26.042 kg m^2, a = b = 0.625 m, k 50 kN/m, c 1814 N s/m, mu
19 kg, kt 151.5 kN/m, ct 1400 N s/m, 1.6 m/s over a 0.34 m x 0.06 m half-sine
bump), whose measured passive settling time is 1.3 s (front bump) and whose rear
wheel meets the bump 0.78 s after the front.
"""

import numpy as np
import pytest

from damperopt.models.bump import response_metrics
from damperopt.models.eighth_car import step_response
from damperopt.models.half_car import half_car
from damperopt.models.ride import simulate
from damperopt.models.scenarios import parse_scenario, run_scenario
from damperopt.models.vehicle import load_vehicle

# URE05e corner data (van Rijk 2010, table 3.1: ms 69.95/69.15 kg, mu 8.5/8.75 kg, k 61000 N/m at the
# damper, MR 2, kt 124496 N/m); wheelbase 1.6 m and pitch inertia 95 kg m^2 assumed.
_corner = {"spring_rate": 61000.0, "motion_ratio": 2.0, "tyre": {"vertical_rate": 124496.0, "vertical_damping": 0.0},
           "damper": {"model": "dual_rate", "c": 3000.0, "e_d": 0.3, "knee": 0.05, "c_high": 1500.0}}

URE05E = {
    "name": "URE05e", "wheelbase": 1.6, "inertia": {"roll": 25.0, "pitch": 95.0, "yaw": 110.0},
    "front": _corner | {"corner_sprung_mass": 69.95, "unsprung_mass": 8.5},
    "rear": _corner | {"corner_sprung_mass": 69.15, "unsprung_mass": 8.75,
                       "damper": {"model": "dual_rate", "c": 3000.0, "e_d": 0.2, "knee": 0.05, "c_high": 1500.0}},
}


def test_metrics_of_a_closed_form_step():
    m, k, c, h = 250.0, 80000.0, 2000.0, 0.05
    t = np.linspace(0, 3, 30001)
    x = step_response(t, h, m, k, c)
    r = response_metrics(t, x, target=h)
    zeta = c / (2 * np.sqrt(k * m))
    # the base-excited mass overshoots more than exp(-pi zeta/sqrt(1-zeta^2)) (the damper also
    # pushes it); compare against the closed form's own peak instead, to the sample spacing
    assert r["peak_overshoot"][0] == pytest.approx((x.max() - h) / h, rel=1e-3)
    assert r["peak_overshoot"][0] > np.exp(-np.pi * zeta / np.sqrt(1 - zeta**2))
    assert abs(r["steady_state_error"][0]) < 1e-6
    # settling: last time outside the 2 % band, by brute force
    out = np.nonzero(np.abs(x - h) > 0.02 * h)[0]
    assert r["settling_time"][0] == pytest.approx(t[out[-1] + 1], abs=1e-9)


def test_seed003_rig_bump_front_then_rear():
    rig = dict(unsprung_mass=19.0, spring_rate=50000.0, motion_ratio=1.0, damping=1814.0, tyre_rate=151500.0,
               tyre_damping=1400.0)
    hc = half_car(200.0, 26.042, 0.625, 0.625, rig, rig)
    v, step = 1.6, 1e-3
    t = np.arange(int(4.0 / step) + 1) * step

    def bump(x):
        return np.where((x >= 0) & (x <= 0.34), 0.06 * np.sin(np.pi * np.clip(x, 0, 0.34) / 0.34), 0.0)

    x = v * t - 0.5
    zr = np.stack([bump(x), bump(x - 1.25)], axis=-1)  # rear 1.25 m behind: 0.78 s later
    moving = np.nonzero(zr[:, 1] > 0)[0][0] * step - np.nonzero(zr[:, 0] > 0)[0][0] * step
    assert moving == pytest.approx(1.25 / v, abs=2 * step)
    res = simulate(hc, zr, step, keep_traces=True)
    r = response_metrics(res.time, res.traces["z"][:, 0], target=0.0, t_start=0.5 / v, height=0.06)
    # Recorded: 2 % settling of the CG 1.65 s after the front bump (both bumps); the thesis
    # measured 2 s for both bumps and 1.3 s for one. Same order: within 30 % of 2 s.
    assert r["settling_time"][0] == pytest.approx(1.65, abs=0.05)
    assert abs(r["settling_time"][0] - 2.0) / 2.0 < 0.3
    assert abs(r["steady_state_error"][0]) < 1e-6


def test_bump_scenario_through_the_scenario_runner():
    sc = {"kind": "bump", "speed": 2.0, "duration": 3.0,
          "road": {"kind": "flat", "length": 12, "dx": 0.01,
                   "events": [{"kind": "step", "at": 1.0, "height": 0.02}]}}
    out = run_scenario(load_vehicle(URE05E), sc, model="half")
    sm = out["metrics"]["sprung_mass"]
    assert out["scenario"] == "bump" and set(out["metrics"]) == {"front", "rear", "sprung_mass"}
    assert abs(sm["steady_state_error"]) < 1e-3 and sm["settling_time"] > 0
    assert parse_scenario({"scenario": sc}).kind == "bump"
