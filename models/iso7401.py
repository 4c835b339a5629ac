"""ISO 7401 lateral transient response metrics: step, pulse and sine-sweep steer.

Step steer (docs/scenarios.md), for a response y(t) (yaw rate, lateral acceleration):

- time origin ``t0``: the instant the steering-wheel angle first reaches 50 % of
  its final value;
- ``steady_state``: the mean of y over the last ``steady_window`` (0.5 s) of the run;
- ``response_time``: from t0 until y first reaches 90 % of steady state;
- ``peak_response_time``: from t0 to the first peak (first local maximum of
  ``y * sign(steady)`` above steady state); None when y has no peak above steady
  state (a first-order or overdamped response), overshoot 0 then;
- ``overshoot`` [-]: (peak - steady) / steady at that first peak;
- ``settling_time``: from t0 until y stays within +-10 % of steady state.

A response with no steady state, or a car that spun (:func:`limit_state`), gets no
numbers at all: ``steady_state`` is None and the run is reported as such.

Crossing instants are interpolated linearly between samples. Default acceptance
limits :data:`MILLIKEN_LIMITS` (as quoted in the URE05e study): yaw overshoot <= 15 %,
yaw response <= 0.2 s, yaw settling <= 0.7 s; lateral acceleration response <= 0.4 s,
overshoot <= 20 %, settling <= 0.7 s.

Pulse steer (one sine period of steering): ``peak_time_lag`` (response peak minus
input peak), ``zero_crossing_time`` (from t0 to the response's first change of
sign after its first peak, the end of the first lobe) and ``response_time`` (from
t0 to 90 % of the response's first peak), with t0 the instant the input reaches
50 % of its first peak.

Sine sweep: gain and phase of a response per degree of steering-wheel angle
against frequency, by the H1 estimator ``H = S_xy / S_xx`` (Welch cross spectra).

References
----------
.. [1] ISO 7401:2011, Road vehicles - Lateral transient response test methods -
   Open-loop test methods.
.. [2] W. F. Milliken, D. L. Milliken, *Race Car Vehicle Dynamics*, SAE, 1995.
.. [3] S. van Rijk, *Optimization of the Damper Settings of the URE05e*, TU Eindhoven,
   2010, section 3.4 (limits).
.. [4] L. Kostrzewski, RT12e MSc thesis, Wroclaw, 2021, sections 3.3 and 5.1.
"""

from __future__ import annotations

import numpy as np

from damperopt.errors import InputError

__all__ = ["MILLIKEN_LIMITS", "time_origin", "step_response_metrics", "step_steer_metrics",
           "pulse_response_metrics", "sweep_response"]

#: Default acceptance limits per response: max response time [s], overshoot [-], settling time [s].
MILLIKEN_LIMITS = {
    "yaw_rate": {"response_time": 0.2, "overshoot": 0.15, "settling_time": 0.7},
    "lateral_acceleration": {"response_time": 0.4, "overshoot": 0.20, "settling_time": 0.7},
}


def _crossing(t, y, level, start):
    """First instant at or after index ``start`` where y reaches ``level`` (rising), interpolated."""
    above = np.nonzero(y[start:] >= level)[0]
    if above.size == 0:
        return None
    k = start + above[0]
    if k == 0 or y[k - 1] >= level:
        return float(t[k])
    return float(t[k - 1] + (level - y[k - 1]) * (t[k] - t[k - 1]) / (y[k] - y[k - 1]))


def time_origin(t, steer, fraction: float = 0.5) -> float:
    """Instant the steering input first reaches ``fraction`` of its final value [s].

    Parameters
    ----------
    t : array_like
        [s]
    steer : array_like
        Steering-wheel angle (any unit); the final value is its last sample.
    """
    t, s = np.asarray(t, float), np.asarray(steer, float)
    final = s[-1]
    if final == 0:
        raise InputError("steering_wheel_angle: the final steering input is zero; no step to measure")
    tc = _crossing(t, s * np.sign(final), fraction * abs(final), 0)
    return float(tc)


def step_response_metrics(t, y, t0: float, steady_window: float = 0.5, band: float = 0.10) -> dict:
    """ISO 7401 step metrics of one response.

    Parameters
    ----------
    t : array_like (nt,)
        Uniform time [s].
    y : array_like (nt,)
        Response (yaw rate [rad/s], lateral acceleration [m/s^2], ...).
    t0 : float
        Time origin [s] (:func:`time_origin`).
    steady_window : float
        Steady state = mean over the last ``steady_window`` seconds [s].
    band : float
        Settling band, relative to steady state [-].

    Returns
    -------
    dict
        ``steady_state``, ``response_time`` [s], ``peak_response_time`` [s] or None,
        ``peak``, ``overshoot`` [-], ``settling_time`` [s].

    Raises
    ------
    InputError
        A run shorter than twice the steady window after t0, or a zero steady state.
    """
    t, y = np.asarray(t, float), np.asarray(y, float)
    if t[-1] - t0 < 2 * steady_window:
        raise InputError(f"duration: the run must last at least {2 * steady_window:g} s after the steering "
                         f"input (t0 = {t0:.3g} s, run ends at {t[-1]:.3g} s)", field="duration")
    tail = t >= t[-1] - steady_window + 1e-12
    ss = float(np.mean(y[tail]))
    if ss == 0 or not np.isfinite(ss):
        raise InputError("steady state of the response is zero or not finite: no step to measure")
    sgn = np.sign(ss)
    yn = y * sgn / abs(ss)  # normalised: steady state 1
    k0 = int(np.searchsorted(t, t0))
    tr = _crossing(t, yn, 0.9, k0)
    # first peak: first local maximum above 1 after the response passes 1
    peak_t, peak = None, None
    k1 = np.nonzero(yn[k0:] > 1.0)[0]
    if k1.size:
        k = k0 + k1[0]
        while k + 1 < yn.size and yn[k + 1] >= yn[k]:
            k += 1
        if k + 1 < yn.size:  # a true local maximum, not the end of the record
            # parabolic refinement of the peak
            if 0 < k < yn.size - 1:
                y0, y1, y2 = yn[k - 1], yn[k], yn[k + 1]
                den = y0 - 2 * y1 + y2
                off = 0.5 * (y0 - y2) / den if den != 0 else 0.0
                dt = t[1] - t[0]
                peak_t = float(t[k] + off * dt)
                peak = float(y1 - 0.25 * (y0 - y2) * off)
            else:
                peak_t, peak = float(t[k]), float(yn[k])
    outside = np.nonzero(np.abs(yn[k0:] - 1.0) > band)[0]
    if outside.size == 0:
        ts = 0.0
    else:
        k = k0 + outside[-1]
        if k + 1 >= yn.size:
            ts = None
        else:
            a, b = abs(yn[k] - 1.0) - band, abs(yn[k + 1] - 1.0) - band
            ts = float(t[k] + a / (a - b) * (t[k + 1] - t[k])) - t0
    return {
        "steady_state": ss,
        "response_time": None if tr is None else tr - t0,
        "peak_response_time": None if peak_t is None else peak_t - t0,
        "peak": None if peak is None else peak * abs(ss) * sgn,
        "overshoot": 0.0 if peak is None else peak - 1.0,
        "settling_time": ts,
    }


#: Sideslip beyond which a step steer counts as a spin [rad] (15 deg). A Formula
#: Student car at its limit runs 3-6 deg of body sideslip; far beyond ~10 deg a driver
#: no longer recovers it with the steering alone, and the full car's small-angle tyre
#: kinematics stop being valid. An engineering threshold, not a standard: a scenario
#: can set its own (``spin_sideslip``).
SPIN_SIDESLIP = float(np.radians(15.0))

#: A steady state needs the sideslip rate to vanish: |a_y - u r| within this share of
#: |a_y| over the steady window (a_y = dv_y/dt + u r in body axes) [-].
STEADY_SLIP_RATE_BAND = 0.05


def limit_state(t, t0: float, speed: float, yaw_rate, lateral_acceleration, lateral_velocity,
                steady_window: float = 0.5, spin_sideslip: float = SPIN_SIDESLIP) -> dict:
    """Did the car spin, and does its response reach a steady state at all?

    Parameters
    ----------
    t : array_like (nt,)
        [s]
    t0 : float
        Time origin of the steering input [s].
    speed : float
        Forward speed u [m/s].
    yaw_rate, lateral_acceleration, lateral_velocity : array_like (nt,)
        r [rad/s], a_y [m/s^2] (body axes, a_y = dv_y/dt + u r), v_y [m/s].
    steady_window : float
        The window at the end of the run where a steady state is looked for [s].
    spin_sideslip : float
        Body sideslip beyond which the car counts as spun [rad].

    Returns
    -------
    dict
        ``spun`` (bool), ``sideslip_peak`` [rad] = max |atan(v_y / u)| after t0,
        ``steady`` (bool): no spin, a finite record, and in the steady window
        |a_y - u r| <= :data:`STEADY_SLIP_RATE_BAND` |a_y| (the sideslip no longer
        grows) with r and a_y of one sign; ``reason`` (str or None) saying why not.
    """
    t = np.asarray(t, float)
    r, ay, vy = (np.asarray(a, float) for a in (yaw_rate, lateral_acceleration, lateral_velocity))
    after = t >= t0
    if not (np.all(np.isfinite(r[after])) and np.all(np.isfinite(ay[after])) and np.all(np.isfinite(vy[after]))):
        return {"spun": False, "sideslip_peak": None, "steady": False,
                "reason": "the response is not finite: no steady state"}
    beta = np.arctan2(vy[after], speed)
    beta_peak = float(np.max(np.abs(beta))) if beta.size else 0.0
    if beta_peak > spin_sideslip:
        return {"spun": True, "sideslip_peak": beta_peak, "steady": False,
                "reason": (f"the car spun: body sideslip reached {np.degrees(beta_peak):.1f} deg "
                           f"(spin threshold {np.degrees(spin_sideslip):.0f} deg)")}
    tail = t >= t[-1] - steady_window + 1e-12
    ay_ss, r_ss = float(np.mean(ay[tail])), float(np.mean(r[tail]))
    slip_rate = float(np.mean(ay[tail] - speed * r[tail]))  # = u * d(beta)/dt, small angles
    if ay_ss == 0.0 or np.sign(ay_ss) != np.sign(r_ss) or abs(slip_rate) > STEADY_SLIP_RATE_BAND * abs(ay_ss):
        rate = float(np.degrees(slip_rate / speed))
        return {"spun": False, "sideslip_peak": beta_peak, "steady": False,
                "reason": (f"no steady state: in the last {steady_window:g} s the sideslip still changes by "
                           f"{rate:.3g} deg/s (a_y = {ay_ss:.3g} m/s^2 against u r = {speed * r_ss:.3g} m/s^2)")}
    return {"spun": False, "sideslip_peak": beta_peak, "steady": True, "reason": None}


NO_STEADY_STATE = {"steady_state": None, "response_time": None, "peak_response_time": None, "peak": None,
              "overshoot": None, "settling_time": None}


def step_steer_metrics(t, steering_wheel_angle, responses: dict, limits: dict | None = None,
                       steady_window: float = 0.5, state: dict | None = None) -> dict:
    """Step-steer metrics of several responses with pass/fail against limits.

    Parameters
    ----------
    t : array_like
        [s]
    steering_wheel_angle : array_like
        [deg] (any unit; only its 50 % instant is used).
    responses : dict
        Name -> response array (``yaw_rate``, ``lateral_acceleration``).
    limits : dict, optional
        Name -> {``response_time``, ``overshoot``, ``settling_time``} upper limits;
        default :data:`MILLIKEN_LIMITS`.
    state : dict, optional
        :func:`limit_state` of the run. A spun run, or one with no steady state, has
        no ISO 7401 numbers: every response gets ``steady_state: None`` (and None
        metrics) and ``passes: False``, and the result carries the reason.

    Returns
    -------
    dict
        Name -> metrics of :func:`step_response_metrics` plus ``passes`` (bool) and
        ``limits``; ``t0`` [s]; with ``state``: ``spun``, ``steady``,
        ``sideslip_peak`` [rad] and ``reason``.
    """
    limits = MILLIKEN_LIMITS if limits is None else limits
    t0 = time_origin(t, steering_wheel_angle)
    out: dict = {"t0": t0}
    if state is not None:
        out.update(state)
        if not state["steady"]:
            for name in responses:
                out[name] = {**NO_STEADY_STATE, "passes": False, "limits": dict(limits.get(name, {}))}
            return out
    for name, y in responses.items():
        m = step_response_metrics(t, y, t0, steady_window)
        lim = limits.get(name, {})
        ok = True
        for key, bound in lim.items():
            val = m.get(key)
            ok = ok and val is not None and val <= bound
        m["passes"] = bool(ok)
        m["limits"] = dict(lim)
        out[name] = m
    return out


def pulse_response_metrics(t, steer, y) -> dict:
    """Pulse-steer metrics of one response.

    Parameters
    ----------
    t : array_like
        [s]
    steer : array_like
        Steering input (one sine period starting at rest).
    y : array_like
        Response.

    Returns
    -------
    dict
        ``peak`` (first-lobe extreme of y), ``peak_time_lag`` [s] (response peak minus
        input peak), ``zero_crossing_time`` [s] (t0 to the end of the response's first
        lobe), ``response_time`` [s] (t0 to 90 % of the first peak), ``t0`` [s].
    """
    t, s, y = np.asarray(t, float), np.asarray(steer, float), np.asarray(y, float)
    ks = int(np.argmax(np.abs(s)))
    # first lobe of the input: its largest excursion before the first sign change
    sgn_in = np.sign(s[np.nonzero(s != 0)[0][0]]) if np.any(s != 0) else 1.0
    sn = s * sgn_in
    first_neg = np.nonzero((sn < 0))[0]
    end_in = first_neg[0] if first_neg.size else sn.size
    ks = int(np.argmax(sn[:end_in]))
    t0 = _crossing(t, sn, 0.5 * sn[ks], 0)
    k0 = int(np.searchsorted(t, t0))
    yn = y * sgn_in
    # response's first lobe: from t0 until it changes sign after being positive
    pos = np.nonzero(yn[k0:] > 0)[0]
    if pos.size == 0:
        raise InputError("pulse response: the response never follows the input's sign")
    kstart = k0 + pos[0]
    neg = np.nonzero(yn[kstart:] < 0)[0]
    kend = kstart + neg[0] if neg.size else yn.size
    kp = kstart + int(np.argmax(yn[kstart:kend]))
    peak = float(yn[kp])
    tz = None
    if neg.size:
        k = kend
        tz = float(t[k - 1] + yn[k - 1] / (yn[k - 1] - yn[k]) * (t[k] - t[k - 1])) - t0
    tr = _crossing(t, yn, 0.9 * peak, k0)
    return {"peak": peak * sgn_in, "peak_time_lag": float(t[kp] - t[ks]), "zero_crossing_time": tz,
            "response_time": None if tr is None else tr - t0, "t0": float(t0)}


def sweep_response(t, steering_wheel_angle_deg, y, f_start: float, f_end: float, n_freq: int = 12,
                   nperseg: int | None = None) -> dict:
    """Gain and phase of a response per degree of steering-wheel angle.

    Parameters
    ----------
    t : array_like
        Uniform time [s].
    steering_wheel_angle_deg : array_like
        [deg]
    y : array_like
        Response (yaw rate [rad/s] or lateral acceleration [m/s^2]).
    f_start, f_end : float
        Swept band [Hz]; results at ``n_freq`` frequencies spread over it.

    Returns
    -------
    dict
        ``frequency_hz``, ``gain`` (response unit per deg), ``phase_deg`` (negative =
        response lags), ``coherence`` [-].
    """
    from scipy import signal

    t = np.asarray(t, float)
    fs = 1.0 / (t[1] - t[0])
    x = np.asarray(steering_wheel_angle_deg, float)
    y = np.asarray(y, float)
    nperseg = nperseg or int(min(x.size, max(256, 4 * fs / max(f_start, 1e-3))))
    f, pxy = signal.csd(x, y, fs=fs, nperseg=nperseg)
    _, pxx = signal.welch(x, fs=fs, nperseg=nperseg)
    _, coh = signal.coherence(x, y, fs=fs, nperseg=nperseg)
    H = pxy / pxx
    grid = np.linspace(f_start, f_end, n_freq)
    gain = np.interp(grid, f, np.abs(H))
    phase = np.interp(grid, f, np.unwrap(np.angle(H)))
    return {"frequency_hz": grid.tolist(), "gain": gain.tolist(), "phase_deg": np.degrees(phase).tolist(),
            "coherence": np.interp(grid, f, coh).tolist()}
