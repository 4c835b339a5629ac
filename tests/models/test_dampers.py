"""Damper laws: continuity, sign convention, symmetry, conversions, smooth bound, batches."""

import numpy as np
import pytest

from damperopt.models.dampers import (
    DamperBatch, DualRateDamper, FourWayDamper, LinearDamper, TableDamper, damper_force, damping_rate,
    parse_damper, smooth_damper_force, smooth_error_bound, to_dual_rate, to_four_way, to_table,
)
from damperopt.errors import InputError

V = np.linspace(-0.6, 0.6, 4801)

LAWS = [
    DualRateDamper(c=3000, e_d=0.3, knee=0.05, c_high=1500),
    DualRateDamper(c=3500, e_d=-0.4, knee=0.048, c_high=1750, progressivity=1.6),
    DualRateDamper(c=2000, e_d=0.5, knee=0.0, c_high=1200),
    FourWayDamper(low_speed_compression=1200, low_speed_rebound=3600, high_speed_compression=1500,
                  high_speed_rebound=1500, knee_compression=0.04, knee_rebound=0.06),
    FourWayDamper(low_speed_compression=2400, low_speed_rebound=4800, high_speed_compression=800,
                  high_speed_rebound=1500, knee_compression=0.03, knee_rebound=0.07, progressivity=2.0),
    LinearDamper(c=2500),
    TableDamper(velocity=[-0.3, -0.1, -0.05, 0.0, 0.05, 0.1, 0.3], force=[-1500, -900, -600, 0.0, 300, 450, 800]),
]


@pytest.mark.parametrize("law", LAWS, ids=lambda s: s.model)
def test_continuity_at_every_knee(law):
    """The force is continuous at each knee: one-sided limits agree to O(eps * rate)."""
    fw = to_four_way(law) if not isinstance(law, TableDamper) else None
    knees = [0.0] + ([fw.knee_compression, -fw.knee_rebound] if fw else list(law.velocity))
    eps = 1e-9
    for k in knees:
        left, right = damper_force(law, np.array([k - eps, k + eps]))
        assert abs(right - left) < 1e-4, (k, left, right)


def test_sign_convention_and_odd_symmetry():
    """Compression (v > 0) gives positive force; e_d = 0 gives an odd law."""
    law = DualRateDamper(c=3000, e_d=0.0, knee=0.05, c_high=1500, progressivity=1.3, friction=15)
    f = damper_force(law, V)
    assert np.all(f[V > 0] > 0) and np.all(f[V < 0] < 0)
    np.testing.assert_allclose(f, -damper_force(law, -V), atol=1e-9)


def test_rebound_stronger_when_e_d_positive():
    """e_d > 0 means rebound coefficient c(1+e_d) above compression c(1-e_d) (docs/vehicle-file.md)."""
    law = DualRateDamper(c=3000, e_d=0.3, knee=0.05, c_high=1500)
    assert damping_rate(law, -0.01) == pytest.approx(3900)
    assert damping_rate(law, 0.01) == pytest.approx(2100)
    assert damping_rate(law, 0.2) == pytest.approx(1500) and damping_rate(law, -0.2) == pytest.approx(1500)
    assert damping_rate(law, 0.0) == pytest.approx(3000)  # documented: mean low-speed rate at v = 0


def test_progressivity_one_equals_linear_segments():
    """n = 1 is the piecewise-linear law; with c_high = c(1 +- e_d) and e_d = 0 it is exactly linear."""
    law = DualRateDamper(c=2500, e_d=0.0, knee=0.05, c_high=2500, progressivity=1.0)
    np.testing.assert_allclose(damper_force(law, V), damper_force(LinearDamper(c=2500), V), rtol=1e-12, atol=1e-9)


def test_progressive_low_speed_shape():
    """n = 2: F = c_ls * knee * (v/knee)^2 below the knee (the URE05e progressivity definition)."""
    law = DualRateDamper(c=3000, e_d=0.2, knee=0.05, c_high=1500, progressivity=2.0)
    v = np.array([0.01, 0.03, -0.02])
    expected = np.array([2400 * 0.05 * (0.2) ** 2, 2400 * 0.05 * 0.6 ** 2, -3600 * 0.05 * 0.4 ** 2])
    np.testing.assert_allclose(damper_force(law, v), expected, rtol=1e-12)


@pytest.mark.parametrize("c, e_d", [(3000, 0.2), (3000, 0.6), (4000, 0.2), (4000, 0.6)])
def test_ure05e_window_corners(c, e_d):
    """URE05e final specification (van Rijk 2010, ch. 4): c 3000-4000 and
    e_d 0.2-0.6 give low-speed rebound 3600-6400 and compression 1200-3200 N s/m. Exact
    arithmetic, so the tolerance is round-off only."""
    fw = to_four_way(DualRateDamper(c=c, e_d=e_d, knee=0.05, c_high=1500))
    assert 3600 - 1e-9 <= fw.low_speed_rebound <= 6400 + 1e-9
    assert 1200 - 1e-9 <= fw.low_speed_compression <= 3200 + 1e-9
    corners = {(3000, 0.2): (3600, 2400), (4000, 0.6): (6400, 1600), (3000, 0.6): (4800, 1200), (4000, 0.2): (4800, 3200)}
    assert (fw.low_speed_rebound, fw.low_speed_compression) == pytest.approx(corners[(c, e_d)])


@pytest.mark.parametrize("law", LAWS[:6], ids=lambda s: s.model)
def test_conversions_preserve_force(law):
    """dual_rate -> four_way -> table (-> dual_rate) keep the force at every velocity."""
    fw = to_four_way(law)
    np.testing.assert_allclose(damper_force(fw, V), damper_force(law, V), rtol=1e-12, atol=1e-9)
    grid = np.linspace(-0.6, 0.6, 121) if fw.progressivity != 1 else [-0.3, -0.1, 0.1, 0.3]
    table = to_table(law, grid)
    f_table = damper_force(table, V)
    if fw.progressivity == 1:  # exact everywhere, extrapolation included (knees are table points)
        np.testing.assert_allclose(f_table, damper_force(law, V), rtol=1e-12, atol=1e-8)
    else:  # exact at the points
        np.testing.assert_allclose(damper_force(table, table.velocity), damper_force(law, table.velocity), atol=1e-8)
    if isinstance(law, DualRateDamper):
        back = to_dual_rate(fw)
        np.testing.assert_allclose(damper_force(back, V), damper_force(law, V), rtol=1e-12, atol=1e-9)


def test_four_way_not_dual_rate():
    with pytest.raises(InputError, match="knee_compression = 0.04 and knee_rebound = 0.06"):
        to_dual_rate(LAWS[3].model_copy(update={"high_speed_rebound": 1500}))


def test_friction_and_gas_force():
    """friction*tanh(v/5 mm/s) plus a constant positive (extension) gas offset."""
    law = LinearDamper(c=1000, friction=30, gas_force=120)
    assert damper_force(law, 0.0) == pytest.approx(120)
    assert damper_force(law, 0.005) == pytest.approx(5 + 30 * np.tanh(1) + 120)
    assert damper_force(law, -0.2) == pytest.approx(-200 - 30 * np.tanh(40) + 120)
    assert damping_rate(law, 0.0) == pytest.approx(1000 + 30 / 0.005)


@pytest.mark.parametrize("width", [0.001, 0.005, 0.01])
@pytest.mark.parametrize("law", LAWS, ids=lambda s: s.model)
def test_smooth_law_within_bound(law, width):
    """|smooth - exact| <= stated bound everywhere. For piecewise-linear (n = 1) four-way laws
    the bound is tight (reached within 20 %: the worst error sits at a knee); for tables it
    sums the hinges of all vertices and is conservative when they are far apart (> w)."""
    v = np.concatenate([V, np.linspace(-0.08, 0.08, 8001)])
    err = np.abs(smooth_damper_force(law, v, width) - damper_force(law, v))
    bound = smooth_error_bound(law, width)
    assert err.max() <= bound * (1 + 1e-9) + 1e-9
    if bound > 0 and getattr(law, "progressivity", 1.0) == 1.0 and not isinstance(law, TableDamper):
        assert err.max() >= 0.8 * bound
    assert smooth_damper_force(law, 0.0, width) == pytest.approx(damper_force(law, 0.0), abs=bound + 1e-12)


def test_smooth_rate_is_derivative():
    """smooth_rate equals a central difference of smooth_force (checks the analytic derivative)."""
    batch = DamperBatch.from_specs(LAWS)
    v = np.tile(np.linspace(-0.3, 0.3, 601), (len(LAWS), 1)) + 1e-4
    h = 1e-7
    fd = (batch.smooth_force(v + h) - batch.smooth_force(v - h)) / (2 * h)
    np.testing.assert_allclose(batch.smooth_rate(v), fd, rtol=1e-5, atol=1e-2)


def test_batch_matches_single_and_shapes():
    batch = DamperBatch.from_specs(LAWS + [{"model": "linear", "c": 900, "friction": 10, "gas_force": 50}])
    assert len(batch) == len(LAWS) + 1
    v2 = np.tile(V, (len(batch), 1))
    f2 = batch.force(v2)
    assert f2.shape == v2.shape
    for i, law in enumerate(LAWS):
        np.testing.assert_allclose(f2[i], damper_force(law, V), atol=1e-9)
        np.testing.assert_allclose(batch.rate(v2)[i], damping_rate(law, V), atol=1e-9)
    v1 = np.full(len(batch), 0.1)
    assert batch.force(v1).shape == (len(batch),)
    np.testing.assert_allclose(batch.force(v1), f2[:, np.argmin(abs(V - 0.1))], atol=1e-9)
    with pytest.raises(ValueError, match="batch"):
        batch.force(np.zeros(3))


def test_batch_from_dual_rate_arrays():
    c = np.array([3000.0, 3500.0, 4000.0])
    batch = DamperBatch.from_dual_rate(c, 0.3, 0.05, 1500)
    f = batch.force(np.full(3, -0.03))
    np.testing.assert_allclose(f, -c * 1.3 * 0.03)


def test_table_extrapolates_with_last_slope():
    t = LAWS[-1]
    assert damper_force(t, 0.5) == pytest.approx(800 + (800 - 450) / 0.2 * 0.2)
    assert damper_force(t, -0.5) == pytest.approx(-1500 - 3000 * 0.2)
    assert damper_force(t, 0.075) == pytest.approx(375)


def test_parse_damper_dispatch():
    assert isinstance(parse_damper({"model": "four_way", **LAWS[3].model_dump(exclude={"model"})}), FourWayDamper)
    with pytest.raises(InputError, match=r"front\.damper\.model: required field is missing; known damper models"):
        parse_damper({"c": 1}, "front.damper")
