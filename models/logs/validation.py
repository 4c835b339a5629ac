"""Model validation: the logged damper-velocity histogram beside the model's.

The model side is the quarter car of each logged corner's axle
(:func:`synthetic.synthesise_log`: the vehicle's own damper law, left and right tracks,
the rear delayed by wheelbase / speed) at the **logged speeds**: one run per 2 m/s class
of the selection's speed, for its share of the time, pooled in the logged proportions
(:func:`speed_classes`), over the given road, sampled at the log's rate and differentiated by the **same**
Savitzky-Golay filter, so that both histograms come through the same measurement chain
(the model has no sensor noise). Per corner:

- the two histograms (:func:`channels.histogram`, the bins of the simulated metrics);
- the four shares at the knee, side by side;
- the Kolmogorov-Smirnov statistic D = sup |F_log(v) - F_model(v)| between the two
  velocity distributions (its p-value is not given: samples of a signal are
  autocorrelated, so the test's independence assumption does not hold);
- the L1 bin error sum |p_log - p_model| over the histogram bins (0 = identical, 2 = disjoint);
- the RMS velocities.

The knee is the damper law's (compression and rebound knees of its four-way form), or
``DEFAULT_KNEE`` for a linear damper, unless one is given.
"""

from __future__ import annotations

import numpy as np
import scipy.stats

from damperopt.errors import InputError
from damperopt.models.logs.channel_map import CORNERS
from damperopt.models.logs.channels import POLYORDER, WINDOW_MS, damper_velocity, histogram, shares

__all__ = ["DEFAULT_KNEE", "axle_knee", "compare_with_model", "speed_classes"]

DEFAULT_KNEE = 0.05
"""Knee [m/s] used for a damper law without one (a linear damper)."""


def axle_knee(vehicle, axle: str) -> tuple[float, float]:
    """(bump, rebound) knee [m/s] of the axle's damper law; DEFAULT_KNEE where it has none."""
    from damperopt.models.dampers import to_four_way

    fw = to_four_way(getattr(vehicle, axle).damper)
    kb = fw.knee_compression if fw.knee_compression > 0 else DEFAULT_KNEE
    kr = fw.knee_rebound if fw.knee_rebound > 0 else DEFAULT_KNEE
    return float(kb), float(kr)


def speed_classes(speed, width: float = 2.0, min_share: float = 0.02) -> list[tuple[float, float]]:
    """(mean speed [m/s], share of time [-]) of the logged speeds in bins ``width`` wide.

    Samples below 1 m/s are left out (a car at rest is no ride); bins holding less than
    ``min_share`` of the rest are dropped and the shares renormalised.
    """
    v = np.asarray(speed, float)
    v = v[np.isfinite(v) & (v >= 1.0)]
    if v.size == 0:
        raise InputError("speed: no sample at 1 m/s or more in the selection; the model needs a forward speed",
                         field="speed")
    idx = np.floor(v / width).astype(int)
    out = []
    for k in np.unique(idx):
        sel = idx == k
        share = sel.mean()
        if share >= min_share:
            out.append((float(v[sel].mean()), float(share)))
    total = sum(sh for _, sh in out)
    return [(sp, sh / total) for sp, sh in out]


def compare_with_model(log, vehicle, road, mask=None, knee=None, window_ms: float = WINDOW_MS,
                       polyorder: int = POLYORDER, duration: float | None = None, step: float = 0.001,
                       speed_bin: float | None = 2.0) -> dict:
    """Logged and simulated damper-velocity histograms and shares per corner (module doc).

    Parameters
    ----------
    log : Log
    vehicle : Vehicle
    road : dict
        Road spec (``roads.profile``); long enough for ``duration`` at the logged speed.
    mask : array of bool, optional
        Samples of the log to use.
    knee : float or (float, float), optional
        [m/s]; default: the damper law's.
    duration : float, optional
        Simulated duration [s]; default the selected log time, at most 120 s.
    speed_bin : float or None
        The model runs at each class of logged speed ``speed_bin`` [m/s] wide
        (:func:`speed_classes`), for its share of the time (at least 5 s each), and its
        samples are pooled in the logged proportions; None: one run at the mean speed.

    Returns
    -------
    dict
        ``speed_m_s``, ``simulated_s``, ``corners`` -> {``log``, ``model`` (each
        ``velocity_rms_m_s``, ``histogram``, ``shares``), ``ks_statistic``, ``l1_bin_error``, ``knee_m_s``}.
    """
    from damperopt.models.logs.synthetic import synthesise_log

    sel = np.ones(log.time.size, bool) if mask is None else np.asarray(mask, bool)
    speed = log.get("speed")[sel]
    speed = speed[np.isfinite(speed)]
    if speed.size == 0:
        raise InputError("speed: no finite sample in the selection", field="speed")
    v_mean = float(np.mean(speed))
    if not v_mean > 0:
        raise InputError(f"speed: mean {v_mean:g} m/s over the selection; the model needs a forward speed > 0",
                         field="speed")
    corners = [c for c in CORNERS if log.has(f"damper_{c}")
               and getattr(vehicle, "front" if c[0] == "F" else "rear") is not None]
    if not corners:
        raise InputError("damper_FL: the log has no damper position channel for an axle of the vehicle",
                         field="damper_FL")
    logged = {c: damper_velocity(np.where(sel, log.get(f"damper_{c}"), np.nan), log.rate, window_ms, polyorder,
                                 channel=f"damper_{c}") for c in corners}
    if duration is None:
        duration = min(120.0, max(10.0, float(sel.sum()) / log.rate))
    classes = [(v_mean, 1.0)] if speed_bin is None else speed_classes(speed, speed_bin)
    runs = []
    for sp, share in classes:
        d = max(5.0, share * duration)
        t, ch = synthesise_log(vehicle, road, sp, d, rate=log.rate, offset=0.0, step=step)
        runs.append((share, {c: damper_velocity(ch[f"damper_{c}"], log.rate, window_ms, polyorder,
                                                channel=f"model damper_{c}") for c in corners}))
    out = {"speed_m_s": v_mean, "speed_range_m_s": [float(speed.min()), float(speed.max())],
           "speed_classes": [{"speed_m_s": sp, "share": sh} for sp, sh in classes],
           "simulated_s": float(sum(max(5.0, sh * duration) for _, sh in classes)), "road": dict(road),
           "corners": {}}
    for c in corners:
        axle = "front" if c[0] == "F" else "rear"
        k = axle_knee(vehicle, axle) if knee is None else ((knee, knee) if np.isscalar(knee) else tuple(knee))
        lv = logged[c][np.isfinite(logged[c])]
        parts = [(share, v[c][np.isfinite(v[c])]) for share, v in runs]
        m_total = min(p.size / share for share, p in parts)  # pooled in the logged proportions
        mv = np.concatenate([p[: int(share * m_total)] for share, p in parts])
        hl, hm = histogram(lv), histogram(mv)
        out["corners"][c] = {
            "knee_m_s": [float(k[0]), float(k[1])],
            "log": {"velocity_rms_m_s": float(np.sqrt(np.mean(lv**2))), "histogram": hl, "shares": shares(lv, k)},
            "model": {"velocity_rms_m_s": float(np.sqrt(np.mean(mv**2))), "histogram": hm, "shares": shares(mv, k)},
            "ks_statistic": float(scipy.stats.ks_2samp(lv, mv).statistic),
            "l1_bin_error": float(np.sum(np.abs(np.array(hl["fraction"]) - np.array(hm["fraction"])))),
        }
    return out
