"""Dyno reading and fitting: recovery of known laws from synthetic noisy data, both CSV forms.

Synthetic data: peak points at 50 log-spaced speeds per direction (5-400 mm/s), force noise
1 % of the force plus 2 N (a typical dyno load-cell spread). Over 10 seeds the worst errors
were 2.4 % on a coefficient and 4.0 % on a knee, so the tolerances of the brief (3 %, 5 %)
hold with margin for the fixed seeds used here.
"""

import numpy as np
import pytest

from damperopt.models.dampers import DualRateDamper, FourWayDamper, damper_force, to_four_way
from damperopt.models.dyno import extract_peak_points, fit_dual_rate, fit_four_way, fit_table, read_dyno

FOUR_WAY = FourWayDamper(low_speed_compression=2400, low_speed_rebound=4800, high_speed_compression=800,
                         high_speed_rebound=1500, knee_compression=0.04, knee_rebound=0.06)
DUAL = DualRateDamper(c=3000, e_d=0.3, knee=0.05, c_high=1000, gas_force=80)
COEFFS = ("low_speed_compression", "low_speed_rebound", "high_speed_compression", "high_speed_rebound")
KNEES = ("knee_compression", "knee_rebound")


def peaks(law, seed):
    rng = np.random.default_rng(seed)
    v = np.concatenate([np.geomspace(0.005, 0.4, 50), -np.geomspace(0.005, 0.4, 50)])
    f = damper_force(law, v)
    return v, f * (1 + rng.normal(0, 0.01, v.size)) + rng.normal(0, 2, v.size)


def loops(law, seed):
    """A sinusoidal dyno run: 16 blocks of 2 cycles, 10-400 mm/s peak speed, 1 kHz, stroke
    10-50 mm, displacement noise 20 um, force noise 10 N."""
    rng = np.random.default_rng(seed)
    fs, t_end, ts, xs = 1000.0, 0.0, [], []
    for vp in np.geomspace(0.01, 0.4, 16):
        a = np.clip(vp / 4.0, 0.005, 0.025)
        w = vp / a
        tau = np.arange(int(round(2 * 2 * np.pi / w * fs))) / fs
        ts.append(t_end + tau)
        xs.append(-a * np.cos(w * tau) + (a - 0.025))
        t_end += tau.size / fs
    t, x = np.concatenate(ts), np.concatenate(xs)
    f = damper_force(law, np.gradient(x, t)) + rng.normal(0, 10, t.size)
    return t, x + rng.normal(0, 2e-5, t.size), f


def assert_recovered(fit, law):
    a, b = to_four_way(law), to_four_way(fit.spec)
    for k in COEFFS:
        assert getattr(b, k) == pytest.approx(getattr(a, k), rel=0.03), k
    for k in KNEES:
        assert getattr(b, k) == pytest.approx(getattr(a, k), rel=0.05), k


@pytest.mark.parametrize("seed", [0, 7])
def test_four_way_fit_recovers_parameters(seed):
    v, f = peaks(FOUR_WAY, seed)
    fit = fit_four_way(v, f)
    assert_recovered(fit, FOUR_WAY)
    assert fit.rms_residual < 15  # the noise RMS is about 10 N


@pytest.mark.parametrize("seed", [1, 9])
def test_dual_rate_fit_recovers_parameters_and_gas(seed):
    v, f = peaks(DUAL, seed)
    fit = fit_dual_rate(v, f)
    assert_recovered(fit, DUAL)
    assert fit.spec.e_d == pytest.approx(0.3, abs=0.01)
    assert fit.spec.gas_force == pytest.approx(80, abs=5)


def test_peak_extraction_from_loops():
    """Every extracted point lies on the law: the stroke-wise sine fit makes the peak speed
    accurate to better than 0.5 % and the force to the noise over the fit window."""
    t, x, f = loops(DUAL, 3)
    v, fp, n = extract_peak_points(t, x, f)
    assert n == 62 and np.sum(v > 0) == 31  # 16 blocks x 2 cycles, less the partial ends
    np.testing.assert_allclose(fp, damper_force(DUAL, v), atol=12)


def test_both_csv_forms_fit(tmp_path):
    t, x, f = loops(DUAL, 4)
    raw = tmp_path / "loops.csv"
    np.savetxt(raw, np.c_[t, x, f], delimiter=",", header="time_s,displacement_m,force_N", comments="")
    data = read_dyno(raw)
    assert data.form == "loops"
    assert_recovered(fit_dual_rate(data.velocity, data.force), DUAL)
    v, fpk = peaks(FOUR_WAY, 5)
    pk = tmp_path / "peaks.csv"
    np.savetxt(pk, np.c_[v, fpk], delimiter=",", header="velocity_m_s,force_N", comments="")
    data = read_dyno(pk)
    assert data.form == "peaks" and data.velocity.size == 100
    assert_recovered(fit_four_way(data.velocity, data.force), FOUR_WAY)


def test_table_fit_monotone_even_when_data_are_not():
    """The convex fit keeps the force non-decreasing although the data dip, passes through the
    gas offset at zero, and obeys the digressive constraint above the knee."""
    v, f = peaks(DUAL, 2)
    f = f.copy()
    dip = (v > 0.1) & (v < 0.2)
    f[dip] -= 150  # a non-monotone dip
    fit = fit_table(v, f, gas_force=80.0, digressive_above=0.05)
    tv, tf = np.array(fit.spec.velocity), np.array(fit.spec.force)
    assert np.all(np.diff(tf) >= 0)
    assert fit.spec.gas_force == pytest.approx(80.0, abs=1e-6)
    assert tf[tv == 0.0][0] == 0.0
    slopes = np.diff(tf) / np.diff(tv)
    above = tv[:-1] >= 0.05
    assert np.all(np.diff(slopes[above]) <= 1e-6 * slopes.max())
    fine = np.linspace(-0.4, 0.4, 2001)
    assert np.all(np.diff(damper_force(fit.spec, fine)) >= -1e-9)


def test_table_fit_free_gas_force():
    v, f = peaks(DUAL, 6)
    fit = fit_table(v, f, gas_force=None, n_knots=10)
    assert fit.spec.gas_force == pytest.approx(80, abs=15)
    assert fit.rms_residual < 25
