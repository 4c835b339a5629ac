"""Eighth car (S. Rath, "1/8 Car Single DOF Vibration Model Study with
Inertance", IUPUI): first-principles SI figures for the paper's four vehicles,
closed-form step and free response, transmissibility, root locus, Coulomb damping.

What the paper's table 3 gets wrong (checked here): its figures are
  static deflection = W/k, natural frequency = sqrt(k/m), C_crit = 2 sqrt(k m)
with k in lbf/in and m in slug, and *without* the motion ratio it lists.
- The static deflections (0.719, 0.227, 0.337, 1.023 in) are right for W/k with k
  the spring rate (lbf and in are consistent), but ignore MR: at the wheel the
  deflection is W MR^2 / k.
- slug is lbf s^2/ft, so lbf/in over slug is 12 s^-2: the printed natural
  frequencies are sqrt(12) = 3.46 times too LOW and the critical damping sqrt(12)
  times too HIGH (in lbf s/in); the printed damping ratios (0.156, 0.178, 0.216)
  are therefore 3.46 times too low as well.
- The Indy Lights mass is 12.58 slug (table 3 figures are computed from 12.58,
  not the 2.58 of table 1); the F-150 motion ratio is 1.5 (not 15).
"""

import numpy as np
import pytest
import scipy.signal

from damperopt.models.eighth_car import (coulomb_equivalent_damping, coulomb_free_response, eighth_car,
                               eighth_car_state_space, free_response, root_locus, step_response,
                               transmissibility)
from damperopt.models.linear import frequency_response, modes

SLUG = 14.5939029  # [kg]
LBF_IN = 175.126835  # [N/m]
LBF_S_IN = 175.126835  # [N s/m]
INCH = 0.0254
G = 9.80665

# (name, mass [slug], motion ratio, spring [lbf/in]; printed: deflection [in], wn [rad/s], Ccrit [lbf s/in])
RATH = [
    ("F-production Miata", 16.77, 1.4, 750, 0.719, 6.688, 224.30),
    ("USF2000", 7.76, 1.2, 1100, 0.227, 11.906, 184.73),
    ("Indy Lights", 12.58, 1.15, 1200, 0.337, 9.767, 245.73),
    ("Ford F-150", 42.92, 1.5, 1350, 1.023, 5.608, 481.42),
]


@pytest.mark.parametrize("name,m_slug,mr,k_lbf_in,d_in,wn_printed,cc_printed", RATH)
def test_rath_vehicles_from_first_principles(name, m_slug, mr, k_lbf_in, d_in, wn_printed, cc_printed):
    m, k = m_slug * SLUG, k_lbf_in * LBF_IN
    # the paper's own formulas, in SI, without the motion ratio (as the paper did)
    e1 = eighth_car(m, k, motion_ratio=1.0)
    # printed deflection W/k: consistent units, so it must match to its 3 figures
    assert e1.static_deflection_wheel / INCH == pytest.approx(d_in, abs=1.5e-3)
    # printed wn and Ccrit are off by exactly sqrt(12) (lbf/in used with slug); 4-5 figures printed
    assert e1.natural_frequency == pytest.approx(wn_printed * np.sqrt(12.0), rel=1e-3)
    assert e1.critical_damping_wheel / LBF_S_IN == pytest.approx(cc_printed / np.sqrt(12.0), rel=1e-3)
    # with the motion ratio (spring at the damper, MR = wheel/damper): wheel rate k/MR^2
    e = eighth_car(m, k, motion_ratio=mr)
    assert e.static_deflection_wheel == pytest.approx(e1.static_deflection_wheel * mr**2, rel=1e-12)
    assert e.natural_frequency == pytest.approx(e1.natural_frequency / mr, rel=1e-12)
    assert e.critical_damping_wheel == pytest.approx(e1.critical_damping_wheel / mr, rel=1e-12)


def test_rath_damping_ratios_are_sqrt12_too_low():
    # paper: F-150 at 75 lbf s/in -> 0.156; USF2000 and Miata at 40 -> 0.216 and 0.178
    for (name, ms, mr, k, *_), c, printed in ((RATH[3], 75, 0.156), (RATH[1], 40, 0.216), (RATH[0], 40, 0.178)):
        e = eighth_car(ms * SLUG, k * LBF_IN, 1.0, damping=c * LBF_S_IN)
        # printed to 3 figures: 0.5 % (plus the paper's rounding of C_crit)
        assert e.damping_ratio == pytest.approx(printed * np.sqrt(12.0), rel=5e-3)


@pytest.mark.parametrize("c,b", [(2000.0, 0.0), (2000.0, 7.3), (25000.0, 0.0), (2 * np.sqrt(80000 * 250.0), 0.0)])
def test_step_response_closed_form_matches_transfer_function(c, b):
    # closed form vs scipy.signal's independent step of X/U = (b s^2 + c s + k)/((m+b)s^2 + c s + k);
    # both exact: tolerance is float round-off (1e-9 of the step)
    m, k, h = 250.0, 80000.0, 0.1
    t = np.linspace(0, 2, 2001)
    x = step_response(t, h, m, k, c, b)
    if b == 0:
        _, y = scipy.signal.step(([c, k], [m + b, c, k]), T=t)
        np.testing.assert_allclose(x, h * y, atol=1e-9)
    else:
        # proper TF with a jump at t = 0: step = b/M + step of the strictly proper rest
        M = m + b
        num = [c - b * c / M, k - b * k / M]
        _, y = scipy.signal.step((num, [M, c, k]), T=t)
        np.testing.assert_allclose(x, h * (b / M + y), atol=1e-9)
    assert x[-1] == pytest.approx(h, rel=1e-3)


def test_free_response_and_inerter_roots():
    m, k, c, b = 113.0, 1100 * LBF_IN, 10 * LBF_S_IN, 0.5 * SLUG
    t = np.linspace(0, 1.0, 101)
    x = free_response(t, 0.1, 0.3, m, k, c, b)
    M = m + b
    from scipy.integrate import solve_ivp
    sol = solve_ivp(lambda _, y: [y[1], (-k * y[0] - c * y[1]) / M], (0, 1), [0.1, 0.3], t_eval=t,
                    rtol=1e-11, atol=1e-13)
    np.testing.assert_allclose(x, sol.y[0], atol=1e-8)  # integrator tolerance
    # Rath: s = (wn/A)(-zeta +- i sqrt(A - zeta^2)), A = 1 + b/m, wn = sqrt(k/m), zeta = c/2sqrt(km)
    A, wn, z = 1 + b / m, np.sqrt(k / m), c / (2 * np.sqrt(k * m))
    rath = (wn / A) * (-z + 1j * np.sqrt(A - z**2))
    roots = root_locus(m, k, [c], b)[0]
    assert roots[0] == pytest.approx(rath, rel=1e-12)


def test_root_locus_meets_real_axis_at_critical_damping():
    m, k = 250.0, 80000.0
    cc = 2 * np.sqrt(k * m)
    r = root_locus(m, k, [0.0, 0.5 * cc, cc, 2 * cc])
    assert r[0, 0].real == 0 and r[0, 0].imag == pytest.approx(np.sqrt(k / m))
    assert abs(r[2, 0] - r[2, 1]) < 1e-6 * abs(r[2, 0])
    assert np.all(r[3].imag == 0)
    np.testing.assert_allclose(np.abs(r[:2]), np.sqrt(k / m), rtol=1e-12)  # circle of radius wn


@pytest.mark.parametrize("b", [0.0, 0.5 * SLUG])
def test_transmissibility_formula_matches_state_space(b):
    # Rath's magnification factor vs the exact state-space response x/u (displacement);
    # independent derivations, so agreement to round-off
    m, k, c = 7.76 * SLUG, 1100 * LBF_IN, 20 * LBF_S_IN
    car = eighth_car(m, k, 1.0, c, b)
    lin = eighth_car_state_space(car)
    wn = np.sqrt(k / m)
    r = np.linspace(0.05, 3, 60)
    f = r * wn / (2 * np.pi)
    H = frequency_response(lin, f)[:, 1, 0]  # velocity out per velocity in = x/u
    T = transmissibility(r, c / (2 * np.sqrt(k * m)), b / m)
    np.testing.assert_allclose(np.abs(H), T, rtol=1e-9)
    # undamped, with the inerter the resonance moves to r = 1/sqrt(1 + b/m)
    assert modes(lin)[0].natural_frequency_hz == pytest.approx(np.sqrt(k / (m + b)) / (2 * np.pi), rel=1e-9)


def test_coulomb_friction_decay():
    # amplitude falls by 2F/k each half cycle at the undamped frequency; stops within F/k
    m, k, F, x0 = 100.0, 40000.0, 200.0, 0.05
    wn = np.sqrt(k / m)
    t = np.arange(0, 1.0, 1e-4)
    x = coulomb_free_response(t, x0, F, m, k)
    half = np.pi / wn
    for i in range(1, 5):
        xi = x[np.argmin(np.abs(t - i * half))]
        assert abs(xi) == pytest.approx(x0 - i * 2 * F / k, abs=2e-6)
    assert abs(x[-1]) <= F / k + 1e-12
    # compare with a fine explicit integration of m x'' = -k x - F sign(x')
    from scipy.integrate import solve_ivp
    sol = solve_ivp(lambda _, y: [y[1], (-k * y[0] - F * np.sign(y[1])) / m], (0, 3 * half), [x0, 0.0],
                    max_step=1e-5, rtol=1e-10, atol=1e-12, t_eval=t[t < 3 * half])
    np.testing.assert_allclose(x[: sol.y.shape[1]], sol.y[0], atol=2e-5)
    assert coulomb_equivalent_damping(F, x0, wn) == pytest.approx(4 * F / (np.pi * wn * x0))
