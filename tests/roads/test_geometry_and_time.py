"""Events, skidpad mapping, and conversion of roads to wheel inputs in time."""

import numpy as np
import pytest
from scipy.signal import welch

from damperopt.errors import InputError
from damperopt.roads.iso8608 import psd
from damperopt.roads.profile import Road, generate, read_csv, write_csv
from damperopt.roads.skidpad import FS_SKIDPAD, SkidpadPath, wheel_radii
from damperopt.roads.wheel_input import wheel_inputs


def test_events_have_their_shape_and_position():
    road = generate({"kind": "flat", "length": 40, "dx": 0.01, "events": [
        {"kind": "step", "at": 10.0, "height": 0.02, "tracks": "left"},
        {"kind": "bump", "at": 20.0, "length": 0.34, "height": 0.06},
        {"kind": "pothole", "at": 30.0, "length": 0.5, "depth": 0.03, "tracks": "right"},
    ]})
    x, zl, zr = road.x, road.z_left, road.z_right
    # step: 0 before 10 m, 0.02 after, left only
    assert np.all(zl[x < 9.999] == 0) and np.all(zl[(x >= 10.0) & (x < 19.99)] == pytest.approx(0.02))
    # bump: half sine, 0.06 high at its middle (20.17 m), on both tracks
    mid = np.argmin(np.abs(x - 20.17))
    assert zr[mid] == pytest.approx(0.06, abs=1e-5)
    quarter = np.argmin(np.abs(x - (20.0 + 0.34 / 6)))
    assert zr[quarter] == pytest.approx(0.06 * np.sin(np.pi * (x[quarter] - 20.0) / 0.34), rel=1e-9)
    assert np.all(zr[(x > 20.35) & (x < 29.99)] == 0)
    # pothole: -0.03 on the right over 30-30.5 m, left untouched apart from the step
    inside = (x > 30.001) & (x < 30.499)
    assert np.all(zr[inside] == pytest.approx(-0.03)) and np.all(zl[inside] == pytest.approx(0.02))
    assert np.all(zr[x > 30.51] == 0)


def test_skidpad_geometry_of_the_study():
    """URE05e appendix B: R = 8.3 m with a 1.225 m track gives R_i = 7.6875 m, R_o = 8.9125 m."""
    assert wheel_radii(8.3, 1.225) == pytest.approx((7.6875, 8.9125))
    assert FS_SKIDPAD["driven_radius"] == 8.3
    # the driven radius hugs the inner cones: inner circle radius 7.625 m + half a 1.35 m car
    assert FS_SKIDPAD["inner_circle_diameter"] / 2 < 8.3 < FS_SKIDPAD["outer_circle_diameter"] / 2


@pytest.mark.parametrize("direction", ["clockwise", "counterclockwise"])
def test_skidpad_mapping_both_directions(direction):
    s = np.linspace(0, 100, 11)
    xl, pl, xr, pr = SkidpadPath(8.3, direction).road_positions(s, 1.2)
    r_i, r_o = 8.3 - 0.6, 8.3 + 0.6
    if direction == "clockwise":  # right turn: right wheel inner, reads the left profile
        assert (pr, pl) == ("left", "right")
        np.testing.assert_allclose(xr, s * r_i / 8.3)
        np.testing.assert_allclose(xl, s * r_o / 8.3)
    else:
        assert (pl, pr) == ("left", "right")
        np.testing.assert_allclose(xl, s * r_i / 8.3)
        np.testing.assert_allclose(xr, s * r_o / 8.3)


def test_skidpad_directions_mirror_and_reduce_to_straight():
    road = generate({"kind": "iso8608", "class": "B", "length": 600, "seed": 3})
    t = np.arange(0, 20, 0.002)
    kw = dict(wheelbase=1.6, track_front=1.2, track_rear=1.18)
    cw = wheel_inputs(road, 11.0, t, path=SkidpadPath(8.3, "clockwise"), **kw)
    ccw = wheel_inputs(road, 11.0, t, path=SkidpadPath(8.3, "counterclockwise"), **kw)
    np.testing.assert_array_equal(cw.z[[1, 0, 3, 2]], ccw.z)  # FR<->FL, RR<->RL
    straight = wheel_inputs(road, 11.0, t, wheelbase=1.6)
    huge = wheel_inputs(road, 11.0, t, path=SkidpadPath(1e9, "counterclockwise"), **kw)
    np.testing.assert_allclose(huge.z, straight.z, atol=1e-7)  # R = 1e9 m shifts a wheel by s t / 2R ~ 1e-7 m
    # on a real radius the phase between tracks is disrupted: the inputs differ from straight
    assert np.max(np.abs(ccw.z[1] - straight.z[1])) > 1e-3


def test_rear_input_is_front_delayed_by_wheelbase_over_speed():
    road = generate({"kind": "iso8608", "class": "C", "length": 500, "seed": 9})
    v, L, dt = 20.0, 1.6, 0.001
    t = np.arange(0, 10, dt)
    w = wheel_inputs(road, v, t, wheelbase=L)
    lag = int(round(L / v / dt))  # 80 samples, exact for these numbers
    np.testing.assert_allclose(w.z[2, lag:], w.z[0, :-lag], atol=1e-12)
    np.testing.assert_allclose(w.z[3, lag:], w.z[1, :-lag], atol=1e-12)
    # a delay that is not a whole number of steps (17 m/s): the rear at t equals the front at t - L/v
    v2 = 17.0
    w2 = wheel_inputs(road, v2, t, wheelbase=L, start=1.0)
    later = t >= L / v2
    front_earlier = wheel_inputs(road, v2, t[later] - L / v2, wheelbase=L, start=1.0)
    np.testing.assert_allclose(w2.z[2, later], front_earlier.z[0], atol=1e-12)
    np.testing.assert_allclose(w2.z[3, later], front_earlier.z[1], atol=1e-12)


@pytest.mark.parametrize("dt", [0.001, 0.004])
def test_time_domain_psd_keeps_the_band(dt):
    """Up-sampled (v dt < dx) and decimated (v dt > dx) inputs keep the PSD in the band.

    The time PSD G_t(f) [m^2/Hz] maps to space by G(n) = v G_t(v n). It is compared
    with the Welch PSD of the same stretch of profile in space, with segments of the
    same length (1280 m), so the realisation's own scatter cancels and what is left
    is the resampling's distortion: octave-band ratios within 2 %. Against the
    target itself the octaves stay within the 15 % of the synthesis test.
    """
    v = 20.0
    road = generate({"kind": "iso8608", "class": "C", "length": 6000, "seed": 21, "tracks": "identical"})
    t = np.arange(0, 290, dt)
    w = wheel_inputs(road, v, t)
    f, gt = welch(w.z[0], fs=1 / dt, nperseg=int(round(1280 / (v * dt))))
    n, g = f / v, gt * v  # variance: integral of G_t df = integral of G dn with f = v n
    covered = road.x <= v * t[-1]
    ns, gs = welch(road.z_left[covered], fs=1 / road.dx, nperseg=int(round(1280 / road.dx)))
    k = min(n.size, ns.size)
    np.testing.assert_allclose(n[:k], ns[:k], rtol=1e-9)  # same lines in both
    n, g, gs = n[:k], g[:k], gs[:k]
    lo = 0.011
    while 2 * lo <= 2.83:
        m = (n >= lo) & (n < 2 * lo)
        assert g[m].sum() / gs[m].sum() == pytest.approx(1.0, abs=0.02), (dt, lo)
        assert g[m].sum() / psd(n[m], 256e-6).sum() == pytest.approx(1.0, abs=0.15), (dt, lo)
        lo *= 2
    # the height rate is the derivative of the height: a central difference agrees to its own
    # error, a factor sin(2 pi f dt) / (2 pi f dt) that is 2 % at the band's top (56.6 Hz) at 1 ms
    err = np.gradient(w.z[0], t)[100:-100] - w.zdot[0, 100:-100]
    allowed = 0.015 if dt == 0.001 else 0.2
    assert np.std(err) / np.std(w.zdot[0]) < allowed


def test_decimation_removes_what_would_alias():
    """A 8 cycles/m ripple sampled every 0.1 m (Nyquist 5 cycles/m) must vanish, not alias to 2 cycles/m."""
    dx = 0.02
    x = np.arange(0, 200 + dx / 2, dx)
    ripple = 0.001 * np.sin(2 * np.pi * 8.0 * x)
    slow = 0.01 * np.sin(2 * np.pi * 0.5 * x)
    road = Road(x, ripple + slow, slow.copy(), dx)
    t = np.arange(0, 9, 0.005)  # v dt = 0.1 m at 20 m/s
    w = wheel_inputs(road, 20.0, t)
    np.testing.assert_allclose(w.z[0, 50:-50], w.z[1, 50:-50], atol=2e-5)  # ripple gone, slow wave intact
    # the mirror extension makes the first few samples ring (a kink at the record end); beyond them exact
    np.testing.assert_allclose(w.z[1, 10:], 0.01 * np.sin(2 * np.pi * 0.5 * 20 * t[10:]), atol=1e-5)


def test_csv_round_trip(tmp_path):
    road = generate({"kind": "iso8608", "class": "A", "length": 50, "seed": 1})
    p = tmp_path / "road.csv"
    write_csv(road, p)
    back = read_csv(p)
    np.testing.assert_allclose(back.z_left, road.z_left, rtol=1e-8, atol=1e-15)
    np.testing.assert_allclose(back.x, road.x, atol=1e-9)
    assert back.dx == pytest.approx(0.05)
    via_spec = generate({"kind": "csv", "path": "road.csv", "events": [{"kind": "step", "at": 10, "height": 0.01}]},
                        base_dir=tmp_path)
    np.testing.assert_allclose(via_spec.z_right[back.x >= 10], back.z_right[back.x >= 10] + 0.01, atol=1e-12)


def test_run_longer_than_road_is_refused():
    road = generate({"kind": "flat", "length": 100})
    with pytest.raises(InputError, match=r"road.length = 100 m: too short"):
        wheel_inputs(road, 20.0, np.arange(0, 10, 0.001), wheelbase=1.6)


def test_time_step_too_coarse_for_band_is_refused():
    road = generate({"kind": "iso8608", "class": "A", "length": 1000})
    with pytest.raises(InputError, match=r"dt = 0.01 s: too coarse .* use dt <= 0.00795"):
        wheel_inputs(road, 20.0, np.arange(0, 10, 0.01))
