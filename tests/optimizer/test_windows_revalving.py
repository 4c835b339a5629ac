"""Adjustment windows and revalving specifications against the URE05e study (van Rijk 2010, ch. 4).

The study's final specification: c in [3000, 4000] N s/m, e_d in [0.2, 0.6], high-speed
1500 N s/m, knee 50 mm/s -> low-speed rebound 3600-6400, compression 1200-3200 N s/m;
with C_crit = 2 sqrt(61000 * 69.95) = 4131 N s/m, damping ratios compression 0.29-0.77,
rebound 0.87-1.55, high speed 0.36 (printed to two decimals, hence abs=0.005).
"""

import numpy as np
import pandas as pd
import io
import pytest

from damperopt.models.damping import critical_damping
from damperopt.models.dampers import DualRateDamper, damper_force
from damperopt.optimizer.revalving import RevalvingSpec, axle_revalving
from damperopt.optimizer.windows import AxleWindow, coefficient_ranges, damping_ratio_ranges, envelope, shrink_to_feasible

STUDY = {"c": (3000.0, 4000.0), "e_d": (0.2, 0.6)}
FIXED = {"c": 3000.0, "e_d": 0.3, "knee": 0.05, "c_high": 1500.0}


def test_window_corners_give_the_study_coefficients_and_ratios():
    r = coefficient_ranges(STUDY, FIXED)
    assert r["low_speed_rebound"] == pytest.approx((3600, 6400))
    assert r["low_speed_compression"] == pytest.approx((1200, 3200))
    assert r["high_speed_compression"] == r["high_speed_rebound"] == (1500, 1500)
    c_crit = float(critical_damping(61000, 69.95))
    assert c_crit == pytest.approx(4131, abs=0.5)
    z = damping_ratio_ranges(r, c_crit)
    assert z["low_speed_compression"] == pytest.approx((0.29, 0.77), abs=0.005)
    assert z["low_speed_rebound"] == pytest.approx((0.87, 1.55), abs=0.005)
    assert z["high_speed"] == pytest.approx((0.36, 0.36), abs=0.005)


def test_envelope_is_exactly_min_and_max_of_scenario_optima():
    optima = {"straight": {"c": 2400.0, "e_d": 0.25}, "skidpad_cw": {"c": 3950.0, "e_d": 0.6},
              "skidpad_ccw": {"c": 3400.0, "e_d": 0.45}}
    w = envelope(optima)
    assert w.params == {"c": (2400.0, 3950.0), "e_d": (0.25, 0.6)}
    assert w.bound_by == {"c": ["straight", "skidpad_cw"], "e_d": ["straight", "skidpad_cw"]}


def test_infeasible_part_of_the_envelope_is_removed():
    """A step-steer limit that forbids c < 3000 (the study's J-turn confined c to 3000-6000)."""
    w = AxleWindow({"c": (2400.0, 3950.0), "e_d": (0.25, 0.6)},
                   {"c": ["straight", "skidpad"], "e_d": ["straight", "skidpad"]})
    calls = []

    def feasible(cands):
        calls.append(len(cands))
        return [(p["c"] >= 3000.0 and p["e_d"] <= 0.5, None if p["c"] >= 3000 and p["e_d"] <= 0.5 else "jturn")
                for p in cands]

    s = shrink_to_feasible(w, {"c": 3500.0, "e_d": 0.3}, feasible, points=156)
    assert s.params["c"][0] >= 3000.0 and s.params["c"][0] < 3011.0  # grid step 10 N s/m
    assert s.params["c"][1] == 3950.0
    assert 0.49 < s.params["e_d"][1] <= 0.5 and s.params["e_d"][0] == 0.25
    assert s.bound_by["c"] == ["jturn", "skidpad"] and s.bound_by["e_d"] == ["straight", "jturn"]
    assert len(calls) == 2


def test_every_revalving_number_is_the_damper_law_at_that_velocity():
    current = DualRateDamper(c=3000, e_d=0.3, knee=0.05, c_high=1500)
    v = [0.0125, 0.025, 0.05, 0.075, 0.1, 0.15, 0.2, 0.25, 0.3]
    a = axle_revalving("front", current, {**STUDY, "knee": (0.05, 0.05), "c_high": (1500, 1500)}, v)
    assert a.header["current_damper_model"] == "dual_rate"
    corners = [DualRateDamper(c=c, e_d=e, knee=0.05, c_high=1500) for c in (3000, 4000) for e in (0.2, 0.6)]
    for i, vel in enumerate(v):
        comp = [float(damper_force(s, vel)) for s in corners]
        reb = [-float(damper_force(s, -vel)) for s in corners]
        assert a.compression_min[i] == pytest.approx(min(comp), rel=1e-12)
        assert a.compression_max[i] == pytest.approx(max(comp), rel=1e-12)
        assert a.rebound_min[i] == pytest.approx(min(reb), rel=1e-12)
        assert a.rebound_max[i] == pytest.approx(max(reb), rel=1e-12)
        assert a.current_compression[i] == pytest.approx(float(damper_force(current, vel)))
        assert a.current_rebound[i] == pytest.approx(-float(damper_force(current, -vel)))
    # below the knee: compression 1200-3200 N s/m times v; above it the 1500 N s/m slope
    assert a.compression_min[1] == pytest.approx(1200 * 0.025)
    assert a.rebound_max[1] == pytest.approx(6400 * 0.025)
    assert a.compression_max[-1] == pytest.approx(3200 * 0.05 + 1500 * 0.25)
    spec = RevalvingSpec({"vehicle": "URE05e", "job": "t", "spec_hash": "abc"}, (a,))
    df = pd.read_csv(io.StringIO(spec.to_csv()))
    assert list(df.columns)[1:] == ["velocity_m_s", "compression_min_N", "compression_max_N", "rebound_min_N",
                                    "rebound_max_N", "current_compression_N", "current_rebound_N"]
    assert np.all(df.filter(like="_N").to_numpy() >= 0)
    md = spec.to_markdown("damper_curves.png")
    assert "| 0.025 | 30 | 80 |" in md and "damper_curves.png" in md
