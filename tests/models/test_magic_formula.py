"""The Magic Formula (MF 5.2 and MF 6.1) against closed forms of its own equations.

The comparison with a reference implementation (MFeval) is in test_magic_formula_mfeval.py;
here every check is a closed form the published equations reduce to at special points,
computed by hand from the file's coefficients (plain ``math``, not the module's code),
with the tolerance each limit allows:

* small-slip cornering and slip stiffness ``B C D`` (central difference, h = 1e-6:
  truncation O(h^2 B^3), relative error < 1e-7 -> tolerance 1e-6);
* peak-to-peak of the pure-slip curve = 2 D (bounded scalar maximisation to 1e-10 rad);
* camber stiffness, symmetry with zero offsets, weighting functions = 1 at zero
  companion slip, combined forces inside the pure-slip envelope, load-sensitivity
  signs and the load of the cornering-stiffness peak, relaxation lengths.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

from damperopt.models import magic_formula as mf
from damperopt.models.tir import parse_tir, read_tir

DATA = Path(__file__).resolve().parents[1] / "data" / "tyres"
MF61 = DATA / "damperopt_fsae_10in_mf61.tir"
MF52 = DATA / "damperopt_fsae_13in_mf52.tir"
ZERO_OFFSETS = ("PHX1", "PHX2", "PVX1", "PVX2", "PEX4", "PHY1", "PHY2", "PHY3", "PVY1", "PVY2", "PVY3", "PVY4",
                "PEY3", "PEY4", "RHX1", "RHY1", "RHY2", "RBY3", "RVY1", "RVY2", "RVY3")


def variant(path: Path, **values: float):
    """The file with some coefficients replaced (keys given upper case)."""
    text = path.read_text()
    for key, v in values.items():
        text, n = re.subn(rf"(?im)^{key}\s*=\s*\S+", f"{key} = {v!r}", text)
        assert n == 1, key
    return parse_tir(text, path.name)


@pytest.fixture(scope="module")
def t61():
    return read_tir(MF61)


@pytest.fixture(scope="module")
def t52():
    return read_tir(MF52)


def _slope(f, x0, h=1e-6):
    return (f(x0 + h) - f(x0 - h)) / (2 * h)


# ----------------------------------------------------------------- cornering stiffness
@pytest.mark.parametrize("fz", [300.0, 1500.0, 3300.0, 4200.0])
def test_mf52_cornering_stiffness_closed_form(t52, fz):
    fz0, pky1, pky2 = 1500.0, -22.0, 2.2
    expected = pky1 * fz0 * math.sin(2 * math.atan(fz / (pky2 * fz0)))
    assert float(mf.cornering_stiffness(t52, fz)) == pytest.approx(expected, rel=1e-12)
    # The slope of Fy0 at the origin of the shifted curve (alpha = -SHy = -PHY1) is B C D = Kya.
    slope = _slope(lambda a: float(mf.fy0(t52, fz, a)), -0.003)
    assert slope == pytest.approx(expected, rel=1e-6)


def test_mf52_cornering_stiffness_with_camber_and_scaling(t52):
    t = variant(MF52, LKY=0.8)
    fz, g = 1800.0, 0.03
    expected = -22.0 * 1500 * math.sin(2 * math.atan(fz / (2.2 * 1500))) * (1 - 0.4 * g) * 0.8
    assert float(mf.cornering_stiffness(t, fz, g)) == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize("fz,p", [(1100.0, 83000.0), (600.0, 70000.0), (2000.0, 97000.0)])
def test_mf61_cornering_stiffness_closed_form_with_pressure(t61, fz, p):
    fz0 = 1100.0
    dpi = (p - 83000.0) / 83000.0
    expected = -28.0 * fz0 * (1 - 0.5 * dpi) * math.sin(2.0 * math.atan(fz / (1.8 * (1 + 0.8 * dpi) * fz0)))
    assert float(mf.cornering_stiffness(t61, fz, 0.0, p)) == pytest.approx(expected, rel=1e-12)
    t0 = variant(MF61, PHY1=0.0, PVY1=0.0)
    slope = _slope(lambda a: float(mf.fy0(t0, fz, a, 0.0, p)), 0.0)
    assert slope == pytest.approx(expected, rel=1e-6)


@pytest.mark.parametrize("t_path,fz,expected_per_fz", [
    (MF61, 1100.0, 40.0),                                           # dfz = 0: PKX1
    (MF61, 2200.0, (40.0 - 0.5) * math.exp(0.2)),                  # dfz = 1
    (MF52, 750.0, (35.0 + 1.0 * 0.5) * math.exp(-0.3 * 0.5)),       # dfz = -0.5
])
def test_slip_stiffness_closed_form(t_path, fz, expected_per_fz):
    t = read_tir(t_path)
    assert float(mf.slip_stiffness(t, fz)) == pytest.approx(fz * expected_per_fz, rel=1e-12)
    assert _slope(lambda k: float(mf.fx0(t, fz, k)), 0.0) == pytest.approx(fz * expected_per_fz, rel=1e-6)


# ----------------------------------------------------------------- peak = D
def _extreme(f, lim, sign):
    grid = np.linspace(-lim, lim, 2001)
    x0 = grid[np.argmax([sign * f(x) for x in grid])]
    h = grid[1] - grid[0]
    r = minimize_scalar(lambda x: -sign * f(x), bounds=(x0 - h, x0 + h), method="bounded",
                        options={"xatol": 1e-10})
    return f(r.x)


def _peak_to_peak(f, lim):
    """max - min of a pure-slip curve (grid, then a bounded search around the best grid point)."""
    return _extreme(f, lim, +1) - _extreme(f, lim, -1)


@pytest.mark.parametrize("fz", [500.0, 1100.0, 2500.0])
def test_mf61_peak_is_D(t61, fz):
    dfz = (fz - 1100.0) / 1100.0
    muy = 1.60 - 0.12 * dfz
    assert _peak_to_peak(lambda a: float(mf.fy0(t61, fz, a)), 0.5) == pytest.approx(2 * muy * fz, rel=1e-8)
    mux = 1.60 - 0.08 * dfz
    assert _peak_to_peak(lambda k: float(mf.fx0(t61, fz, k)), 1.0) == pytest.approx(2 * mux * fz, rel=1e-8)


def test_mf61_peak_with_camber_pressure_and_scaling():
    t = variant(MF61, LMUY=0.7)
    fz, g, p = 1400.0, 0.04, 75000.0
    dfz, dpi = (fz - 1100) / 1100, (p - 83000) / 83000
    muy = (1.60 - 0.12 * dfz) * (1 - 0.2 * dpi + 0.1 * dpi ** 2) * (1 - 1.5 * g ** 2) * 0.7
    assert _peak_to_peak(lambda a: float(mf.fy0(t, fz, a, g, p)), 0.5) == pytest.approx(2 * muy * fz, rel=1e-8)


@pytest.mark.parametrize("fz,g", [(800.0, 0.0), (2400.0, 0.05)])
def test_mf52_peak_is_D(t52, fz, g):
    dfz = (fz - 1500.0) / 1500.0
    muy = (1.55 - 0.15 * dfz) * (1 - 2.0 * g ** 2)
    assert _peak_to_peak(lambda a: float(mf.fy0(t52, fz, a, g)), 0.5) == pytest.approx(2 * muy * fz, rel=1e-8)
    mux = 1.50 - 0.10 * dfz
    assert _peak_to_peak(lambda k: float(mf.fx0(t52, fz, k, g)), 1.0) == pytest.approx(2 * mux * fz, rel=1e-8)


def test_peak_mu_reports_D_over_Fz_with_zero_offsets():
    t = variant(MF61, PHY1=0.0, PVY1=0.0)
    fz = np.array([400.0, 1100.0, 3000.0])
    dfz = (fz - 1100) / 1100
    np.testing.assert_allclose(mf.peak_mu(t, fz), 1.60 - 0.12 * dfz, rtol=1e-9)
    np.testing.assert_allclose(mf.peak_mu(t, fz, direction="longitudinal"), 1.60 - 0.08 * dfz, rtol=1e-9)


# ----------------------------------------------------------------- camber
def test_mf61_camber_stiffness_closed_form():
    t = variant(MF61, PHY1=0.0, PVY1=0.0)
    for fz in (700.0, 1100.0, 2000.0):
        dfz = (fz - 1100) / 1100
        expected = fz * (-0.8 - 0.2 * dfz)             # Kyg0 = Fz (PKY6 + PKY7 dfz)
        assert float(mf.camber_stiffness(t, fz)) == pytest.approx(expected, rel=1e-12)
        assert _slope(lambda g: float(mf.fy0(t, fz, 0.0, g)), 0.0, 1e-5) == pytest.approx(expected, rel=1e-5)


def test_mf52_camber_slope_closed_form():
    t = variant(MF52, PHY1=0.0, PVY1=0.0)
    for fz in (900.0, 2100.0):
        dfz = (fz - 1500) / 1500
        kya = -22.0 * 1500 * math.sin(2 * math.atan(fz / 3300.0))
        expected = kya * 0.04 + fz * (-0.3 - 0.1 * dfz)  # Kya PHY3 + Fz (PVY3 + PVY4 dfz)
        assert float(mf.camber_stiffness(t, fz)) == pytest.approx(expected, rel=1e-12)
        assert _slope(lambda g: float(mf.fy0(t, fz, 0.0, g)), 0.0, 1e-5) == pytest.approx(expected, rel=1e-5)


# ----------------------------------------------------------------- symmetry and combined slip
@pytest.mark.parametrize("path", [MF61, MF52])
def test_sign_symmetry_with_zero_offsets(path):
    t = variant(path, **{k: 0.0 for k in ZERO_OFFSETS if re.search(rf"(?im)^{k}\s*=", path.read_text())})
    a = np.radians(np.linspace(0.5, 20, 9))[:, None]
    k = np.linspace(-0.3, 0.3, 7)[None, :]
    fz = 1300.0
    fx_p, fy_p = mf.forces(t, fz, a, k)
    fx_n, fy_n = mf.forces(t, fz, -a, k)
    np.testing.assert_allclose(fy_n, -fy_p, rtol=1e-12, atol=1e-9)     # Fy(-a, k) = -Fy(a, k)
    np.testing.assert_allclose(fx_n, fx_p, rtol=1e-12, atol=1e-9)      # Fx(-a, k) = Fx(a, k)
    fx_m, fy_m = mf.forces(t, fz, a, -k)
    np.testing.assert_allclose(fx_m, -fx_p, rtol=1e-12, atol=1e-9)     # Fx(a, -k) = -Fx(a, k)
    np.testing.assert_allclose(fy_m, fy_p, rtol=1e-12, atol=1e-9)      # Gyk even in k without RHY1
    assert np.all(fy_p < 0) and np.all(fx_p[:, -1] > 0)                # ISO-W: +a gives -Fy, +k gives +Fx


@pytest.mark.parametrize("path", [MF61, MF52])
def test_weighting_functions_are_one_at_zero_companion_slip(path):
    t = read_tir(path)
    a = np.radians(np.linspace(-15, 15, 31))
    k = np.linspace(-0.5, 0.5, 31)
    for fz in (500.0, 1500.0):
        np.testing.assert_allclose(mf.forces(t, fz, a, 0.0)[1], mf.fy0(t, fz, a), rtol=1e-12, atol=1e-9)
        np.testing.assert_allclose(mf.forces(t, fz, 0.0, k)[0], mf.fx0(t, fz, k), rtol=1e-12, atol=1e-9)


@pytest.mark.parametrize("path", [MF61, MF52])
def test_combined_slip_friction_ellipse(path):
    """With zero offsets, 0 < G <= 1, and the combined force stays near the ellipse of the pure-slip peaks."""
    t = variant(path, **{k: 0.0 for k in ZERO_OFFSETS if re.search(rf"(?im)^{k}\s*=", path.read_text())})
    a = np.radians(np.linspace(-25, 25, 51))[:, None]
    k = np.linspace(-0.6, 0.6, 61)[None, :]
    for fz in (600.0, 1500.0, 2500.0):
        fx, fy = mf.forces(t, fz, a, k)
        fx0, fy0 = mf.fx0(t, fz, k), mf.fy0(t, fz, a)
        assert np.all(np.abs(fx) <= np.abs(fx0) * (1 + 1e-12) + 1e-9)
        assert np.all(np.abs(fy) <= np.abs(fy0) * (1 + 1e-12) + 1e-9)
        fx_max = float(mf.peak_mu(t, fz, direction="longitudinal")[0]) * fz
        fy_max = float(mf.peak_mu(t, fz)[0]) * fz
        r = np.hypot(fx / fx_max, fy / fy_max)
        # The weighting functions are fitted curves, not a physical bound: the combined force of
        # these files exceeds the ellipse by at most 3.7 % (measured on this grid; docs/tyres.md).
        # The test bounds it at 5 % and checks that combined slip does use the friction budget.
        assert 0.97 <= r.max() <= 1.05
        # and it is a real reduction: at 10 deg and kappa 0.1 both forces are at least 10 % below the pure values
        fxc, fyc = mf.forces(t, fz, np.radians(10), 0.1)
        assert abs(fxc) < 0.9 * abs(float(mf.fx0(t, fz, 0.1)))
        assert abs(fyc) < 0.9 * abs(float(mf.fy0(t, fz, np.radians(10))))


# ----------------------------------------------------------------- load sensitivity
@pytest.mark.parametrize("path,fz0,pky2,pky4", [(MF61, 1100.0, 1.8, 2.0), (MF52, 1500.0, 2.2, 2.0)])
def test_load_sensitivity_signs_and_stiffness_peak(path, fz0, pky2, pky4):
    t = read_tir(path)
    fz = np.linspace(200.0, 6000.0, 5801)
    mu = mf.peak_mu(t, fz[::400])
    assert np.all(np.diff(mu) < 0)                                       # PDY2 < 0: mu falls with load
    assert np.all(np.diff(mu * fz[::400]) > 0)                           # ... the peak force still grows
    ky = np.abs(mf.cornering_stiffness(t, fz))
    # |Kya| peaks where PKY4 atan(Fz / (PKY2 Fz0)) = pi/2 (MF 5.2: PKY4 = 2 built in)
    expected = pky2 * fz0 * math.tan(math.pi / (2 * pky4))
    assert fz[np.argmax(ky)] == pytest.approx(expected, abs=1.0)
    assert np.all(np.diff((ky / fz)) < 0)                                # stiffness per load falls


# ----------------------------------------------------------------- relaxation, batch, edge cases
def test_relaxation_lengths_closed_forms(t61, t52):
    sk, sa = mf.relaxation_lengths(t61, 1100.0)
    assert float(sk) == pytest.approx(1100 * 40.0 / 300000.0, rel=1e-12)
    assert float(sa) == pytest.approx(28.0 * 1100 * math.sin(2 * math.atan(1 / 1.8)) / 100000.0, rel=1e-12)
    fz = 2000.0
    dfz = (fz - 1500) / 1500
    sk, sa = mf.relaxation_lengths(t52, fz)
    assert float(sk) == pytest.approx(fz * (1.2 + 0.5 * dfz) * math.exp(-0.3 * dfz) * 0.26 / 1500, rel=1e-12)
    assert float(sa) == pytest.approx(2.0 * math.sin(2 * math.atan(fz / (1.8 * 1500))) * 0.26, rel=1e-12)
    bare = variant(MF52, PTX1=0.0, PTY1=0.0)
    assert tuple(map(float, mf.relaxation_lengths(bare, fz))) == (mf.DEFAULT_RELAXATION_LENGTH,) * 2


@pytest.mark.parametrize("path", [MF61, MF52])
def test_batch_equals_point_by_point_and_zero_load_gives_zero(path):
    t = read_tir(path)
    rng = np.random.default_rng(3)
    fz = rng.uniform(0, 4000, (4, 5))
    a = rng.uniform(-0.3, 0.3, (4, 5))
    k = rng.uniform(-0.4, 0.4, (4, 5))
    g = rng.uniform(-0.06, 0.06, (4, 5))
    fx, fy = mf.forces(t, fz, a, k, g)
    assert fx.shape == fy.shape == (4, 5)
    for i in np.ndindex(fz.shape):
        x, y = mf.forces(t, fz[i], a[i], k[i], g[i])
        assert float(x) == fx[i] and float(y) == fy[i]
    fx, fy = mf.forces(t, np.array([0.0, -50.0]), 0.2, 0.1, 0.02)
    assert np.all(fx == 0) and np.all(fy == 0)
