"""Math channels of a log: damper velocity, histogram and shares, heave/pitch/roll,
wheel load, understeer, segment selection.

Definitions (signs as in the rest of damperopt: compression positive; ISO 8855 axes,
x forward, y left, z up):

- **Damper velocity** [m/s]: the Savitzky-Golay derivative of the damper position: a
  least-squares polynomial of order ``polyorder`` (3) over a centred window of
  ``window_ms`` (20 ms, rounded to an odd number of samples), differentiated at the
  centre [1]_. Its gain relative to the ideal derivative is :func:`savgol_gain`
  (above 0.9 up to about 42 Hz for the defaults, at any rate). Computed on each
  contiguous stretch without gaps; stretches shorter than the window are left out.
- **Histogram**: share of samples per bin of :data:`models.metrics.VELOCITY_BIN_EDGES`
  (25 mm/s bins over +-0.3 m/s, one open bin at each end), the same bins as the
  simulated histogram. **Shares** at the knee ``v_k`` (or a pair, bump and rebound):
  ``low_speed_bump`` 0 <= v < v_k, ``high_speed_bump`` v >= v_k, ``low_speed_rebound``
  -v_k < v < 0, ``high_speed_rebound`` v <= -v_k; they sum to 1 (a sample at exactly 0
  counts as low-speed bump).
- **Heave, pitch, roll** from the four damper positions x_i and motion ratios (wheel
  travel w_i = MR x_i): heave = mean w_i [m] (positive down, i.e. compression);
  pitch = (w_front - w_rear) / wheelbase [rad] (positive nose down); roll =
  ((w_FR - w_FL)/t_f + (w_RR - w_RL)/t_r) / 2 [rad] (positive right side down, as in a
  left turn). Positions are taken from a reference (their median over the log by default).
- **Wheel load** [N]: static corner load (corner sprung mass + unsprung mass) g, plus at
  the wheel the spring force k (x - x_ref) / MR, the damper force F(v)/MR of the vehicle's
  damper law and the anti-roll bar's +-K_arb (w_R - w_L) / t^2. Unsprung inertia and tyre
  damping are neglected; the reference position is by default the record's equilibrium
  (mean spring + damper force zero: the mean load is the static load).
- **Understeer** [rad/s]: the steady-state bicycle yaw rate at the logged speed and steer,
  r_ss = v delta / (L + K v^2) with delta = steering-wheel angle / steering ratio and the
  understeer gradient K [rad/(m/s^2)] (0: the neutral-steer reference), minus the logged yaw
  rate, signed so that a positive value is understeer (|r| below |r_ss|) in either direction
  [2]_. Also the understeer angle delta - L r / v [rad], with the same sign rule.
  NaN below ``min_speed``.

References
----------
.. [1] A. Savitzky and M. J. E. Golay, "Smoothing and differentiation of data by
   simplified least squares procedures", Anal. Chem. 36(8), 1627-1639, 1964.
.. [2] W. F. Milliken and D. L. Milliken, *Race Car Vehicle Dynamics*, SAE, 1995, ch. 5
   (steady-state yaw rate of the bicycle model, understeer gradient).
"""

from __future__ import annotations

import numpy as np
import scipy.signal

from damperopt.errors import InputError
from damperopt.models.logs.channel_map import CORNERS
from damperopt.models.metrics import VELOCITY_BIN_EDGES

__all__ = [
    "WINDOW_MS", "POLYORDER", "window_samples", "savgol_gain", "pieces", "damper_velocity",
    "histogram", "shares", "SHARE_KEYS", "heave_pitch_roll", "wheel_loads", "understeer", "segment_mask",
]

WINDOW_MS = 20.0
"""Default Savitzky-Golay window [ms]."""
POLYORDER = 3
"""Default Savitzky-Golay polynomial order [-]."""

SHARE_KEYS = ("low_speed_bump", "high_speed_bump", "low_speed_rebound", "high_speed_rebound")


def window_samples(rate: float, window_ms: float = WINDOW_MS, polyorder: int = POLYORDER,
                   channel: str = "damper") -> int:
    """Odd number of samples in a ``window_ms`` window at ``rate`` [Hz].

    Raises
    ------
    InputError
        Fewer than ``polyorder + 2`` samples: the sample rate is too low for the filter.
    """
    n = 2 * int(round(window_ms * 1e-3 * rate / 2.0)) + 1
    need = polyorder + 2 if polyorder % 2 else polyorder + 3
    if n < need:
        raise InputError(
            f"{channel}: at {rate:g} Hz a {window_ms:g} ms Savitzky-Golay window holds {n} sample(s); the order-"
            f"{polyorder} derivative needs at least {need}: log at >= {1e3 * (need - 1) / window_ms:g} Hz or widen "
            f"the window to >= {1e3 * (need - 1) / rate:g} ms", field=channel)
    return n


def savgol_gain(frequency, rate: float, window_ms: float = WINDOW_MS, polyorder: int = POLYORDER) -> np.ndarray:
    """|H_SG(f)| / (2 pi f): the derivative filter's gain relative to the ideal derivative [-]."""
    n = window_samples(rate, window_ms, polyorder)
    c = scipy.signal.savgol_coeffs(n, polyorder, deriv=1, delta=1.0 / rate, use="dot")
    k = np.arange(n) - n // 2
    f = np.atleast_1d(np.asarray(frequency, float))
    H = (c[None, :] * np.exp(2j * np.pi * f[:, None] * k[None, :] / rate)).sum(axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        g = np.abs(H) / (2 * np.pi * f)
    return np.where(f > 0, g, 1.0)


def pieces(mask, min_length: int = 1) -> list[slice]:
    """Contiguous runs of True in ``mask`` at least ``min_length`` long, as slices."""
    m = np.r_[False, np.asarray(mask, bool), False]
    d = np.diff(m.astype(np.int8))
    starts, ends = np.flatnonzero(d == 1), np.flatnonzero(d == -1)
    return [slice(int(a), int(b)) for a, b in zip(starts, ends) if b - a >= min_length]


def damper_velocity(position, rate: float, window_ms: float = WINDOW_MS, polyorder: int = POLYORDER,
                    channel: str = "damper") -> np.ndarray:
    """Savitzky-Golay damper velocity [m/s] of a damper position [m] sampled at ``rate`` [Hz].

    NaN where the position is NaN and on stretches shorter than the window.

    Raises
    ------
    InputError
        Rate too low for the window (:func:`window_samples`), or no stretch of the log
        as long as the window (both naming ``channel``).
    """
    x = np.asarray(position, float)
    n = window_samples(rate, window_ms, polyorder, channel)
    out = np.full(x.shape, np.nan)
    runs = pieces(np.isfinite(x), n)
    if not runs:
        longest = max((s.stop - s.start for s in pieces(np.isfinite(x))), default=0)
        raise InputError(
            f"{channel}: the longest stretch without gaps has {longest} sample(s) ({longest / rate:.3g} s), shorter "
            f"than the {window_ms:g} ms filter window ({n} samples)", field=channel)
    for s in runs:
        out[s] = scipy.signal.savgol_filter(x[s], n, polyorder, deriv=1, delta=1.0 / rate, mode="interp")
    return out


def _finite(v) -> np.ndarray:
    v = np.asarray(v, float).ravel()
    return v[np.isfinite(v)]


def histogram(velocity, edges=VELOCITY_BIN_EDGES) -> dict:
    """Damper-velocity histogram: share of samples per bin (open bins at both ends).

    Returns
    -------
    dict
        ``edges_m_s`` and ``fraction`` (len(edges) + 1 values, summing to 1), ``samples``.
    """
    v = _finite(velocity)
    edges = np.asarray(edges, float)
    idx = np.searchsorted(edges, v, side="right")
    counts = np.bincount(idx, minlength=edges.size + 1)
    frac = counts / max(v.size, 1)
    return {"edges_m_s": [float(e) for e in edges], "fraction": [float(f) for f in frac], "samples": int(v.size),
            "note": "first bin below the first edge, last bin above the last; compression positive"}


def _knees(knee) -> tuple[float, float]:
    kb, kr = (knee, knee) if np.isscalar(knee) else tuple(knee)
    for name, k in (("knee.bump", kb), ("knee.rebound", kr)):
        if not (np.isfinite(k) and k > 0):
            raise InputError(f"{name} = {k!r}: must be > 0 m/s", field="knee")
    return float(kb), float(kr)


def shares(velocity, knee) -> dict:
    """The four shares of samples at the knee (a velocity [m/s] or (bump, rebound)); see the module doc."""
    kb, kr = _knees(knee)
    v = _finite(velocity)
    n = max(v.size, 1)
    return {
        "low_speed_bump": float(np.count_nonzero((v >= 0) & (v < kb)) / n),
        "high_speed_bump": float(np.count_nonzero(v >= kb) / n),
        "low_speed_rebound": float(np.count_nonzero((v < 0) & (v > -kr)) / n),
        "high_speed_rebound": float(np.count_nonzero(v <= -kr) / n),
    }


def _reference(x, reference):
    if reference == "median":
        return np.nanmedian(x)
    if reference == "start":
        return x[np.flatnonzero(np.isfinite(x))[0]]
    return float(reference)


def heave_pitch_roll(positions: dict, motion_ratio: dict, wheelbase: float, track_front: float,
                     track_rear: float, reference="median") -> dict:
    """Heave [m], pitch [rad], roll [rad] from the four damper positions [m] (module doc).

    Parameters
    ----------
    positions : dict
        ``FL, FR, RL, RR`` -> damper position [m], compression positive.
    motion_ratio : dict
        ``front`` and ``rear`` wheel/damper travel [-].
    reference : ``"median"``, ``"start"`` or float
        Position subtracted first.
    """
    for k in CORNERS:
        if k not in positions:
            raise InputError(f"damper_{k}: heave, pitch and roll need all four damper positions", field=f"damper_{k}")
    for name, val in (("wheelbase", wheelbase), ("front.track", track_front), ("rear.track", track_rear)):
        if val is None or not val > 0:
            raise InputError(f"{name} = {val!r}: must be > 0 m for heave, pitch and roll", field=name)
    w = {}
    for c in CORNERS:
        x = np.asarray(positions[c], float)
        mr = motion_ratio["front" if c[0] == "F" else "rear"]
        w[c] = mr * (x - _reference(x, reference))
    heave = (w["FL"] + w["FR"] + w["RL"] + w["RR"]) / 4.0
    pitch = ((w["FL"] + w["FR"]) / 2.0 - (w["RL"] + w["RR"]) / 2.0) / wheelbase
    roll = ((w["FR"] - w["FL"]) / track_front + (w["RR"] - w["RL"]) / track_rear) / 2.0
    return {"heave": heave, "pitch": pitch, "roll": roll}


def wheel_loads(positions: dict, velocities: dict, vehicle, reference="equilibrium") -> dict:
    """Vertical wheel-load estimate [N] per corner (module doc).

    Parameters
    ----------
    positions, velocities : dict
        Corner (``FL``...) -> damper position [m] and velocity [m/s]; corners missing
        from either are skipped (the anti-roll bar term needs both corners of an axle).
    vehicle : Vehicle
    reference : ``"equilibrium"``, ``"median"``, ``"start"``, float or dict
        Damper position [m] at the static load. ``equilibrium`` (default): the position at
        which the mean spring plus damper force over the record is zero,
        ``mean(x) + mean(F(v)) / k``, so that the mean load is the static load (right for a
        straight-line run; an asymmetric damper's jacking then shows in the position, not
        in the load). Give the positions at rest (a dict per corner) for logs with steady
        load transfer (a skidpad).
    """
    from damperopt.models.dampers import DamperBatch
    from damperopt.models.ride import G_ACC
    from damperopt.models.vehicle import corner_sprung_mass, require_fields

    out = {}
    forces, rel = {}, {}
    for c in CORNERS:
        if c not in positions or c not in velocities:
            continue
        ax = getattr(vehicle, "front" if c[0] == "F" else "rear")
        v = np.asarray(velocities[c], float)
        fd = np.full(v.shape, np.nan)
        ok = np.isfinite(v)
        fd[ok] = np.asarray(DamperBatch.from_specs([ax.damper]).force(v[ok][None, :]), float).reshape(-1)
        forces[c] = fd
        x = np.asarray(positions[c], float)
        if isinstance(reference, dict):
            ref = float(reference[c])
        elif reference == "equilibrium":
            both = np.isfinite(x) & np.isfinite(fd)
            ref = float(np.mean(x[both]) + np.mean(fd[both]) / ax.spring_rate)
        else:
            ref = _reference(x, reference)
        rel[c] = x - ref
    for c in CORNERS:
        if c not in rel:
            continue
        axle = "front" if c[0] == "F" else "rear"
        require_fields(vehicle, [f"{axle}.unsprung_mass"], "the wheel-load estimate")
        ax = getattr(vehicle, axle)
        mr = ax.motion_ratio
        static = (corner_sprung_mass(vehicle, axle) + ax.unsprung_mass) * G_ACC
        fz = static + ax.spring_rate * rel[c] / mr + forces[c] / mr
        other = c[0] + ("R" if c[1] == "L" else "L")
        if ax.anti_roll_stiffness > 0 and other in rel:
            require_fields(vehicle, [f"{axle}.track"], "the anti-roll bar term of the wheel-load estimate")
            wl = mr * (rel[c[0] + "L"])
            wr = mr * (rel[c[0] + "R"])
            m = ax.anti_roll_stiffness * (wr - wl) / ax.track**2
            fz = fz + (m if c[1] == "R" else -m)
        out[c] = fz
    return out


def understeer(speed, yaw_rate, steering_wheel_angle, wheelbase: float, steering_ratio: float,
               understeer_gradient: float = 0.0, min_speed: float = 5.0) -> dict:
    """Understeer channels (module doc): ``yaw_rate_reference`` [rad/s], ``understeer`` [rad/s],
    ``understeer_angle`` [rad]."""
    for name, val in (("wheelbase", wheelbase), ("steering_ratio", steering_ratio)):
        if val is None or not val > 0:
            raise InputError(f"{name} = {val!r}: must be > 0 for the understeer channel", field=name)
    v = np.asarray(speed, float)
    r = np.asarray(yaw_rate, float)
    delta = np.asarray(steering_wheel_angle, float) / steering_ratio
    fast = v >= min_speed
    vv = np.where(fast, v, np.nan)
    r_ss = vv * delta / (wheelbase + understeer_gradient * vv**2)
    sign = np.sign(r_ss)
    return {
        "yaw_rate_reference": r_ss,
        "understeer": sign * (r_ss - r),
        "understeer_angle": sign * (delta - wheelbase * r / vv),
    }


def segment_mask(log, speed=None, ay=None, time=None, min_duration: float = 0.0) -> np.ndarray:
    """Samples of ``log`` inside every given range.

    Parameters
    ----------
    speed : (lo, hi) [m/s], optional
    ay : (lo, hi) [m/s^2], optional
        Range of the lateral acceleration's magnitude |ay|.
    time : (t0, t1) [s], optional
    min_duration : float
        Runs shorter than this [s] are dropped.
    """
    m = np.ones(log.time.size, bool)
    for name, rng, values in (("speed", speed, None), ("ay", ay, None), ("time", time, log.time)):
        if rng is None:
            continue
        lo, hi = rng
        if not lo <= hi:
            raise InputError(f"segment.{name} = [{lo}, {hi}]: the lower bound must not exceed the upper", field=name)
        x = values if values is not None else log.get(name)
        if name == "ay":
            x = np.abs(x)
        with np.errstate(invalid="ignore"):
            m &= (x >= lo) & (x <= hi)
    if min_duration > 0:
        keep = np.zeros_like(m)
        for s in pieces(m, int(np.ceil(min_duration * log.rate))):
            keep[s] = True
        m = keep
    if not m.any():
        raise InputError(f"segment: no sample of the log satisfies speed={speed}, ay={ay}, time={time}",
                         field="segment")
    return m
