"""State-space references: Nowlan's quarter-car example, Lyapunov vs spectral RMS.

Provenance: D. Nowlan, "Race Car Damping" part 3 (Racecar Engineering /
ChassisSim), equation (9) and its eigenvalues as read from the article
(docs/references.md): A = [[-16.7,-200,16.7,200],[1,0,0,0],
[250,3000,-250,-18000],[0,0,1,0]], x = [xb', xb, xw', xw], eigenvalues -164.84,
-88.23, -6.818 +- 12.641i (the article's text calls the fastest mode "164.7").
"""

import numpy as np
import pytest
import scipy.linalg

from damperopt.models.half_car import half_car
from damperopt.models.linear import (lyapunov_rms, modes, pade_delay, road_velocity_psd, solve_lyapunov, spectral_rms,
                           white_road_intensity, with_delayed_input)
from damperopt.models.quarter_car import nowlan_matrix, quarter_car, quarter_car_state_space
from damperopt.models.ride import state_space

NOWLAN_A = np.array([[-16.7, -200, 16.7, 200], [1, 0, 0, 0], [250, 3000, -250, -18000], [0, 0, 1, 0]], float)
NOWLAN_EIG = np.array([-164.84, -88.23, -6.818 + 12.641j, -6.818 - 12.641j])


def _sorted(e):
    return np.array(sorted(e, key=lambda z: (round(z.real, 6), z.imag)))


def test_printed_matrix_gives_printed_eigenvalues():
    # the published eigenvalues are printed to 4-5 figures: relative 1e-4
    np.testing.assert_allclose(_sorted(np.linalg.eigvals(NOWLAN_A)), _sorted(NOWLAN_EIG), rtol=1e-4)


def test_quarter_car_reproduces_nowlan_from_physical_parameters():
    # The matrix implies (wheel rates, MR 1): K/mb = 200, K/mw = 3000 -> mb/mw = 15,
    # (K+Kt)/mw = 18000 -> Kt = 5 K, C/mw = 250 -> C/mb = 16.67, printed rounded as 16.7.
    # One mass is free; mb = 300 kg gives mw = 20 kg, K = 60 kN/m, Kt = 300 kN/m, C = 5000 N s/m.
    qc = quarter_car(300.0, 20.0, 60000.0, 1.0, 5000.0, 300000.0)
    A = nowlan_matrix(quarter_car_state_space(qc))[0]
    # every entry exact except the two printed as 16.7 (16.667 rounded): atol 0.05
    np.testing.assert_allclose(A, NOWLAN_A, atol=0.05, rtol=0)
    eig = _sorted(np.linalg.eigvals(A))
    # the rounding 16.667 -> 16.7 moves the eigenvalues by < 0.2 %
    np.testing.assert_allclose(eig, _sorted(NOWLAN_EIG), rtol=2e-3)
    # ... and the unrounded matrix has the fastest mode the article's text quotes: 164.7
    assert abs(eig[0].real + 164.7) < 0.05
    ms = modes(quarter_car_state_space(qc).select(0))
    bounce = [m for m in ms if m.name == "bounce"][0]
    # Nowlan: complex pair wn = 14.36 rad/s, zeta = 0.475 (3 figures)
    assert bounce.natural_frequency_hz * 2 * np.pi == pytest.approx(14.36, rel=2e-3)
    assert bounce.damping_ratio == pytest.approx(0.475, abs=3e-3)


def test_modes_sorted_and_real_modes_have_unit_damping_ratio():
    qc = quarter_car(300.0, 20.0, 60000.0, 1.0, 5000.0, 300000.0)
    ms = modes(quarter_car_state_space(qc).select(0))
    f = [m.natural_frequency_hz for m in ms]
    assert f == sorted(f)
    real = [m for m in ms if m.eigenvalue.imag == 0]
    assert len(real) == 2
    for m in real:
        assert m.damping_ratio >= 1.0
        assert m.natural_frequency_hz == pytest.approx(abs(m.eigenvalue) / (2 * np.pi))
        assert m.name == "wheel_hop"


def test_batched_lyapunov_matches_scipy():
    rng = np.random.default_rng(0)
    qc = quarter_car(69.95, 8.5, 61000, 2.0, rng.uniform(1000, 8000, 7), 124496, tyre_damping=50.0)
    lin = quarter_car_state_space(qc)
    Q = lin.B @ np.swapaxes(lin.B, -1, -2)
    P = solve_lyapunov(lin.A, Q)
    for i in range(7):
        ref = scipy.linalg.solve_continuous_lyapunov(lin.A[i], -Q[i])
        np.testing.assert_allclose(P[i], ref, rtol=1e-9, atol=1e-14)


def test_lyapunov_equals_spectral_integral_for_white_velocity():
    # exact identity; the wide band [1e-3, 1e4] Hz and 20000 log points limit the
    # quadrature error to < 0.1 % (the tyre-load spectrum falls as f^-2 above wheel hop)
    qc = quarter_car(69.95, 8.5, 61000, 2.0, [1500.0, 3200.0, 6000.0], 124496)
    lin = quarter_car_state_space(qc)
    q = white_road_intensity(2e-6, 20.0)
    ly = lyapunov_rms(lin, q)
    sp = spectral_rms(lin, lambda f: road_velocity_psd(f, 20.0, c=2e-6), (1e-3, 1e4), n_points=20000)
    np.testing.assert_allclose(sp, ly, rtol=1e-3)


def test_feedthrough_output_has_unbounded_white_noise_rms():
    lin = quarter_car_state_space(quarter_car(69.95, 8.5, 61000, 2.0, 3000.0, 124496, tyre_damping=100.0))
    rms = lyapunov_rms(lin, 1.0)
    assert np.isinf(rms[0, lin.output_index("fz_corner")])
    assert np.isfinite(rms[0, lin.output_index("travel_corner")])


def test_pade_delay_is_all_pass_and_half_car_lyapunov_matches_spectral_with_delay():
    Ad, Bd, Cd, Dd = pade_delay(0.08, 8)
    w = 2j * np.pi * np.array([0.5, 5.0, 20.0])
    H = np.array([(Cd @ np.linalg.solve(x * np.eye(Ad.shape[0]) - Ad, Bd) + Dd)[0, 0] for x in w])
    np.testing.assert_allclose(np.abs(H), 1.0, rtol=1e-8)
    # half car at 20 m/s, wheelbase 1.6 m: rear input delayed 0.08 s
    corner = dict(unsprung_mass=8.5, spring_rate=61000.0, motion_ratio=2.0, damping=3000.0, tyre_rate=124496.0)
    hc = half_car(139.1, 47.5, 0.795, 0.805, corner, corner)
    lin = state_space(hc)[0].select(0)
    tau, q = 1.6 / 20.0, white_road_intensity(2e-7, 20.0)
    ly = lyapunov_rms(with_delayed_input(lin, 0, 1, tau, order=10), q)
    coh = lambda f: np.array([[[1, np.exp(2j * np.pi * x * tau)], [np.exp(-2j * np.pi * x * tau), 1]] for x in f])  # noqa: E731
    sp = spectral_rms(lin, lambda f: road_velocity_psd(f, 20.0, c=2e-7), (1e-3, 1e4), n_points=20000, coherence=coh)
    # Pade order 10 is phase-exact to omega*tau ~ 10 (20 Hz): the residual error is < 1 %
    np.testing.assert_allclose(ly, sp, rtol=1e-2)
