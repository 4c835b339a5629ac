"""Readers for logger CSV exports: MoTeC i2, AiM Race Studio and plain CSV.

Layouts (as the programs write them; the hand-written samples in ``tests/data/logs``
follow them):

- **MoTeC i2** "Export Data" CSV: the first row is ``"Format","MoTeC CSV File"``, then
  key/value rows (``Venue``, ``Vehicle``, ``Driver``, ``Device``, ``Comment``, ``Log Date``,
  ``Log Time``, ``Sample Rate``, ``Duration``, ``Range``, ``Beacon Markers``...), several of
  them with a second key/value pair in columns 5-6 (``Workbook``, ``Session``,
  ``Origin Time``, ``Start Time``...). Blank rows, the row of channel names (first
  ``Time``), the row of units, blank rows, then one row per sample, every cell quoted.
- **AiM Race Studio** CSV: the first row is ``"Format","AiM CSV File"`` (Race Studio 3;
  some versions write ``AIM``), then ``Session``/``Venue``, ``Vehicle``, ``Racer``,
  ``Championship``, ``Comment``, ``Date``, ``Time``, ``Sample Rate``, ``Duration``,
  ``Segment``, ``Beacon Markers``, ``Segment Times``; a blank row, channel names, units,
  a blank row, the data. Some exports repeat the name row and add a row of channel
  numbers (``1,2,3...``) after the units; both are skipped. Channels logged slower than
  the export rate have empty cells.
- **Plain CSV**: one header row of names, units either in the name (``Damper FL [mm]``
  or ``Damper FL (mm)``) or in a second row of units; then numbers.
- **ASAM MDF** (``.mf4``/``.mdf``, recognised by its ``MDF`` identification block) through
  asammdf, the maintained reader, when it is installed (the ``mdf`` extra). Each channel
  keeps its own time stamps: they are put on the union of all time stamps with NaN
  where a channel has no sample (like a slow channel of an AiM export), and the units are
  the file's.

Comma, semicolon or tab separators are recognised from the first row; a semicolon or
tab file may use decimal commas. Empty or non-numeric cells read as NaN.
"""

from __future__ import annotations

import csv
import io
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from damperopt.errors import InputError

__all__ = ["RawLog", "read_raw", "FORMATS"]

FORMATS = ("motec", "aim", "csv", "mdf")


@dataclass(frozen=True)
class RawLog:
    """A log as read: channel names, units as written, values as written.

    Attributes
    ----------
    format : str
        ``motec``, ``aim`` or ``csv``.
    metadata : dict
        Header key/value pairs (strings; ``Beacon Markers`` a list).
    names, units : tuple of str
        One per column.
    data : ndarray (rows, columns)
        Values, NaN where a cell is empty or not a number.
    source : str
        File name (or ``<upload>``).
    """

    format: str
    metadata: dict
    names: tuple
    units: tuple
    data: np.ndarray
    source: str = ""
    notes: tuple = field(default_factory=tuple)

    def column(self, name: str) -> int:
        """Index of the column called ``name`` (exact, then case/space-insensitive)."""
        if name in self.names:
            return self.names.index(name)
        key = _key(name)
        for i, n in enumerate(self.names):
            if _key(n) == key:
                return i
        raise KeyError(name)


def _key(name: str) -> str:
    return re.sub(r"[\s_.\-]+", "", str(name)).lower()


def _decode(raw: bytes) -> str:
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError:
        return raw.decode("cp1252", errors="replace")


def _num(cell: str, decimal_comma: bool) -> float:
    s = cell.strip().strip('"').strip()
    if decimal_comma:
        s = s.replace(",", ".")
    try:
        return float(s)
    except ValueError:
        return np.nan


def _is_numeric_row(row, decimal_comma: bool) -> bool:
    cells = [c for c in row if c.strip()]
    return bool(cells) and all(np.isfinite(_num(c, decimal_comma)) for c in cells)


def _matrix(rows, width: int, decimal_comma: bool) -> np.ndarray:
    fixed = [(r + [""] * width)[:width] for r in rows]
    if not decimal_comma:
        try:
            return np.array([[float(c) if c.strip() else np.nan for c in r] for r in fixed], float).reshape(-1, width)
        except ValueError:
            pass
    return np.array([[_num(c, decimal_comma) for c in r] for r in fixed], float).reshape(-1, width)


def _split_name(raw: str) -> tuple[str, str]:
    """``"Damper FL [mm]"`` or ``"Damper FL (mm)"`` -> (``Damper FL``, ``mm``)."""
    s = raw.strip()
    m = re.match(r"^(.*?)\s*[\[(]([^\[\]()]*)[\])]\s*$", s)
    if m and m.group(1).strip():
        return m.group(1).strip(), m.group(2).strip()
    return s, ""


def read_raw(source, name: str | None = None) -> RawLog:
    """Read a MoTeC, AiM or plain CSV log.

    Parameters
    ----------
    source : path or bytes or str
        A file path, or the file's content (bytes, e.g. an upload).
    name : str, optional
        Name used in messages for content given as bytes.

    Raises
    ------
    InputError
        Missing or empty file, no channel-name row, no data rows.
    """
    if isinstance(source, (bytes, bytearray)):
        data, label = bytes(source), name or "<upload>"
    else:
        p = Path(source)
        if not p.is_file():
            raise InputError(f"log = {str(p)!r}: file not found", field="log")
        data, label = p.read_bytes(), str(p)
    if data[:3] == b"MDF":
        return _read_mdf(data, label)
    text = _decode(data)
    lines = text.splitlines()
    first = next((ln for ln in lines if ln.strip()), None)
    if first is None:
        raise InputError(f"log {label}: the file is empty", field="log")
    delim = max((",", ";", "\t"), key=first.count)
    rows = list(csv.reader(io.StringIO("\n".join(lines)), delimiter=delim))
    decimal_comma = delim != ","
    head = rows[0] if rows else []
    if len(head) >= 2 and head[0].strip().strip('"').lower() == "format":
        return _read_headed(rows, head[1].strip(), label, decimal_comma)
    return _read_plain(rows, label, decimal_comma)


MULTI_KEYS = ("Beacon Markers", "Segment Times")


def _read_headed(rows, fmt: str, label: str, decimal_comma: bool) -> RawLog:
    kind = "aim" if "aim" in fmt.lower() else "motec"
    meta: dict = {}
    i = 0
    while i < len(rows) and any(c.strip() for c in rows[i]):
        row = rows[i]
        key = row[0].strip()
        if key in MULTI_KEYS:
            meta[key] = [tok for c in row[1:] for tok in c.split()]
        elif key:
            meta[key] = row[1].strip() if len(row) > 1 else ""
            if len(row) > 2 and row[2].strip() and key in ("Sample Rate", "Duration"):
                meta[key + " Unit"] = row[2].strip()
        if len(row) > 5 and row[4].strip():  # MoTeC's second column of keys
            meta.setdefault(row[4].strip(), row[5].strip())
        i += 1
    if kind == "motec" and "aim" in str(meta.get("Data Source", "")).lower():
        kind = "aim"  # Race Studio 2's "MoTeC CSV" export
    body = [r for r in rows[i:] if any(c.strip() for c in r)]
    if not body:
        raise InputError(f"log {label}: a header block but no channel-name row", field="log")
    names = [c.strip() for c in body[0]]
    while names and not names[-1]:
        names.pop()
    body = body[1:]
    notes = []
    while body and [c.strip() for c in body[0][:len(names)]] == names:
        body = body[1:]
        notes.append("repeated channel-name row skipped")
    units = [""] * len(names)
    if body and not _is_numeric_row(body[0], decimal_comma):
        units = ([c.strip() for c in body[0]] + [""] * len(names))[:len(names)]
        body = body[1:]
    if body and [c.strip() for c in body[0][:len(names)]] == [str(k + 1) for k in range(len(names))]:
        body = body[1:]
        notes.append("row of channel numbers skipped")
    if not body:
        raise InputError(f"log {label}: no data rows after the channel names and units", field="log")
    return RawLog(kind, meta, tuple(names), tuple(units), _matrix(body, len(names), decimal_comma), label,
                  tuple(notes))


def _read_plain(rows, label: str, decimal_comma: bool) -> RawLog:
    rows = [r for r in rows if any(c.strip() for c in r)]
    if not rows or _is_numeric_row(rows[0], decimal_comma):
        raise InputError(f"log {label}: the first row must hold the channel names", field="log")
    split = [_split_name(c) for c in rows[0]]
    names = [n for n, _ in split]
    while names and not names[-1]:
        names.pop()
    units = [u for _, u in split][:len(names)]
    body = rows[1:]
    if body and not _is_numeric_row(body[0], decimal_comma):
        row_units = ([c.strip() for c in body[0]] + [""] * len(names))[:len(names)]
        units = [u or ru for u, ru in zip(units, row_units)]
        body = body[1:]
    if not body:
        raise InputError(f"log {label}: no data rows", field="log")
    return RawLog("csv", {}, tuple(names), tuple(units), _matrix(body, len(names), decimal_comma), label)


def _read_mdf(data: bytes, label: str) -> RawLog:
    """An ASAM MDF file through asammdf (see the module doc)."""
    try:
        from asammdf import MDF
    except ImportError:
        raise InputError(f"log {label}: an MDF file; reading it needs asammdf (pip install 'damperopt[mdf]'), "
                         "or export the log as CSV", field="log") from None
    problem = None
    try:
        mdf = MDF(io.BytesIO(data))
    except Exception as exc:  # noqa: BLE001 - asammdf raises many types for a broken file
        problem = str(exc)
    if problem is not None:
        import gc

        gc.collect()  # let the half-built reader go now, not during someone else's work
        raise InputError(f"log {label}: not a readable MDF file: {problem}", field="log")
    signals = []
    seen = set()
    for g, group in enumerate(mdf.groups):
        master = mdf.masters_db.get(g)
        for i, ch in enumerate(group.channels):
            if i == master or not ch.name:
                continue
            sig = mdf.get(group=g, index=i)
            v = np.asarray(sig.samples)
            if v.ndim != 1 or v.dtype.kind not in "fiub" or sig.timestamps.size != v.size:
                continue
            nm = ch.name if ch.name not in seen else f"{ch.name} (group {g})"
            seen.add(nm)
            signals.append((nm, sig.unit or "", np.asarray(sig.timestamps, float), v.astype(float)))
    if not signals:
        raise InputError(f"log {label}: the MDF file has no numeric channel", field="log")
    t = np.unique(np.concatenate([s[2] for s in signals]))
    cols = [t]
    for _, _, ts, v in signals:
        col = np.full(t.size, np.nan)
        col[np.searchsorted(t, ts)] = v
        cols.append(col)
    meta = {"start_time": str(mdf.header.start_time), "comment": str(mdf.header.comment or "")}
    names = ("Time",) + tuple(s[0] for s in signals)
    units = ("s",) + tuple(s[1] for s in signals)
    return RawLog("mdf", meta, names, units, np.stack(cols, axis=1), label)
