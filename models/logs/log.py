"""A log on a uniform time grid, in SI units, under damperopt's channel names.

:func:`load_log` reads a file (:mod:`.readers`), finds each damperopt channel through
the channel map (:mod:`.channel_map`), converts it to SI (:mod:`.units`) and puts it
on one uniform time grid:

- The time channel must increase; repeated time stamps are dropped (reported); a
  step back in time is refused.
- The grid rate is the nominal rate of the fastest channel: 1 / the mean of its own time
  steps within 0.5-1.5 of its median step (so jitter averages out and dropped samples
  or gaps do not count), rounded to a whole hertz when within 1 %. The jitter reported
  is the largest channel's std/mean of its own steps outside gaps. The grid starts at the first time stamp; times
  are reported from 0.
- Each channel is resampled from *its own* finite samples by linear interpolation, so
  a channel logged slower than the export rate (empty cells between its samples) and
  uneven time stamps (jitter) are both handled. Where a channel's own samples are more
  than ``gap_factor`` (2.5) of its own median spacing apart, the interval is a **gap**:
  the grid there is NaN, never interpolated across. Gaps and jitter are reported.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from damperopt.errors import InputError
from damperopt.models.logs.channel_map import CHANNELS, DEFAULT_NAMES, ChannelMap, load_channel_map
from damperopt.models.logs.readers import RawLog, read_raw
from damperopt.models.logs.units import SI_UNITS, normalise_unit, to_si

__all__ = ["Log", "load_log", "from_arrays", "GAP_FACTOR"]

GAP_FACTOR = 2.5
"""A step longer than this many times a channel's median spacing is a gap [-]."""


@dataclass(frozen=True)
class Log:
    """Logged channels on a uniform grid.

    Attributes
    ----------
    time : ndarray (n,)
        [s] from 0, uniform.
    rate : float
        Grid rate [Hz].
    channels : dict
        damperopt name -> ndarray (n,) in SI (NaN in gaps).
    report : dict
        How the log was read: format, source, per channel the log column, unit as
        written, native rate and gaps; rows, jitter, dropped duplicates.
    metadata : dict
        The file's header block.
    """

    time: np.ndarray
    rate: float
    channels: dict
    report: dict = field(default_factory=dict)
    metadata: dict = field(default_factory=dict)

    @property
    def duration(self) -> float:
        """[s]"""
        return float(self.time[-1] - self.time[0]) if self.time.size else 0.0

    def has(self, name: str) -> bool:
        return name in self.channels

    def get(self, name: str) -> np.ndarray:
        """The channel ``name``; InputError naming it when the log has none."""
        if name not in self.channels:
            raise InputError(
                f"{name}: the log has no such channel (found: {', '.join(self.channels) or 'none'}); "
                f"name its column in the channel map", field=name)
        return self.channels[name]

    def select(self, mask) -> "Log":
        """A copy with samples outside ``mask`` set to NaN (the grid is kept)."""
        mask = np.asarray(mask, bool)
        ch = {k: np.where(mask, v, np.nan) for k, v in self.channels.items()}
        return Log(self.time, self.rate, ch, dict(self.report, selected_s=float(mask.sum() / self.rate)),
                   self.metadata)


def _find(raw: RawLog, channel: str, cmap: ChannelMap):
    ref = cmap.channels.get(channel)
    if ref is not None:
        try:
            return raw.column(ref.name), ref
        except KeyError:
            raise InputError(
                f"map.channels.{channel} = {ref.name!r}: no such column in {raw.source} "
                f"(columns: {', '.join(raw.names)})", field=f"map.channels.{channel}") from None
    for candidate in DEFAULT_NAMES[channel]:
        try:
            return raw.column(candidate), None
        except KeyError:
            continue
    return None, None


def _regular_step(ts) -> float:
    """Mean of the steps within 0.5-1.5 of the median step [s]: robust to jitter, dropped samples, gaps."""
    d = np.diff(ts)
    if d.size == 0:
        return float("nan")
    med = np.median(d)
    return float(np.mean(d[(d >= 0.5 * med) & (d <= 1.5 * med)]))


def _nominal_rate(dt_median: float) -> float:
    r = 1.0 / dt_median
    return float(round(r)) if round(r) > 0 and abs(r - round(r)) <= 0.01 * r else float(r)


def _resample(ts, vs, grid, gap_factor):
    """Linear interpolation of samples (ts, vs) onto grid, NaN in gaps and outside."""
    out = np.full(grid.size, np.nan)
    if ts.size < 2:
        return out, [], float("nan")
    d = np.diff(ts)
    step = float(np.median(d))
    out = np.interp(grid, ts, vs, left=np.nan, right=np.nan)
    gaps = []
    for i in np.flatnonzero(d > gap_factor * step):
        a, b = ts[i], ts[i + 1]
        out[(grid > a) & (grid < b)] = np.nan
        gaps.append((float(a), float(b)))
    return out, gaps, 1.0 / step


def from_arrays(time, channels: dict, units: dict | None = None, source: str = "<arrays>",
                gap_factor: float = GAP_FACTOR, fmt: str = "arrays", metadata: dict | None = None) -> Log:
    """A :class:`Log` from arrays already named as damperopt channels.

    Parameters
    ----------
    time : array_like
        Time stamps in ``units['time']`` (default s).
    channels : dict
        damperopt name -> values, in ``units[name]`` (default SI).
    """
    units = units or {}
    names = ["time"] + list(channels)
    cols = [np.asarray(time, float)] + [np.asarray(v, float) for v in channels.values()]
    n = cols[0].size
    for k, c in zip(names, cols):
        if c.shape != (n,):
            raise InputError(f"{k}: {c.shape[0] if c.ndim else 0} samples, the time channel has {n}", field=k)
    raw = RawLog(fmt, metadata or {}, tuple(names), tuple(units.get(k, _si_unit(k)) for k in names),
                 np.stack(cols, axis=1), source)
    return _build(raw, ChannelMap(), gap_factor)


def _si_unit(name: str) -> str:
    return SI_UNITS[CHANNELS[name]] if name in CHANNELS else ""


def load_log(source, channel_map=None, gap_factor: float = GAP_FACTOR, name: str | None = None) -> Log:
    """Read a log file (MoTeC, AiM or plain CSV) into a :class:`Log`.

    Parameters
    ----------
    source : path or bytes
        The file, or its content (an upload).
    channel_map : path, dict or ChannelMap, optional
        Log columns for damperopt's channels; the defaults fill in the rest.
    gap_factor : float
        See :data:`GAP_FACTOR`.

    Raises
    ------
    InputError
        No time channel, a mapped column missing, a unit that is unknown or of the
        wrong quantity, time going backwards, fewer than 2 samples: each naming the channel.
    """
    raw = read_raw(source, name=name)
    return _build(raw, load_channel_map(channel_map), gap_factor)


def _build(raw: RawLog, cmap: ChannelMap, gap_factor: float) -> Log:
    found = {}
    for channel in CHANNELS:
        idx, ref = _find(raw, channel, cmap)
        if idx is not None:
            found[channel] = (idx, ref)
    if "time" not in found:
        raise InputError(
            f"time: the log {raw.source} has no time channel (looked for {', '.join(DEFAULT_NAMES['time'])}; "
            f"columns: {', '.join(raw.names)}); name it in the channel map as channels.time", field="time")
    report: dict = {"format": raw.format, "source": raw.source, "notes": list(raw.notes), "channels": {}}
    si = {}
    for channel, (idx, ref) in found.items():
        col = raw.names[idx]
        unit = ref.unit if (ref is not None and ref.unit) else raw.units[idx]
        label = f"{channel} (column {col!r})"
        if not normalise_unit(unit):
            raise InputError(
                f"{label}: the log gives no unit; write it in the header (e.g. '{col} [mm]') or give "
                f"channels.{channel}.unit in the channel map", field=channel)
        values = to_si(raw.data[:, idx], unit, label, CHANNELS[channel])
        if ref is not None and ref.invert:
            values = -values
        si[channel] = values
        report["channels"][channel] = {"column": col, "unit": unit, "inverted": bool(ref is not None and ref.invert)}

    t = si.pop("time")
    ok = np.isfinite(t)
    rows = np.flatnonzero(ok)
    t = t[ok]
    if t.size < 2:
        raise InputError(f"time: the log has {t.size} time stamp(s); needs at least 2", field="time")
    d = np.diff(t)
    back = np.flatnonzero(d < 0)
    if back.size:
        k = int(back[0])
        raise InputError(
            f"time: goes back from {t[k]:.6g} s to {t[k + 1]:.6g} s at data row {int(rows[k + 1]) + 1}; "
            "a log must be one run with increasing time (export laps separately)", field="time")
    keep = np.r_[True, d > 0]
    report["duplicate_time_stamps_dropped"] = int((~keep).sum())
    t = t[keep]
    rows = rows[keep]
    d = np.diff(t)
    # the grid step: the fastest channel's regular step (a channel's own time stamps; the
    # time column itself when no other channel is found)
    steps = [_regular_step(t[np.isfinite(v[rows])]) for v in si.values()] or [_regular_step(t)]
    steps = [x for x in steps if np.isfinite(x)] or [_regular_step(t)]
    dt = min(steps)
    rate = _nominal_rate(dt)
    span = float(t[-1] - t[0])
    if span * rate > 20 * t.size + 100:
        raise InputError(
            f"time: {t.size} time stamps span {span:.6g} s, but the regular step {dt:.6g} s ({rate:g} Hz) would make "
            f"{span * rate:.3g} samples: the log is mostly gaps; export one continuous run", field="time")
    n = int(np.floor(span * rate + 1e-9)) + 1
    grid = t[0] + np.arange(n) / rate
    report.update(rows=int(t.size), rate_hz=rate, start_s=float(t[0]), largest_step_s=float(d.max()))
    jitters = []
    channels = {}
    for channel, values in si.items():
        v = values[rows]
        fin = np.isfinite(v)
        resampled, gaps, native = _resample(t[fin], v[fin], grid, gap_factor)
        channels[channel] = resampled
        entry = report["channels"][channel]
        ds = np.diff(t[fin])
        regular = ds[ds <= gap_factor * np.median(ds)] if ds.size else ds
        jitters.append(float(np.std(regular) / np.mean(regular)) if regular.size else 0.0)
        entry.update(native_rate_hz=native, gaps=[[a - t[0], b - t[0]] for a, b in gaps],
                     gap_s=float(sum(b - a for a, b in gaps)),
                     valid_share=float(np.isfinite(resampled).mean()))
    report["jitter"] = max(jitters) if jitters else float(np.std(d) / np.mean(d))
    return Log(grid - t[0], rate, channels, report, dict(raw.metadata))
