"""Corner damping: critical damping, ratios, frequencies and Nowlan's method against the sources."""

import numpy as np
import pytest

from damperopt.models.dampers import DualRateDamper, to_four_way
from damperopt.models.damping import (
    body_frequency, corner_damping, critical_damping, critical_damping_wheel, damping_ratio,
    damping_ratio_wheel, natural_frequency, nowlan_dual_rate, ride_rate, wheel_hop_frequency, wheel_rate,
)
from damperopt.errors import InputError
from damperopt.models.damping import critical_damping_physical, damping_ratio_physical
from damperopt.models.eighth_car import eighth_car, eighth_car_state_space
from damperopt.models.linear import modes


def test_ure05e_critical_damping():
    """URE05e (S. van Rijk, URE05e damper study, TU Eindhoven 2010, eq. 2.6): 2 sqrt(61000 * 69.95) = 4131 N s/m.
    The source prints 4 significant figures, hence 0.5 N s/m."""
    assert critical_damping(61000, 69.95) == pytest.approx(4131, abs=0.5)


def test_ure05e_final_damping_ratios():
    """URE05e final specification (van Rijk 2010, ch. 4): compression 1200-3200 N s/m are ratios
    0.29-0.77, rebound 3600-6400 are 0.87-1.55, high speed 1500 is 0.36. The source rounds to
    2 digits, hence 0.005 absolute."""
    cc = critical_damping(61000, 69.95)
    np.testing.assert_allclose(np.array([1200, 3200, 3600, 6400, 1500]) / cc,
                               [0.29, 0.77, 0.87, 1.55, 0.36], atol=0.006)


def test_nowlan_worked_example():
    """Nowlan, Race Car Damping 2, table 1 and eq. (7) (D. Nowlan, Racecar Engineering):
    MR 1, 175000 N/m, 21333 N s/m, 157 kg give w0 = 33.386 rad/s and zeta = 2.03. Printed to
    5 and 3 significant figures, hence 5e-4 rad/s and 0.005."""
    assert natural_frequency(175000, 157) == pytest.approx(33.386, abs=5e-4)
    assert damping_ratio_wheel(21333, 175000, 157, 1.0) == pytest.approx(2.03, abs=0.006)
    assert damping_ratio(21333, 175000, 157) == pytest.approx(2.03, abs=0.006)  # same form at MR = 1


def test_wheel_form_relation():
    """zeta_wheel = zeta_damper / MR, and both agree at MR = 1 (exact algebra)."""
    k, m, c = 61000.0, 69.95, 3000.0
    assert damping_ratio_wheel(c, k, m, 2.0) == pytest.approx(damping_ratio(c, k, m) / 2, rel=1e-12)
    assert critical_damping_wheel(k, m, 2.0) == pytest.approx(critical_damping(k, m) / 2, rel=1e-12)


def test_frequencies():
    """Closed forms: wheel rate k/MR^2, ride rate in series with the tyre, hop sqrt((kw+kt)/mu)."""
    kw = wheel_rate(61000, 2.0)
    assert kw == 15250
    kr = ride_rate(kw, 124496)
    assert kr == pytest.approx(1 / (1 / 15250 + 1 / 124496))
    assert body_frequency(61000, 69.95, 2.0, 124496) == pytest.approx(np.sqrt(kr / 69.95) / (2 * np.pi))
    assert body_frequency(61000, 69.95, 2.0) == pytest.approx(np.sqrt(15250 / 69.95) / (2 * np.pi))
    assert wheel_hop_frequency(61000, 8.5, 124496, 2.0) == pytest.approx(np.sqrt(139746 / 8.5) / (2 * np.pi))


def test_corner_damping_summary():
    d = DualRateDamper(c=3000, e_d=0.3, knee=0.05, c_high=1500)
    s = corner_damping(d, 61000, 69.95, 2.0, unsprung_mass=8.5, tyre_rate=124496)
    assert s.critical_damping == pytest.approx(4131, abs=0.5)
    assert s.zeta["low_speed_rebound"] == pytest.approx(3900 / s.critical_damping)
    assert s.zeta_wheel["low_speed_compression"] == pytest.approx(2100 / s.critical_damping / 2)
    assert 2 < s.body_frequency_hz < 3 and 20 < s.wheel_hop_frequency_hz < 25


@pytest.mark.parametrize("convention", ["damper", "wheel"])
def test_nowlan_inverse_round_trip(convention):
    """Targets -> coefficients -> ratios returns the targets (URE05e corner, knee 50 mm/s)."""
    d = nowlan_dual_rate(0.8, 0.36, 0.05, 0.4, 61000, 69.95, 2.0, convention=convention)
    fw = to_four_way(d)
    ratio = damping_ratio if convention == "damper" else (lambda c, k, m: damping_ratio_wheel(c, k, m, 2.0))
    assert ratio(fw.low_speed_rebound, 61000, 69.95) == pytest.approx(0.8 * 1.4)
    assert ratio(fw.low_speed_compression, 61000, 69.95) == pytest.approx(0.8 * 0.6)
    assert ratio(fw.high_speed_rebound, 61000, 69.95) == pytest.approx(0.36)
    assert d.knee == 0.05


def test_nowlan_inverse_reproduces_worked_example():
    """zeta 2.03 at Nowlan's corner gives back his 21333 N s/m (to the 3 digits of 2.03)."""
    d = nowlan_dual_rate(2.03, 0.3, 0.013, 0.0, 175000, 157, 1.0, convention="wheel")
    assert d.c == pytest.approx(21333, rel=0.003)


def test_nowlan_inverse_rejects_bad_asymmetry():
    with pytest.raises(InputError, match="e_d = 1.0: must be between -1 and 1"):
        nowlan_dual_rate(0.7, 0.3, 0.05, 1.0, 61000, 69.95)


@pytest.mark.parametrize("mr", [1.0, 1.5, 2.0, 0.8])
@pytest.mark.parametrize("c", [1500.0, 4000.0, 7000.0])
def test_physical_ratio_is_the_eigenvalue_ratio(mr, c):
    """The physical ratio of a damper coefficient equals -Re(lambda)/|lambda| of the linear
    eighth car (independent reference: numpy's eigenvalues of the state matrix built from the
    wheel rate and wheel damping), for every MR; the at-the-damper (URE05e) ratio is MR times it."""
    k, m = 61000.0, 69.95
    zeta = float(damping_ratio_physical(c, k, m, mr))
    lin = eighth_car_state_space(eighth_car(m, k, mr, c))
    if zeta < 1:
        (bounce,) = modes(lin)
        assert bounce.damping_ratio == pytest.approx(zeta, rel=1e-9)
    else:  # overdamped: two real roots whose product is w_n^2 and sum -2 zeta w_n
        lam = np.linalg.eigvals(lin.A)
        assert np.abs(lam.imag).max() == 0
        assert -lam.sum().real / (2 * np.sqrt(np.prod(lam).real)) == pytest.approx(zeta, rel=1e-9)
    assert damping_ratio(c, k, m) == pytest.approx(zeta * mr, rel=1e-12)


def test_critical_damping_physical_is_the_double_root():
    """c = C_crit,physical at the damper = 2 MR sqrt(k m_s) gives the double real root -w_n (zeta = 1):
    URE05e front 2 * 2 * sqrt(61000 * 69.95) = 8263 N s/m."""
    k, m, mr = 61000.0, 69.95, 2.0
    cc = float(critical_damping_physical(k, m, mr))
    assert cc == pytest.approx(2 * mr * np.sqrt(k * m), rel=1e-12) and cc == pytest.approx(8263, abs=1)
    lam = np.linalg.eigvals(eighth_car_state_space(eighth_car(m, k, mr, cc)).A)
    wn = np.sqrt(k / mr ** 2 / m)
    np.testing.assert_allclose(lam.real, [-wn, -wn], rtol=1e-6)
    assert np.abs(lam.imag).max() < 1e-6 * wn
