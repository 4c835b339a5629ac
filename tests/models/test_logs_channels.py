"""Math channels against closed forms: the Savitzky-Golay derivative, the histogram
shares, heave/pitch/roll, wheel load and the understeer channel."""

from pathlib import Path

import numpy as np
import pytest

from damperopt.errors import InputError
from damperopt.models.logs import channels as ch
from damperopt.models.logs.log import from_arrays
from damperopt.models.vehicle import load_vehicle

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def test_savgol_derivative_exact_on_a_cubic():
    rate = 500.0
    t = np.arange(1000) / rate
    x = 0.01 + 0.2 * t - 0.3 * t**2 + 0.05 * t**3  # order 3: the order-3 fit is exact
    v = ch.damper_velocity(x, rate)
    assert v == pytest.approx(0.2 - 0.6 * t + 0.15 * t**2, abs=1e-9)


def test_savgol_gain_matches_a_sine():
    rate, f = 200.0, 30.0
    t = np.arange(4000) / rate
    v = ch.damper_velocity(np.sin(2 * np.pi * f * t), rate)
    amp = np.max(np.abs(v[100:-100]))
    assert amp / (2 * np.pi * f) == pytest.approx(float(ch.savgol_gain(f, rate)[0]), rel=2e-3)
    # the defaults keep the gain above 0.9 to ~40 Hz at any logger rate
    for r in (200.0, 500.0, 1000.0):
        assert ch.savgol_gain(40.0, r)[0] > 0.9


def test_shares_exact_on_constructed_velocities():
    v = np.r_[np.full(100, 0.02), np.full(50, 0.2), np.full(30, -0.02), np.full(20, -0.3), 0.0]
    s = ch.shares(v, 0.05)
    n = v.size
    assert s == {"low_speed_bump": 101 / n, "high_speed_bump": 50 / n, "low_speed_rebound": 30 / n,
                 "high_speed_rebound": 20 / n}
    # separate knees: 0.2 is at the bump knee (high), -0.3 beyond the rebound knee
    s2 = ch.shares(v, (0.2, 0.35))
    assert s2["high_speed_bump"] == 50 / n and s2["high_speed_rebound"] == 0.0


def test_shares_of_a_sine_through_the_filter():
    """x = A sin(wt): v = A w g cos(wt); P(|v| < k) = (2/pi) arcsin(k / (A w g)), half each way."""
    rate, f, A, knee = 500.0, 2.0, 0.01, 0.05
    t = np.arange(int(rate * 50)) / rate  # 100 periods
    v = ch.damper_velocity(A * np.sin(2 * np.pi * f * t), rate)[250:-250]
    amp = A * 2 * np.pi * f * float(ch.savgol_gain(f, rate)[0])
    low = 2 / np.pi * np.arcsin(knee / amp)
    s = ch.shares(v, knee)
    tol = 2.0 / (rate / f)  # a sample per level crossing
    assert s["low_speed_bump"] == pytest.approx(low / 2, abs=tol)
    assert s["low_speed_rebound"] == pytest.approx(low / 2, abs=tol)
    assert s["high_speed_bump"] == pytest.approx((1 - low) / 2, abs=tol)


def test_histogram_bins_are_the_simulated_metrics_bins():
    from damperopt.models.metrics import VELOCITY_BIN_EDGES

    h = ch.histogram(np.array([-1.0, -0.29, 0.0, 0.0125, 0.31]))
    assert h["edges_m_s"] == [float(e) for e in VELOCITY_BIN_EDGES]
    frac = np.array(h["fraction"])
    assert frac.sum() == pytest.approx(1.0) and frac[0] == 0.2 and frac[-1] == 0.2


def test_rate_too_low_and_log_too_short_name_the_channel():
    with pytest.raises(InputError, match=r"damper_RL: at 100 Hz a 20 ms"):
        ch.damper_velocity(np.zeros(1000), 100.0, channel="damper_RL")
    with pytest.raises(InputError, match=r"damper_FR: the longest stretch .* shorter than the 20 ms"):
        ch.damper_velocity(np.zeros(6), 500.0, channel="damper_FR")


def test_heave_pitch_roll_closed_form():
    mr = {"front": 2.0, "rear": 1.5}
    L, tf, tr = 1.6, 1.2, 1.1
    z = np.zeros(3)
    # pure heave: all dampers 10 mm in compression -> wheel travel 20 / 15 mm
    pos = {"FL": z + 0.01, "FR": z + 0.01, "RL": z + 0.01, "RR": z + 0.01}
    r = ch.heave_pitch_roll(pos, mr, L, tf, tr, reference=0.0)
    assert r["heave"] == pytest.approx((0.02 + 0.015) / 2)
    assert r["pitch"] == pytest.approx((0.02 - 0.015) / L)
    assert r["roll"] == pytest.approx(0.0, abs=1e-15)
    # right side compressed, left extended (a left turn): roll positive
    pos = {"FL": z - 0.005, "FR": z + 0.005, "RL": z - 0.004, "RR": z + 0.004}
    r = ch.heave_pitch_roll(pos, mr, L, tf, tr, reference=0.0)
    assert r["roll"] == pytest.approx((0.02 / tf + 0.012 / tr) / 2)
    assert r["heave"] == pytest.approx(0.0, abs=1e-15)


def test_wheel_load_static_spring_and_damper():
    from damperopt.models.vehicle import corner_sprung_mass

    veh = load_vehicle(EXAMPLES / "ure05e_vehicle.yaml")
    ax = veh.front
    x = np.array([0.0, 0.01, 0.0])
    v = np.array([0.0, 0.0, 0.1])
    fz = ch.wheel_loads({"FL": x}, {"FL": v}, veh, reference=0.0)["FL"]
    static = (corner_sprung_mass(veh, "front") + ax.unsprung_mass) * 9.80665
    assert fz[0] == pytest.approx(static)
    assert fz[1] - static == pytest.approx(ax.spring_rate * 0.01 / ax.motion_ratio)
    # dual-rate damper at 0.1 m/s in bump: c (1 - e_d) up to the knee, c_high above it
    d = ax.damper
    f_damper = d.c * (1 - d.e_d) * d.knee + d.c_high * (0.1 - d.knee)
    assert fz[2] - static == pytest.approx(f_damper / ax.motion_ratio, rel=1e-6)


def test_understeer_zero_for_neutral_steer_and_signed():
    L, ratio = 1.6, 4.5
    v = np.full(4, 15.0)
    swa = np.array([0.45, -0.45, 0.45, 0.45])
    r_neutral = v * swa / ratio / L
    u = ch.understeer(v, r_neutral * np.array([1, 1, 0.8, 1.2]), swa, L, ratio)
    assert u["understeer"][:2] == pytest.approx([0.0, 0.0], abs=1e-15)
    assert u["understeer"][2] > 0 and u["understeer"][3] < 0  # less yaw than the reference: understeer
    assert u["understeer_angle"][2] == pytest.approx(0.2 * 0.45 / ratio, rel=1e-12)  # delta - L r / v = 0.2 delta
    # with an understeer gradient K the reference is v delta / (L + K v^2)
    K = 0.002
    u2 = ch.understeer(v, v * swa / ratio / (L + K * v**2), swa, L, ratio, understeer_gradient=K)
    assert u2["understeer"] == pytest.approx(np.zeros(4), abs=1e-15)
    assert np.isnan(ch.understeer(np.array([2.0]), np.array([0.1]), np.array([0.1]), L, ratio)["understeer"][0])


def test_segment_mask_by_speed_ay_time():
    t = np.arange(0, 10, 0.01)
    log = from_arrays(t, {"speed": t * 2.0, "ay": np.where(t > 5, -12.0, 3.0)})
    m = ch.segment_mask(log, speed=(4.0, 16.0))
    assert log.time[m].min() == pytest.approx(2.0) and log.time[m].max() == pytest.approx(8.0)
    m = ch.segment_mask(log, ay=(10.0, 20.0), time=(0.0, 7.0))  # |ay|
    assert log.time[m].min() > 5.0 and log.time[m].max() <= 7.0 + 1e-9
    with pytest.raises(InputError, match="segment"):
        ch.segment_mask(log, speed=(100.0, 200.0))
