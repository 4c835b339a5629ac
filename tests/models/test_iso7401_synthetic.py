"""ISO 7401 step and pulse metrics against hand-computed values on synthetic responses.

Provenance: closed forms. First order y = 1 - exp(-(t - t0)/tau): response time
tau ln 10, no peak, settling time tau ln 10 (it enters the +-10 % band at 90 %).
Second order (unit step at t0, natural frequency wn, damping zeta):
peak time pi/wd, overshoot exp(-zeta pi / sqrt(1 - zeta^2)), response time the
first root of y = 0.9, settling time the last root of |y - 1| = 0.1 (found by
bracketing the closed-form y between its extrema, i.e. independently of the
metric code's sample search). Tolerance: half a sample (h = 0.1 ms) for times,
1e-5 for overshoot (parabolic peak refinement), 1e-6 for the steady state (the
synthetic tail still rings at exp(-zeta wn t) ~ 1e-7 in the last 0.5 s).
"""

import numpy as np
import pytest
from scipy.optimize import brentq

from damperopt.models.iso7401 import (MILLIKEN_LIMITS, pulse_response_metrics, step_response_metrics,
                            step_steer_metrics, time_origin)

H = 1e-4


def test_first_order():
    tau, t0 = 0.08, 0.3
    t = np.arange(0, 4.0 + H / 2, H)
    y = np.where(t >= t0, 1 - np.exp(-(t - t0) / tau), 0.0) * 2.5
    m = step_response_metrics(t, y, t0)
    assert m["steady_state"] == pytest.approx(2.5, rel=1e-12)
    assert m["response_time"] == pytest.approx(tau * np.log(10), abs=H / 2)
    assert m["peak_response_time"] is None and m["overshoot"] == 0.0
    assert m["settling_time"] == pytest.approx(tau * np.log(10), abs=H / 2)


@pytest.mark.parametrize("zeta", [0.3, 0.5, 0.7])
def test_second_order(zeta):
    wn, t0 = 20.0, 0.2
    wd = wn * np.sqrt(1 - zeta**2)
    phi = np.arccos(zeta)

    def y(tt):
        tt = np.asarray(tt, float) - t0
        return np.where(tt >= 0, 1 - np.exp(-zeta * wn * tt) * np.sin(wd * tt + phi) / np.sqrt(1 - zeta**2), 0.0)

    t = np.arange(0, 3.0 + H / 2, H)
    m = step_response_metrics(t, -0.7 * y(t), t0)  # negative response: signs must not matter
    assert m["steady_state"] == pytest.approx(-0.7, rel=1e-6)  # the tail still rings at exp(-zeta wn t) ~ 1e-7
    assert m["peak_response_time"] == pytest.approx(np.pi / wd, abs=H / 2)
    assert m["overshoot"] == pytest.approx(np.exp(-zeta * np.pi / np.sqrt(1 - zeta**2)), abs=1e-5)
    tr = brentq(lambda s: float(y(t0 + s)) - 0.9, 1e-6, np.pi / wd)
    assert m["response_time"] == pytest.approx(tr, abs=H / 2)
    # settling: last extremum outside the band, then the root between it and the next extremum
    k = np.arange(1, 60)
    ext = k * np.pi / wd
    dev = np.exp(-zeta * wn * ext)  # |y - 1| at the k-th extremum
    outside = np.nonzero(dev > 0.1)[0]
    if outside.size == 0:  # overshoot below 10 %: settles when it first enters the band
        ts = tr
    else:
        last = int(outside[-1])
        ts = brentq(lambda s: abs(float(y(t0 + s)) - 1) - 0.1, ext[last], ext[last] + np.pi / wd)
    assert m["settling_time"] == pytest.approx(ts, abs=H / 2)


def test_time_origin_and_limits():
    t = np.arange(0, 3.0 + H / 2, H)
    swa = 90 * np.clip((t - 0.5) / 0.1, 0, 1)
    assert time_origin(t, swa) == pytest.approx(0.55, abs=1e-9)
    t0 = 0.55
    tau = 0.05
    resp = {"yaw_rate": np.where(t >= t0, 1 - np.exp(-(t - t0) / tau), 0.0),
            "lateral_acceleration": np.where(t >= t0, 1 - np.exp(-(t - t0) / 0.3), 0.0)}
    out = step_steer_metrics(t, swa, resp)
    assert out["yaw_rate"]["passes"]  # 0.115 s response and settling, no overshoot
    assert not out["lateral_acceleration"]["passes"]  # 0.69 s response > 0.4 s
    assert out["yaw_rate"]["limits"] == MILLIKEN_LIMITS["yaw_rate"]


def test_pulse_metrics_on_delayed_sine():
    T, lag, t_start = 0.4, 0.03, 0.5
    t = np.arange(0, 3.0 + H / 2, H)
    s = np.where((t >= t_start) & (t <= t_start + T), np.sin(2 * np.pi * (t - t_start) / T), 0.0)
    tt = t - t_start - lag
    y = np.where((tt >= 0) & (tt <= T), 0.5 * np.sin(2 * np.pi * tt / T), 0.0)
    m = pulse_response_metrics(t, s, y)
    assert m["peak_time_lag"] == pytest.approx(lag, abs=H)
    t0 = t_start + T / 12  # sin reaches 0.5 at phase pi/6
    assert m["t0"] == pytest.approx(t0, abs=H / 2)
    assert m["zero_crossing_time"] == pytest.approx(t_start + lag + T / 2 - t0, abs=H)
    t90 = t_start + lag + np.arcsin(0.9) / (2 * np.pi) * T
    assert m["response_time"] == pytest.approx(t90 - t0, abs=H)
    assert m["peak"] == pytest.approx(0.5, rel=1e-6)
