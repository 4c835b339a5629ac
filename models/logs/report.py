"""One-call entry points of ``damperopt log show|compare|road`` and the log API route.

Each takes the log (a path or uploaded bytes), the options as plain values, and returns
a JSON-ready dict; the CLI and the API only parse arguments and print or answer.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from damperopt.errors import InputError
from damperopt.models.logs.channel_map import CORNERS
from damperopt.models.logs.channels import (POLYORDER, WINDOW_MS, damper_velocity, heave_pitch_roll, histogram,
                                            segment_mask, shares, understeer)
from damperopt.models.logs.log import Log, load_log
from damperopt.models.logs.validation import DEFAULT_KNEE, axle_knee

__all__ = ["show", "compare", "road", "parse_range", "plot_histograms", "plot_road"]


def parse_range(text: str | None, name: str):
    """``"LO:HI"`` -> (lo, hi) floats (either side may be empty: open); None passes through."""
    if text is None:
        return None
    if isinstance(text, (tuple, list)):
        return tuple(float(x) for x in text)
    parts = str(text).split(":")
    if len(parts) != 2:
        raise InputError(f"{name} = {text!r}: must be LO:HI (e.g. 10:25)", field=name)
    try:
        lo = float(parts[0]) if parts[0].strip() else -np.inf
        hi = float(parts[1]) if parts[1].strip() else np.inf
    except ValueError:
        raise InputError(f"{name} = {text!r}: LO and HI must be numbers", field=name) from None
    return lo, hi


def _load(source, channel_map, name):
    return source if isinstance(source, Log) else load_log(source, channel_map, name=name)


def _mask(log: Log, segment: dict | None):
    segment = segment or {}
    if not any(segment.get(k) is not None for k in ("speed", "ay", "time")):
        return None
    return segment_mask(log, speed=segment.get("speed"), ay=segment.get("ay"), time=segment.get("time"),
                        min_duration=float(segment.get("min_duration", 0.0)))


def _vehicle(vehicle):
    if vehicle is None:
        return None
    from damperopt.models.vehicle import load_vehicle
    return load_vehicle(vehicle)


def _log_info(log: Log, mask) -> dict:
    return {
        "format": log.report.get("format"), "source": log.report.get("source"), "rate_hz": log.rate,
        "duration_s": log.duration, "selected_s": None if mask is None else float(np.sum(mask) / log.rate),
        "jitter": log.report.get("jitter"), "duplicate_time_stamps_dropped": log.report.get("duplicate_time_stamps_dropped"),
        "channels": log.report.get("channels"), "notes": log.report.get("notes"),
    }


def _rms(x) -> float | None:
    x = np.asarray(x, float)
    x = x[np.isfinite(x)]
    return float(np.sqrt(np.mean(x**2))) if x.size else None


def show(source, channel_map=None, vehicle=None, knee=None, segment: dict | None = None,
         window_ms: float = WINDOW_MS, polyorder: int = POLYORDER, name: str | None = None) -> dict:
    """Per damper: ``velocity_rms_m_s``, ``histogram``, ``shares``; the log's import report; with a
    vehicle, heave/pitch/roll and understeer RMS.

    The knee is ``knee`` if given, else the vehicle's damper law's, else ``DEFAULT_KNEE``.
    """
    log = _load(source, channel_map, name)
    veh = _vehicle(vehicle)
    mask = _mask(log, segment)
    sel = np.ones(log.time.size, bool) if mask is None else mask
    dampers = {}
    velocities = {}
    for c in CORNERS:
        if not log.has(f"damper_{c}"):
            continue
        axle = "front" if c[0] == "F" else "rear"
        if knee is not None:
            k = (knee, knee) if np.isscalar(knee) else tuple(knee)
        elif veh is not None and getattr(veh, axle) is not None:
            k = axle_knee(veh, axle)
        else:
            k = (DEFAULT_KNEE, DEFAULT_KNEE)
        v = damper_velocity(np.where(sel, log.get(f"damper_{c}"), np.nan), log.rate, window_ms, polyorder,
                            channel=f"damper_{c}")
        velocities[c] = v
        dampers[c] = {"velocity_rms_m_s": _rms(v), "histogram": histogram(v), "shares": shares(v, k),
                      "knee_m_s": [float(k[0]), float(k[1])]}
    if not dampers:
        raise InputError("damper_FL: the log has no damper position channel (damper_FL .. damper_RR); name the "
                         "columns in the channel map", field="damper_FL")
    out = {"log": _log_info(log, mask), "filter": {"method": "savitzky_golay", "window_ms": window_ms,
                                                    "polyorder": polyorder}, "dampers": dampers}
    if veh is not None:
        derived = {}
        geometry = veh.front is not None and veh.rear is not None and all(
            x is not None for x in (veh.wheelbase, veh.front.track, veh.rear.track))
        if len(velocities) == 4 and geometry:
            pos = {c: np.where(sel, log.get(f"damper_{c}"), np.nan) for c in CORNERS}
            hpr = heave_pitch_roll(pos, {"front": veh.front.motion_ratio, "rear": veh.rear.motion_ratio},
                                   veh.wheelbase, veh.front.track, veh.rear.track)
            derived.update({"heave_rms_m": _rms(hpr["heave"] - np.nanmean(hpr["heave"])),
                            "pitch_rms_rad": _rms(hpr["pitch"] - np.nanmean(hpr["pitch"])),
                            "roll_rms_rad": _rms(hpr["roll"] - np.nanmean(hpr["roll"]))})
        try:
            from damperopt.models.logs.channels import wheel_loads

            pos = {c: np.where(sel, log.get(f"damper_{c}"), np.nan) for c in velocities}
            loads = wheel_loads(pos, velocities, veh)
        except InputError as exc:  # a vehicle without the keys the estimate needs: say so, keep the rest
            derived["wheel_load"] = {"not_estimated": str(exc)}
        else:
            derived["wheel_load"] = {}
            for c, fz in loads.items():
                f = fz[np.isfinite(fz)]
                if f.size:
                    derived["wheel_load"][c] = {"mean_n": float(np.mean(f)), "rms_n": float(np.std(f)),
                                                "dlc": float(np.std(f) / np.mean(f))}
        if all(log.has(k) for k in ("speed", "yaw_rate", "steering_wheel_angle")) and veh.wheelbase and veh.steering_ratio:
            us = understeer(log.get("speed")[sel], log.get("yaw_rate")[sel], log.get("steering_wheel_angle")[sel],
                            veh.wheelbase, veh.steering_ratio)
            u = us["understeer"][np.isfinite(us["understeer"])]
            derived["understeer_mean_rad_s"] = float(np.mean(u)) if u.size else None
        out["derived"] = derived
    return out


def compare(source, vehicle, road=None, channel_map=None, knee=None, segment: dict | None = None,
            window_ms: float = WINDOW_MS, polyorder: int = POLYORDER, name: str | None = None) -> dict:
    """The logged histograms beside the model's (:func:`validation.compare_with_model`).

    ``road``: a road spec (dict or YAML path, a top-level ``road`` key or the mapping
    itself); None: the road identified from this log (:func:`road`).
    """
    from damperopt.models.logs.road_id import identify_road
    from damperopt.models.logs.validation import compare_with_model
    from damperopt.spec import load_document

    log = _load(source, channel_map, name)
    veh = _vehicle(vehicle)
    mask = _mask(log, segment)
    road_source = "given"
    if road is None:
        est = identify_road(log, veh, window_ms=window_ms, polyorder=polyorder, mask=mask)
        spec = est.road_spec()
        road_source = "identified from the log"
    else:
        doc = load_document(road) if isinstance(road, (str, Path)) else dict(road)
        spec = doc["road"] if isinstance(doc.get("road"), dict) else doc
    sel = np.ones(log.time.size, bool) if mask is None else mask
    speed = log.get("speed")[sel]
    duration = min(120.0, max(10.0, float(sel.sum()) / log.rate))
    spec = dict(spec)
    need = float(np.nanmax(speed)) * (duration + 8.0) + float(veh.wheelbase or 0.0) + 10.0
    if spec.get("kind") in ("iso8608", "psd") and spec.get("length", 1000.0) < need:
        spec["length"] = float(np.ceil(need / 100.0) * 100.0)  # long enough for the simulated run
    out = compare_with_model(log, veh, spec, mask=mask, knee=knee, window_ms=window_ms, polyorder=polyorder,
                             duration=duration)
    out["road_source"] = road_source
    out["log"] = _log_info(log, mask)
    return out


def road(source, vehicle, channel_map=None, segment: dict | None = None, band_hz=(1.0, 25.0),
         window_s: float = 4.0, window_ms: float = WINDOW_MS, polyorder: int = POLYORDER,
         name: str | None = None):
    """The identified road (:func:`road_id.identify_road`) as a :class:`~road_id.RoadEstimate`."""
    from damperopt.models.logs.road_id import identify_road

    log = _load(source, channel_map, name)
    veh = _vehicle(vehicle)
    return identify_road(log, veh, band_hz=band_hz, window_s=window_s, window_ms=window_ms, polyorder=polyorder,
                         mask=_mask(log, segment))


def plot_histograms(result: dict, folder) -> list[Path]:
    """One PNG per damper of a :func:`show` or :func:`compare` result (logged, and model if present)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    items = result.get("dampers") or {c: r["log"] | {"model": r["model"]} for c, r in result["corners"].items()}
    paths = []
    for c, r in items.items():
        edges = np.array(r["histogram"]["edges_m_s"])
        centres = np.r_[edges[0] - 0.0125, 0.5 * (edges[1:] + edges[:-1]), edges[-1] + 0.0125]
        fig, ax = plt.subplots(figsize=(7, 4), dpi=110)
        ax.bar(centres * 1e3, np.array(r["histogram"]["fraction"]) * 100, width=22, color="C0", alpha=0.7, label="log")
        if "model" in r:
            ax.step(centres * 1e3, np.array(r["model"]["histogram"]["fraction"]) * 100, where="mid", color="C3",
                    label="model")
        ax.set_xlabel("damper velocity [mm/s] (compression +; end bins open)")
        ax.set_ylabel("share of samples [%]")
        ax.set_title(f"damper {c}")
        ax.legend()
        p = folder / f"histogram_{c}.png"
        fig.savefig(p, bbox_inches="tight")
        plt.close(fig)
        paths.append(p)
    return paths


def plot_road(estimate, path) -> Path:
    """The binned road PSD of an identification, the fitted line and the ISO 8608 class limits (PNG)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from damperopt.roads.iso8608 import CLASSES, psd

    path = Path(path)
    n = np.array(estimate.points["n"])
    nn = np.geomspace(estimate.band_n[0], estimate.band_n[1], 50)
    fig, ax = plt.subplots(figsize=(7, 4.5), dpi=110)
    for name, rc in CLASSES.items():
        if rc.upper is not None:
            ax.loglog(nn, psd(nn, rc.upper, 2.0), color="0.85", lw=0.8, zorder=0)
        ax.text(nn[-1] * 1.03, psd(nn[-1], rc.mean, 2.0), name, color="0.6", fontsize=8, va="center")
    ax.loglog(n, estimate.points["gd"], "o", ms=4, color="C0", label="log, inverted through the quarter car")
    (g0, g1), (w0, w1) = estimate.gd_n0_interval, estimate.waviness_interval
    ax.loglog(nn, psd(nn, estimate.gd_n0, estimate.waviness), color="C3",
              label=f"fit Gd(n0) = {estimate.gd_n0:.3g} m³ ({g0:.3g}..{g1:.3g}), w = {estimate.waviness:.2f} "
                    f"({w0:.2f}..{w1:.2f})")
    ax.set_xlabel("spatial frequency n [cycles/m]")
    ax.set_ylabel("Gd(n) [m³]")
    ax.set_ylim(min(estimate.points["gd"]) / 5, max(estimate.points["gd"]) * 5)
    ax.legend(fontsize=8)
    fig.savefig(path, bbox_inches="tight")
    plt.close(fig)
    return path
