"""Time-domain quarter car against the exact linear RMS (Lyapunov / spectral).

Tolerances: a finite record gives an RMS estimate with a statistical error of
about 1/sqrt(2 N_eff) (N_eff = record length / correlation time of the output).
Body acceleration is the slowest output (bounce, 2.2 Hz, zeta ~ 0.3; correlation
time ~ 0.3 s): 16 independent 60 s roads give N_eff ~ 3000 and a 1-sigma error of
~1.3 %, so 3 % is a > 2-sigma bound, deterministic under the fixed seeds. The
exact-discretisation integrator adds no error for a linear damper on a road
linear between samples.
"""

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

from damperopt.models.dampers import DamperBatch
from damperopt.models.equivalent import equivalent_linearisation
from damperopt.models.linear import lyapunov_rms, road_velocity_psd, spectral_rms, white_road_intensity
from damperopt.models.quarter_car import quarter_car, quarter_car_state_space, reference_damping
from damperopt.models.ride import simulate
from damperopt.roads.profile import generate, parse_road

SPEED, C_ROAD, STEP = 20.0, 2.0e-7, 1.0e-3
URE = dict(sprung_mass=69.95, unsprung_mass=8.5, spring_rate=61000.0, motion_ratio=2.0, tyre_rate=124496.0)


def _iso_roads(n_roads, duration, band=(0.011, 2.83)):
    """Road heights (steps+1, n_roads) from the project's road generator (w = 2), sampled in time."""
    steps = int(duration / STEP)
    t = np.arange(steps + 1) * STEP
    out = []
    for seed in range(1, n_roads + 1):
        road = generate(parse_road({"kind": "psd", "c": C_ROAD, "w": 2, "band": list(band), "length": SPEED * duration + 5,
                                    "dx": 0.05, "seed": seed, "tracks": "identical"}))
        out.append(np.interp(SPEED * t, road.x, road.z_left))
    return np.stack(out, axis=-1)


def _white_roads(n_roads, duration, seed=7):
    """White road velocity (w = 2) held over each step: the Lyapunov input."""
    rng = np.random.default_rng(seed)
    q = white_road_intensity(C_ROAD, SPEED)
    u = rng.normal(0.0, np.sqrt(q / STEP), (int(duration / STEP), n_roads))
    return np.concatenate([np.zeros((1, n_roads)), np.cumsum(u, axis=0) * STEP])


def test_time_domain_matches_spectral_rms_on_iso_road():
    n_roads, duration = 16, 60.0
    zr = _iso_roads(n_roads, duration)
    qc = quarter_car(**URE, damping=np.full(n_roads, 3000.0))
    res = simulate(qc, zr[:, :, None], STEP, settle=2.0)
    lin = quarter_car_state_space(qc.__class__(**{**qc.__dict__}))
    band = (0.011 * SPEED, 2.83 * SPEED)
    sp = spectral_rms(lin, lambda f: road_velocity_psd(f, SPEED, c=C_ROAD), band)[0]
    assert res.metrics["lift_off_fraction"].max() == 0.0
    for kind, key in (("fz", "fz_rms"), ("body_acc", "body_acc_rms"), ("travel", "travel_rms")):
        td = np.sqrt(np.mean(res.metrics[key][:, 0] ** 2))  # pooled over the independent roads
        ref = sp[lin.output_index(f"{kind}_corner")]
        assert td == pytest.approx(ref, rel=0.03), kind


def test_time_domain_matches_lyapunov_for_white_velocity():
    n_roads, duration = 16, 60.0
    zr = _white_roads(n_roads, duration)
    qc = quarter_car(**URE, damping=np.full(n_roads, 3000.0))
    res = simulate(qc, zr[:, :, None], STEP, settle=2.0)
    ly = lyapunov_rms(quarter_car_state_space(qc), white_road_intensity(C_ROAD, SPEED))[0]
    lin = quarter_car_state_space(qc)
    for kind, key in (("fz", "fz_rms"), ("body_acc", "body_acc_rms"), ("travel", "travel_rms"),
                      ("damper_velocity", "damper_velocity_rms")):
        td = np.sqrt(np.mean(res.metrics[key][:, 0] ** 2))
        assert td == pytest.approx(ly[lin.output_index(f"{kind}_corner")], rel=0.03), kind


def test_fz_optimal_damping_time_domain_vs_lyapunov():
    # analytic optimum (Lyapunov, w = 2)
    q = white_road_intensity(C_ROAD, SPEED)

    def fz(c):
        return lyapunov_rms(quarter_car_state_space(quarter_car(**URE, damping=c)), q)[0, 2]

    c_opt = minimize_scalar(fz, bounds=(1000, 8000), method="bounded", options={"xatol": 1.0}).x
    # time domain: a sweep on common roads (common random numbers), parabola in log c through the
    # pooled mean square. The fz_rms curve is flat at its minimum (+1 % over +-25 % in c), so the
    # sweep needs N_eff ~ 10^4 per point: 8 roads x 40 s of wheel-hop-dominated tyre load.
    cs = np.geomspace(2000, 6000, 11)
    n_roads, duration = 8, 40.0
    zr = _white_roads(n_roads, duration, seed=11)
    c_all = np.repeat(cs, n_roads)
    zr_all = np.tile(zr, (1, cs.size))
    res = simulate(quarter_car(**URE, damping=c_all), zr_all[:, :, None], STEP, settle=1.0)
    ms = (res.metrics["fz_rms"][:, 0] ** 2).reshape(cs.size, n_roads).mean(axis=1)
    p = np.polyfit(np.log(cs), ms, 2)
    c_td = np.exp(-p[1] / (2 * p[0]))
    assert c_td == pytest.approx(c_opt, rel=0.03)


def test_statistical_linearisation_within_5_percent_of_time_domain():
    # asymmetric dual-rate damper: rebound 4200, compression 1800 N s/m below 50 mm/s, 1200 above.
    # Gaussian closure neglects the non-Gaussian velocity and the mean shift (jacking): 5 %.
    n_roads, duration = 8, 60.0
    d = DamperBatch.from_dual_rate(c=np.full(n_roads, 3000.0), e_d=0.4, knee=0.05, c_high=1200.0)
    qc = quarter_car(**URE, damping=reference_damping(d, n_roads), damper=d)
    zr = _white_roads(n_roads, duration, seed=3)
    res = simulate(qc, zr[:, :, None], STEP, settle=2.0)
    eq = equivalent_linearisation(qc, intensity=white_road_intensity(C_ROAD, SPEED))
    assert eq.converged
    for kind, key in (("fz", "fz_rms"), ("body_acc", "body_acc_rms"), ("travel", "travel_rms"),
                      ("damper_velocity", "damper_velocity_rms")):
        td = np.sqrt(np.mean(res.metrics[key][:, 0] ** 2))
        assert eq.get(kind, "corner")[0] == pytest.approx(td, rel=0.05), kind
    # an asymmetric law (more rebound) jacks the car down: positive drift
    assert np.all(res.metrics["drift"] > 0)


def test_ure05e_damping_sweep_minima():
    """URE05e quarter car (van Rijk 2010, table 3.1 and section 3.2): ms 69.95 kg, mu 8.5 kg, k 61 kN/m at
    the damper, MR 2, kt 124496 N/m; road S(n) = 2e-6 n^-2 at 20 m/s; c swept 1000-8000 N s/m.

    The study reports the minimum of tyre-load RMS at 3200 N s/m and of body acceleration at
    1800 N s/m. From first principles (exact Lyapunov RMS, linear damper at the damper, MR 2),
    the minima are at 3480 N s/m (fz; the study's 3200 is 8 % lower) and 1530 N s/m (acceleration;
    the study's 1800 is 18 % higher); travel RMS falls monotonically, as the study says. The linear minima do not depend on
    the road amplitude c. Disagreement kept: the study's figure is read from a coarse sweep of a
    nonlinear time-domain model on one road, where at c = 2e-6 (ISO class C, not "very smooth")
    the tyre lifts off ~1 % of the time. We assert our own numbers to the grid step (10 N s/m).
    """
    c = np.arange(1000.0, 8001.0, 10.0)
    lin = quarter_car_state_space(quarter_car(**URE, damping=c))
    r = lyapunov_rms(lin, white_road_intensity(2e-6, 20.0))
    c_fz = c[np.argmin(r[:, lin.output_index("fz_corner")])]
    c_acc = c[np.argmin(r[:, lin.output_index("body_acc_corner")])]
    assert c_fz == pytest.approx(3480, abs=10)
    assert c_acc == pytest.approx(1530, abs=10)
    assert np.all(np.diff(r[:, lin.output_index("travel_corner")]) < 0)
    # the study's values are within 10 % (fz) and 20 % (acceleration) of ours
    assert abs(3200 / c_fz - 1) < 0.10 and abs(1800 / c_acc - 1) < 0.20


def test_nonlinear_step_convergence():
    # the residual (damper law minus its linear part, lift-off) is first order in the step:
    # halving the step from 1 ms changes the RMS by well under 1 %
    d = DamperBatch.from_dual_rate(c=[3000.0], e_d=0.4, knee=0.05, c_high=1200.0)
    qc = quarter_car(**URE, damping=reference_damping(d, 1), damper=d)
    zr = _white_roads(1, 10.0, seed=5)[:, 0]
    r1 = simulate(qc, zr[:, None], STEP, settle=1.0)
    zr2 = np.interp(np.arange(2 * (zr.size - 1) + 1) * STEP / 2, np.arange(zr.size) * STEP, zr)
    r2 = simulate(qc, zr2[:, None], STEP / 2, settle=1.0)
    for key in ("fz_rms", "body_acc_rms", "travel_rms"):
        assert r1.metrics[key][0, 0] == pytest.approx(r2.metrics[key][0, 0], rel=0.01), key
