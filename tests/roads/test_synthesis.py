"""Statistics of synthesised roads against their targets.

References and tolerances
-------------------------
* Octave-band variance within +-15 % of the target (the issue's acceptance bound).
  A 10 km profile at dx = 0.05 m is checked with a Welch estimate of ~1.6 km
  segments; the lowest octave (0.011-0.022 cycles/m) then holds ~18 lines from
  ~11 overlapping segments, whose estimation scatter is a few percent, so 15 % is
  a test that a wrong scale (the common 16x error) or slope cannot pass.
* Fitted w within 0.1 of the requested (issue bound; a slope error of 0.1 changes
  the PSD by 70 % across the band, far outside the estimate's scatter).
* Variance equal to the band integral of the PSD within 5 %: each spectral line
  carries its bin's exact integral, so the only deviation is the random cross
  term of the correlated tracks' common and perturbed parts (~1/sqrt(lines)).
"""

import numpy as np
import pytest
from scipy.signal import coherence

from damperopt.roads.coherence import isotropic_coherency
from damperopt.roads.iso8608 import CLASSES, psd, psd_band_integral
from damperopt.roads.profile import generate
from damperopt.roads.psd_check import psd_check


@pytest.mark.parametrize("cls", ["A", "B", "C", "D", "E"])
def test_iso_class_octaves_slope_and_variance(cls):
    road = generate({"kind": "iso8608", "class": cls, "length": 10_000, "dx": 0.05, "seed": 11})
    check = psd_check(road)
    assert check.target_gd_n0 == CLASSES[cls].mean
    assert len(check.octaves) == 8  # 0.011 * 2^8 = 2.816 <= 2.83
    for o in check.octaves:
        assert abs(o.ratio - 1) <= 0.15, f"octave {o.n_lo:.3f}-{o.n_hi:.3f}: ratio {o.ratio:.3f}"
    assert abs(check.fitted_w - 2.0) <= 0.1
    assert check.variance == pytest.approx(psd_band_integral(0.011, 2.83, CLASSES[cls].mean, 2.0), rel=0.05)
    assert check.fitted_class == cls


@pytest.mark.parametrize("w", [1.5, 2.5, 3.0])
def test_any_waviness_and_band(w):
    road = generate({"kind": "iso8608", "gd_n0": 64e-6, "waviness": w, "band": [0.05, 2.0],
                     "length": 8000, "dx": 0.1, "seed": 4, "tracks": "independent"})
    check = psd_check(road)
    assert abs(check.fitted_w - w) <= 0.1
    for o in check.octaves:
        assert abs(o.ratio - 1) <= 0.15
    # independent tracks have deterministic line amplitudes: the variance is exact
    assert np.var(road.z_left) == pytest.approx(psd_band_integral(0.05, 2.0, 64e-6, w), rel=1e-3)


def test_psd_kind_is_the_ure05e_form():
    """S(n) = c n^-2 with c = 2e-6 m (van Rijk 2010, eq. 3.1) is Gd(n0) = c / n0^2 = 2e-4 m^3."""
    road = generate({"kind": "psd", "c": 2e-6, "w": 2, "length": 1234, "seed": 1})
    assert road.target == pytest.approx((2e-4, 2.0))
    assert road.x[-1] == pytest.approx(1234.0)
    assert road.x.size == 24681  # x = 0:0.05:1234 as in the study's MATLAB
    assert psd_check(road).fitted_class == "C"


def test_periodogram_lines_equal_target_exactly():
    """With independent tracks every rfft line has exactly the target's bin variance."""
    n_pts, dx = 4096, 0.1
    road = generate({"kind": "iso8608", "gd_n0": 1e-4, "band": [0.05, 4.0], "length": n_pts * dx,
                     "dx": dx, "tracks": "independent", "seed": 2})
    z = road.z_left[:-1]
    spec = np.fft.rfft(z)
    line_var = 2 * np.abs(spec) ** 2 / n_pts**2
    n = np.fft.rfftfreq(n_pts, dx)
    dn = n[1]
    inner = (n - dn / 2 >= 0.05) & (n + dn / 2 <= 4.0)
    expected = psd_band_integral(n[inner] - dn / 2, n[inner] + dn / 2, 1e-4, 2.0)
    np.testing.assert_allclose(line_var[inner], expected, rtol=1e-9)
    assert np.all(line_var[n > 4.0 + dn] < 1e-25)


def test_correlated_tracks_match_the_coherence_model():
    """Welch coherence of the two tracks against gamma^2 of the isotropic model.

    The Welch estimator of magnitude-squared coherence is biased upwards by roughly
    (1 - gamma^2)^2 / K for K averaged segments; with K ~ 190 that is < 0.006, and
    its standard deviation ~ sqrt(2/K) gamma (1 - gamma^2) < 0.05. Third-octave
    means are compared with a 0.05 absolute tolerance.
    """
    road = generate({"kind": "iso8608", "class": "B", "length": 20_000, "dx": 0.05, "seed": 5,
                     "tracks": "correlated", "track_width": 1.2})
    n, c = coherence(road.z_left, road.z_right, fs=20.0, nperseg=2048)
    model = isotropic_coherency(n, 1.2, 2.0) ** 2
    edges = 0.04 * 2 ** (np.arange(0, 19) / 3)
    checked = 0
    for lo, hi in zip(edges[:-1], edges[1:]):
        m = (n >= lo) & (n < hi)
        if m.sum() >= 3 and hi <= 2.83:
            assert abs(c[m].mean() - model[m].mean()) < 0.05, (lo, c[m].mean(), model[m].mean())
            checked += 1
    assert checked >= 10
    assert c[(n > 0.015) & (n < 0.025)].mean() > 0.85  # long waves lift both tracks together
    assert c[(n > 1.5) & (n < 2.5)].mean() < 0.1  # short waves are independent
    assert np.var(road.z_right) == pytest.approx(np.var(road.z_left), rel=0.05)


def test_coherency_limits_and_closed_form():
    """gamma -> 1 as n -> 0, falls monotonically; w = 2 is Dodds & Robson's x K1(x)."""
    from scipy.special import k1

    n = np.geomspace(1e-4, 5, 200)
    g = isotropic_coherency(n, 1.5, 2.0)
    assert g[0] == pytest.approx(1.0, abs=1e-3)
    assert np.all(np.diff(g) <= 1e-15)
    x = 2 * np.pi * n * 1.5
    np.testing.assert_allclose(g, np.clip(x * k1(x), 0, 1), rtol=1e-12)
    assert isotropic_coherency(np.array([0.0]), 1.2)[0] == 1.0


@pytest.mark.parametrize("tracks", ["identical", "independent", "correlated"])
def test_seeds_are_deterministic(tracks):
    spec = {"kind": "iso8608", "class": "C", "length": 500, "seed": 7, "tracks": tracks}
    a, b = generate(spec), generate(spec)
    np.testing.assert_array_equal(a.z_left, b.z_left)
    np.testing.assert_array_equal(a.z_right, b.z_right)
    c = generate({**spec, "seed": 8})
    assert np.corrcoef(a.z_left, c.z_left)[0, 1] < 0.5
    if tracks == "identical":
        np.testing.assert_array_equal(a.z_left, a.z_right)
    if tracks == "independent":
        assert abs(np.corrcoef(a.z_left, a.z_right)[0, 1]) < 0.3


def test_flat_road_is_flat():
    road = generate({"kind": "flat", "length": 100, "dx": 0.1})
    assert np.all(road.z_left == 0) and np.all(road.z_right == 0)
    assert road.x[-1] == pytest.approx(100.0)


def test_class_table_is_iso_8608():
    """ISO 8608 Table 1: each class spans a factor 4 and its mean is the geometric mean."""
    assert CLASSES["A"].mean == 16e-6 and CLASSES["A"].lower is None
    assert CLASSES["H"].upper is None and CLASSES["H"].mean == 262144e-6
    for name in "BCDEFG":
        rc = CLASSES[name]
        assert rc.upper / rc.lower == pytest.approx(4.0)
        assert rc.mean == pytest.approx(np.sqrt(rc.lower * rc.upper))
    # a class A road at n0 is 16e-6 m^3, not 16e-6 / 16 (the rad/m confusion)
    assert psd(0.1, CLASSES["A"].mean) == pytest.approx(16e-6)
