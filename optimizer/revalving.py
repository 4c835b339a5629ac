"""Revalving specifications: target forces per dyno velocity for the damper supplier.

Per axle, the compression and rebound forces at each dyno velocity at both ends of
the adjustment window, beside the current curve, with the header facts needed to
build it. Forces are at the damper shaft [N], as positive magnitudes; velocities
[m/s]. The ends of the window at each velocity are the minimum and maximum force
over the window's corners: the dual-rate force is monotone in each of c, e_d,
knee (for c_ls >= c_high) and c_high, so its extremes over the box lie at corners.
Every number is the damper law of :mod:`models.dampers` evaluated at that
velocity (tested).
"""

from __future__ import annotations

import io
import json
from dataclasses import dataclass, field
from typing import Mapping, Sequence

import numpy as np
import pandas as pd

from damperopt.models.clicks import ADJUSTER_QUANTITY, window_in_clicks
from damperopt.models.dampers import DamperSpec, damper_force, parse_damper
from damperopt.models.damping import (AT_DAMPER, CONVENTIONS, PHYSICAL, critical_damping,
                                      critical_damping_physical)
from damperopt.optimizer.windows import Interval, box_corners
from damperopt.errors import InputError

__all__ = ["DEFAULT_VELOCITIES", "AxleRevalving", "RevalvingSpec", "axle_revalving", "revalving_from_dict", "CSV_COLUMNS",
           "revalving_header", "SheetAxle", "RevalvingSheet", "revalving_sheet", "SHEET_COLUMNS", "POINT_NOTE"]

DEFAULT_VELOCITIES = (0.0125, 0.025, 0.05, 0.075, 0.1, 0.15, 0.2, 0.25, 0.3, 0.4, 0.5)
"""Dyno velocities [m/s] of docs/jobs.md (to 0.5 m/s: a supplier's dyno programme)."""

CSV_COLUMNS = ("axle", "velocity_m_s", "compression_min_N", "compression_max_N", "rebound_min_N",
               "rebound_max_N", "current_compression_N", "current_rebound_N")


@dataclass(frozen=True)
class AxleRevalving:
    """Target forces of one axle.

    Attributes
    ----------
    axle : str
    velocities : numpy.ndarray
        Dyno velocities [m/s], > 0.
    compression_min, compression_max, rebound_min, rebound_max : numpy.ndarray
        Force magnitudes at the window's ends [N].
    current_compression, current_rebound : numpy.ndarray
        Force magnitudes of the current damper [N].
    header : dict
        Motion ratio, C_crit [N s/m], damping ratios, knee [m/s], high-speed
        coefficient [N s/m], damper model.
    """

    axle: str
    velocities: np.ndarray
    compression_min: np.ndarray
    compression_max: np.ndarray
    rebound_min: np.ndarray
    rebound_max: np.ndarray
    current_compression: np.ndarray
    current_rebound: np.ndarray
    header: dict = field(default_factory=dict)

    def rows(self) -> list[dict]:
        return [
            {"axle": self.axle, "velocity_m_s": float(v), "compression_min_N": float(a), "compression_max_N": float(b),
             "rebound_min_N": float(c), "rebound_max_N": float(d), "current_compression_N": float(e),
             "current_rebound_N": float(f)}
            for v, a, b, c, d, e, f in zip(self.velocities, self.compression_min, self.compression_max,
                                           self.rebound_min, self.rebound_max, self.current_compression,
                                           self.current_rebound)
        ]


def axle_revalving(
    axle: str,
    window_damper: DamperSpec,
    intervals: Mapping[str, Interval],
    velocities: Sequence[float] = DEFAULT_VELOCITIES,
    current: DamperSpec | None = None,
    header: Mapping | None = None,
) -> AxleRevalving:
    """Target forces of one axle from its window.

    Parameters
    ----------
    axle : str
        ``front`` or ``rear``.
    window_damper : DamperSpec
        The searched damper law with its unsearched parameters; the window's
        parameters replace its fields at each corner.
    intervals : mapping
        Window intervals of the searched parameters (fields of ``window_damper``'s model).
    velocities : sequence of float
        Dyno velocities [m/s], each > 0.
    current : DamperSpec, optional
        The damper in the vehicle file (any law); default ``window_damper``.
    header : mapping, optional
        Extra header facts (motion ratio, C_crit, damping ratios, job name, spec hash).
    """
    current = window_damper if current is None else current
    v = np.asarray(velocities, dtype=float)
    if v.ndim != 1 or v.size == 0 or not np.all(v > 0):
        raise InputError(f"revalving.velocities = {list(velocities)}: must be a non-empty list of velocities > 0 m/s")
    unknown = [k for k in intervals if k not in type(window_damper).model_fields]
    if unknown:
        raise InputError(f"revalving: damper model {window_damper.model!r} has no parameter(s) {', '.join(unknown)}")
    comp, reb = [], []
    for corner in box_corners(intervals):
        spec = type(window_damper).model_validate({**window_damper.model_dump(), **corner})
        comp.append(damper_force(spec, v))
        reb.append(-damper_force(spec, -v))
    comp, reb = np.array(comp), np.array(reb)
    return AxleRevalving(
        axle=axle, velocities=v,
        compression_min=comp.min(0), compression_max=comp.max(0),
        rebound_min=reb.min(0), rebound_max=reb.max(0),
        current_compression=damper_force(current, v), current_rebound=-damper_force(current, -v),
        header={"damper_model": window_damper.model, "current_damper_model": current.model,
                "force_unit": "N at the damper shaft", "velocity_unit": "m/s at the damper shaft",
                **dict(header or {})},
    )


@dataclass(frozen=True)
class RevalvingSpec:
    """The revalving specification of a job: header facts and each axle's targets."""

    header: dict
    axles: tuple[AxleRevalving, ...]

    def to_frame(self) -> pd.DataFrame:
        return pd.DataFrame([r for a in self.axles for r in a.rows()], columns=list(CSV_COLUMNS))

    def to_csv(self) -> str:
        buf = io.StringIO()
        df = self.to_frame()
        forces = [c for c in df.columns if c.endswith("_N")]
        df[forces] = df[forces].round(1)
        df.to_csv(buf, index=False)
        return buf.getvalue()

    def to_dict(self) -> dict:
        return {"header": self.header,
                "axles": {a.axle: {"header": a.header, "rows": a.rows()} for a in self.axles}}

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), indent=2)

    def to_markdown(self, plot_name: str | None = None) -> str:
        h = self.header
        lines = [f"# Revalving specification: {h.get('vehicle', '')}", ""]
        for k in ("job", "spec_hash", "vehicle", "version"):
            if k in h:
                lines.append(f"- **{k}**: {h[k]}")
        lines.append("- forces at the damper shaft [N], positive magnitudes; velocities at the damper shaft [m/s]")
        for a in self.axles:
            lines += ["", f"## {a.axle} axle", ""]
            for k, val in a.header.items():
                lines.append(f"- **{k}**: {val}")
            lines += ["", "| velocity [m/s] | compression min [N] | compression max [N] | rebound min [N] | "
                          "rebound max [N] | current compression [N] | current rebound [N] |",
                      "| ---: | ---: | ---: | ---: | ---: | ---: | ---: |"]
            for r in a.rows():
                lines.append(f"| {r['velocity_m_s']:.4g} | {r['compression_min_N']:.0f} | {r['compression_max_N']:.0f} | "
                             f"{r['rebound_min_N']:.0f} | {r['rebound_max_N']:.0f} | {r['current_compression_N']:.0f} | "
                             f"{r['current_rebound_N']:.0f} |")
        if plot_name:
            lines += ["", f"![force-velocity curves]({plot_name})"]
        return "\n".join(lines) + "\n"


def revalving_from_dict(doc: dict) -> RevalvingSpec:
    """Rebuild a :class:`RevalvingSpec` from its :meth:`RevalvingSpec.to_dict` form (as stored in a result)."""
    try:
        axles = []
        for axle, a in doc["axles"].items():
            rows = a["rows"]
            col = lambda k: np.array([r[k] for r in rows], float)  # noqa: E731
            axles.append(AxleRevalving(axle, col("velocity_m_s"), col("compression_min_N"), col("compression_max_N"),
                                       col("rebound_min_N"), col("rebound_max_N"), col("current_compression_N"),
                                       col("current_rebound_N"), dict(a.get("header", {}))))
        return RevalvingSpec(dict(doc.get("header", {})), tuple(axles))
    except (KeyError, TypeError, ValueError) as exc:
        raise InputError(f"revalving: malformed revalving document ({exc})") from None


# ---------------------------------------------------------------------------
# header facts stored in result.json, and the supplier sheet built from result.json
# ---------------------------------------------------------------------------

def revalving_header(spring_rate: float, sprung_mass: float, motion_ratio: float, recommended: DamperSpec,
                     current: DamperSpec, damping_ratio: Mapping | None = None, click_maps=None) -> dict:
    """The facts of one axle's revalving header as stored in ``result.json``.

    Parameters
    ----------
    spring_rate : float
        At the damper [N/m].
    sprung_mass : float
        Corner sprung mass [kg].
    motion_ratio : float
        Wheel travel / damper travel [-].
    recommended : DamperSpec
        The recommended damper (searched law, unsearched parameters from the vehicle).
    current : DamperSpec
        The vehicle file's damper.
    damping_ratio : mapping, optional
        The window's physical damping ratios (``name -> [low, high]``).
    click_maps : sequence of ClickMap, optional
        The axle's adjuster click maps (vehicle file ``<axle>.click_maps``).

    Returns
    -------
    dict
        ``critical_damping_N_s_m`` is the physical critical damping at the damper
        (``2 MR sqrt(k m_s)``), ``damping_ratio`` physical, the URE05e study's
        ``2 sqrt(k m_s)`` beside them labelled; ``knee_m_s`` and
        ``high_speed_coefficient_N_s_m`` those of ``recommended`` (the damper the
        table evaluates), and both dampers in full.
    """
    rec = recommended.model_dump()
    return {"motion_ratio": float(motion_ratio),
            "critical_damping_N_s_m": round(float(critical_damping_physical(spring_rate, sprung_mass, motion_ratio)), 1),
            "critical_damping_ure05e_at_damper_N_s_m": round(float(critical_damping(spring_rate, sprung_mass)), 1),
            "damping_ratio_convention": CONVENTIONS[PHYSICAL],
            "damping_ratio": None if damping_ratio is None else {k: [float(v[0]), float(v[1])]
                                                                 for k, v in damping_ratio.items()},
            "knee_m_s": rec.get("knee", rec.get("knee_compression")),
            "high_speed_coefficient_N_s_m": rec.get("c_high", rec.get("high_speed_compression")),
            "spring_rate_N_m": float(spring_rate), "corner_sprung_mass_kg": float(sprung_mass),
            "recommended_damper": rec, "current_damper": current.model_dump(),
            **({"click_maps": {m.adjuster: m.model_dump() for m in click_maps}} if click_maps else {})}


#: What the sheet says when a parameter's window has no width.
POINT_NOTE = ("point recommendation, tolerance from the intervals: the window has no width here, so the "
              "tolerance band is the set every objective scenario keeps within its tolerance of its own optimum")

_LBF = 0.45359237 * 9.80665   # N per lbf (exact)
_IN = 0.0254                  # m per inch (exact)

#: Columns of the sheet's table (CSV order). Forces are positive magnitudes at the damper shaft.
SHEET_COLUMNS = (
    "axle", "velocity_m_s", "velocity_in_s",
    "compression_N", "compression_min_N", "compression_max_N",
    "rebound_N", "rebound_min_N", "rebound_max_N",
    "current_compression_N", "current_rebound_N",
    "compression_lbf", "compression_min_lbf", "compression_max_lbf",
    "rebound_lbf", "rebound_min_lbf", "rebound_max_lbf",
    "current_compression_lbf", "current_rebound_lbf",
)
_FORCES = ("compression", "compression_min", "compression_max", "rebound", "rebound_min", "rebound_max",
           "current_compression", "current_rebound")


def _width_zero(lo: float, hi: float) -> bool:
    return abs(hi - lo) <= 1e-9 * max(abs(lo), abs(hi), 1e-12)


@dataclass(frozen=True)
class SheetAxle:
    """One axle of the supplier sheet.

    Attributes
    ----------
    axle : str
    header : dict
        Damper model, motion ratio, critical damping (physical and URE05e), each searched
        parameter's recommendation and tolerance band with its source, the coefficient
        ranges and their physical damping ratios (and the URE05e at-the-damper ones).
    rows : list of dict
        One per velocity, keys :data:`SHEET_COLUMNS` (rounded: forces 0.1 N / 0.01 lbf,
        velocities 0.1 mm/s and 0.001 in/s), every format prints these numbers.
    """

    axle: str
    header: dict
    rows: list


def _coefficients(spec: DamperSpec) -> dict:
    from damperopt.models.dampers import to_four_way
    try:
        fw = to_four_way(spec)
    except InputError:   # a table: no four-way form
        return {}
    return {k: float(getattr(fw, k)) for k in
            ("low_speed_compression", "low_speed_rebound", "high_speed_compression", "high_speed_rebound")}


def _sheet_axle(axle: str, doc: dict, velocities: np.ndarray) -> SheetAxle:
    rev = doc["revalving"]["axles"][axle]["header"]
    if "recommended_damper" not in rev:
        raise InputError(f"revalving.axles.{axle}.header: no recommended_damper (a result written before "
                         "damperopt 0.4); rerun the job to build a revalving sheet", field="revalving")
    rec = parse_damper(rev["recommended_damper"], f"revalving.axles.{axle}.header.recommended_damper")
    cur = parse_damper(rev["current_damper"], f"revalving.axles.{axle}.header.current_damper")
    window = doc["windows"][axle]
    optimum = doc["optimum"][axle]
    bands, sources = {}, {}
    for p, value in optimum.items():
        lo, hi = (float(x) for x in window[p])
        if not _width_zero(lo, hi):
            bands[p], sources[p] = (lo, hi), "window"
            continue
        ivs = [s["intervals"][axle][p] for s in doc.get("scenarios", [])
               if axle in s.get("intervals", {}) and p in s["intervals"][axle]]
        if not ivs:
            bands[p], sources[p] = (lo, hi), "window (no scenario intervals)"
            continue
        ilo, ihi = max(float(i[0]) for i in ivs), min(float(i[1]) for i in ivs)
        if ilo <= ihi:
            src = "scenario intervals (intersection)"
        else:
            ilo, ihi = min(float(i[0]) for i in ivs), max(float(i[1]) for i in ivs)
            src = "scenario intervals (hull: they do not overlap)"
        bands[p], sources[p] = (min(ilo, float(value)), max(ihi, float(value))), src
    point = all(s != "window" for s in sources.values())
    corners = [type(rec).model_validate({**rec.model_dump(), **c}) for c in box_corners(bands)]
    v = velocities
    comp = np.array([damper_force(c, v) for c in corners])
    reb = np.array([-damper_force(c, -v) for c in corners])
    values = {"compression": damper_force(rec, v), "compression_min": comp.min(0), "compression_max": comp.max(0),
              "rebound": -damper_force(rec, -v), "rebound_min": reb.min(0), "rebound_max": reb.max(0),
              "current_compression": damper_force(cur, v), "current_rebound": -damper_force(cur, -v)}
    rows = []
    for i, vi in enumerate(v):
        r: dict = {"axle": axle, "velocity_m_s": round(float(vi), 4), "velocity_in_s": round(float(vi) / _IN, 3)}
        for k in _FORCES:
            r[f"{k}_N"] = round(float(values[k][i]), 1)
        for k in _FORCES:
            r[f"{k}_lbf"] = round(float(values[k][i]) / _LBF, 2)
        rows.append(r)
    cc, cs, mr = rev["critical_damping_N_s_m"], rev["critical_damping_ure05e_at_damper_N_s_m"], rev["motion_ratio"]
    rec_coeff = _coefficients(rec)
    corner_coeffs = [_coefficients(c) for c in corners]
    coeffs = {k: {"recommended": round(rec_coeff[k], 1),
                  "min": round(min(c[k] for c in corner_coeffs), 1), "max": round(max(c[k] for c in corner_coeffs), 1)}
              for k in rec_coeff}
    ratios = {k: {q: round(c[q] / cc, 4) for q in c} for k, c in coeffs.items()}
    ratios_s = {k: {q: round(c[q] / cs, 4) for q in c} for k, c in coeffs.items()}
    clicks = {}
    for adjuster, cmap in (rev.get("click_maps") or {}).items():
        q = ADJUSTER_QUANTITY[adjuster]
        if q in bands:
            band, win, target = bands[q], tuple(float(x) for x in window[q]), float(optimum[q])
        elif q in coeffs:
            band = (coeffs[q]["min"], coeffs[q]["max"])
            win = tuple(float(x) for x in window.get(q, band))
            target = coeffs[q]["recommended"]
        elif isinstance(rec.model_dump().get(q), (int, float)):
            band = win = (float(rec.model_dump()[q]),) * 2
            target = band[0]
        else:
            continue
        clicks[adjuster] = {"sets": q, "tolerance": window_in_clicks(cmap, *band, recommended=target),
                            "window": window_in_clicks(cmap, *win, recommended=target)}
    header = {
        "damper_model": rec.model, "current_damper_model": cur.model, "motion_ratio": mr,
        "status": POINT_NOTE if point else "adjustment window",
        "parameters": {p: {"recommended": float(optimum[p]), "min": bands[p][0], "max": bands[p][1],
                           "window": [float(window[p][0]), float(window[p][1])], "tolerance_from": sources[p]}
                       for p in optimum},
        "fixed_parameters": {k: val for k, val in rec.model_dump().items() if k not in optimum and k != "model"},
        "critical_damping_N_s_m": cc, "critical_damping_ure05e_at_damper_N_s_m": cs,
        "damping_ratio_convention": CONVENTIONS[PHYSICAL],
        "coefficients_N_s_m": coeffs, "damping_ratio": ratios,
        "damping_ratio_ure05e_at_damper": ratios_s, "ure05e_convention": CONVENTIONS[AT_DAMPER],
        "current_damper": cur.model_dump(),
        **({"clicks": clicks} if clicks else {}),
    }
    return SheetAxle(axle, header, rows)


def _fmt(x) -> str:
    """A header value as text: numbers to 4 significant figures, lists and mappings spelled out."""
    if isinstance(x, bool) or x is None:
        return {True: "yes", False: "no", None: "-"}[x]
    if isinstance(x, float):
        return f"{x:.4g}"
    if isinstance(x, (list, tuple)):
        return ", ".join(_fmt(i) for i in x) if x else "-"
    if isinstance(x, dict):
        return "; ".join(f"{k} {_fmt(v)}" for k, v in x.items()) if x else "-"
    return str(x)


_PARAM_UNITS = {"c": "N s/m", "c_high": "N s/m", "knee": "m/s", "e_d": "-", "progressivity": "-",
                "low_speed_compression": "N s/m", "low_speed_rebound": "N s/m", "high_speed_compression": "N s/m",
                "high_speed_rebound": "N s/m", "knee_compression": "m/s", "knee_rebound": "m/s"}
_PARAM_KIND = {"N s/m": "damping", "m/s": "velocity"}


@dataclass(frozen=True)
class RevalvingSheet:
    """The revalving sheet a damper supplier works from, built from ``result.json``.

    Per axle: the recommended force at each dyno velocity with its tolerance band (the
    window, or where the window has no width the scenario intervals, see
    :data:`POINT_NOTE`), the current damper beside it, in N and lbf at m/s and in/s;
    the header states every parameter's recommendation and band with its source, the
    damping-ratio convention and the critical damping. ``units`` picks the unit
    system of the header's coefficients and of the Markdown/PDF tables' first columns
    (the table always carries N, lbf, m/s and in/s).
    """

    header: dict
    axles: tuple[SheetAxle, ...]
    units: str = "si"

    def to_dict(self) -> dict:
        return {"header": self.header, "axles": {a.axle: {"header": a.header, "rows": a.rows} for a in self.axles}}

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), indent=2) + "\n"

    def to_frame(self) -> pd.DataFrame:
        return pd.DataFrame([r for a in self.axles for r in a.rows], columns=list(SHEET_COLUMNS))

    def _header_lines(self) -> list[str]:
        h = self.header
        return [f"job {h['job']}, vehicle {h['vehicle']}, damperopt {h['version']}, spec hash {h['spec_hash']}",
                "forces at the damper shaft, positive magnitudes, compression and rebound; velocities at the damper "
                "shaft; min/max: the tolerance band",
                f"damping ratios: {CONVENTIONS[PHYSICAL]}"]

    def to_csv(self) -> str:
        """The table alone, one row per axle and velocity (a plain CSV any spreadsheet or dyno
        tool reads; the header facts are in the JSON, Markdown and PDF)."""
        buf = io.StringIO()
        self.to_frame().to_csv(buf, index=False, lineterminator="\n")
        return buf.getvalue()

    def _axle_facts(self, a: SheetAxle) -> list[tuple[str, str]]:
        from damperopt.units import output_units

        u = output_units(self.units)
        h = a.header
        facts = [("status", h["status"]), ("damper model", f"{h['damper_model']} (current: {h['current_damper_model']})"),
                 ("motion ratio", _fmt(h["motion_ratio"]))]
        for p, d in h["parameters"].items():
            unit = _PARAM_UNITS.get(p, "-")
            kind = _PARAM_KIND.get(unit)
            conv = (lambda x: u.value(x, kind)) if kind else (lambda x: x)  # noqa: E731
            label = u.label(kind) if kind else unit
            facts.append((f"{p} [{label}]", f"{_fmt(float(conv(d['recommended'])))} recommended; tolerance "
                          f"{_fmt(float(conv(d['min'])))} .. {_fmt(float(conv(d['max'])))} (from the "
                          f"{d['tolerance_from']}); window {_fmt(float(conv(d['window'][0])))} .. "
                          f"{_fmt(float(conv(d['window'][1])))}"))
        for k, val in h["fixed_parameters"].items():
            unit = _PARAM_UNITS.get(k) or {"friction": "N", "gas_force": "N", "friction_velocity": "m/s"}.get(k, "-")
            kind = _PARAM_KIND.get(unit) or ("force" if unit == "N" else None)
            if isinstance(val, (int, float)) and kind:
                facts.append((f"{k} [{u.label(kind)}] (not searched)", _fmt(float(u.value(val, kind)))))
            else:
                facts.append((f"{k} (not searched)", _fmt(val)))
        cl = u.label("damping")
        facts.append(("critical damping (physical, zeta = 1)",
                      f"{_fmt(float(u.value(h['critical_damping_N_s_m'], 'damping')))} {cl} at the damper"))
        facts.append(("URE05e at-the-damper C_crit 2 sqrt(k m_s)",
                      f"{_fmt(float(u.value(h['critical_damping_ure05e_at_damper_N_s_m'], 'damping')))} {cl}"))
        for k, c in h["coefficients_N_s_m"].items():
            z, zs = h["damping_ratio"][k], h["damping_ratio_ure05e_at_damper"][k]
            facts.append((f"{k.replace('_', ' ')} [{cl}]",
                          f"{_fmt(float(u.value(c['recommended'], 'damping')))} ({_fmt(float(u.value(c['min'], 'damping')))}"
                          f" .. {_fmt(float(u.value(c['max'], 'damping')))}); zeta physical {_fmt(z['recommended'])} "
                          f"({_fmt(z['min'])} .. {_fmt(z['max'])}); URE05e at-the-damper {_fmt(zs['recommended'])}"))
        for k, cl_ in h.get("clicks", {}).items():
            t, w = cl_["tolerance"], cl_["window"]
            facts.append((f"clicks, {k} adjuster (sets {cl_['sets']})",
                          f"tolerance band: {t['note']}; window: {w['note']}"))
        return facts

    def _table(self, a: SheetAxle, unit: str = "N") -> tuple[list[str], list[list[str]]]:
        """One table of an axle: the velocities, then the eight forces in ``unit`` (N or lbf)."""
        cols = ["v [m/s]", "v [in/s]"] + (["v [mm/s]"] if self.units == "metric-mm" else [])
        names = {"compression": "comp", "compression_min": "comp min", "compression_max": "comp max",
                 "rebound": "reb", "rebound_min": "reb min", "rebound_max": "reb max",
                 "current_compression": "current comp", "current_rebound": "current reb"}
        cols += [f"{names[k]} [{unit}]" for k in _FORCES]
        body = []
        for r in a.rows:
            line = [f"{r['velocity_m_s']:.4f}", f"{r['velocity_in_s']:.3f}"]
            if self.units == "metric-mm":
                line.append(f"{r['velocity_m_s'] * 1e3:.1f}")
            line += [f"{r[f'{k}_{unit}']:.{1 if unit == 'N' else 2}f}" for k in _FORCES]
            body.append(line)
        return cols, body

    def to_markdown(self, plot_name: str | None = None) -> str:
        h = self.header
        lines = [f"# Revalving sheet: {h['vehicle']}", ""] + [f"- {x}" for x in self._header_lines()]
        for a in self.axles:
            lines += ["", f"## {a.axle} axle", ""]
            lines += [f"- **{k}**: {v}" for k, v in self._axle_facts(a)]
            for unit in (("N", "lbf") if self.units != "imperial" else ("lbf", "N")):
                cols, body = self._table(a, unit)
                lines += ["", f"Forces in {unit} (comp/reb: recommended; min/max: the tolerance band; current: "
                              "the vehicle's damper):", "",
                          "| " + " | ".join(cols) + " |", "|" + " ---: |" * len(cols)]
                lines += ["| " + " | ".join(b) + " |" for b in body]
        if plot_name:
            lines += ["", f"![force-velocity curves]({plot_name})"]
        return "\n".join(lines) + "\n"

    def to_pdf(self, path) -> None:
        """A one-page PDF: the force–velocity plot of each axle (recommendation, tolerance band,
        current curve, physical zeta lines) and its table in N at m/s. The table's rows are
        also in the PDF's ``Subject`` (JSON, the numbers of the CSV), read back by
        :func:`read_pdf_rows`."""
        import matplotlib

        matplotlib.use("Agg")
        from matplotlib.backends.backend_pdf import PdfPages
        import matplotlib.pyplot as plt

        from damperopt.optimizer.plots.dampers import draw_sheet_axle

        n = len(self.axles)
        fig = plt.figure(figsize=(8.27, 11.69))   # A4 portrait
        fig.suptitle(f"Revalving sheet: {self.header['vehicle']} ({self.header['job']})", fontsize=11)
        fig.text(0.5, 0.95, "\n".join(self._header_lines()[1:]), ha="center", va="center", fontsize=5.5)
        for i, a in enumerate(self.axles):
            top = 0.93 - i * (0.9 / n)
            height = 0.9 / n
            ax = fig.add_axes((0.1, top - 0.42 * height, 0.85, 0.36 * height))
            draw_sheet_axle(ax, a)
            cols, body = self._table(a, "N")
            tab = fig.add_axes((0.03, top - height + 0.01, 0.94, 0.44 * height))
            tab.axis("off")
            t = tab.table(cellText=body, colLabels=cols,
                          loc="upper center", cellLoc="right")
            t.auto_set_font_size(False)
            t.set_fontsize(5.5)
            t.scale(1, 0.9)
            status = "point recommendation, tolerance from the intervals" if a.header["status"] == POINT_NOTE \
                else a.header["status"]
            params = "; ".join(f"{p} {_fmt(d['recommended'])} ({_fmt(d['min'])}..{_fmt(d['max'])}, "
                               f"{d['tolerance_from']})" for p, d in a.header["parameters"].items())
            clicks = "; ".join(f"clicks {k}: {c['tolerance']['note']}" for k, c in a.header.get("clicks", {}).items())
            tab.set_title(f"{a.axle}: {status}; forces [N]\n{params}" + (f"\n{clicks}" if clicks else ""),
                          fontsize=6)
        rows = [r for a in self.axles for r in a.rows]
        with PdfPages(path, metadata={"Title": f"Revalving sheet {self.header['job']}",
                                      "Subject": json.dumps({"rows": rows}, separators=(",", ":"))}) as pdf:
            pdf.savefig(fig)
        plt.close(fig)


def read_pdf_rows(path) -> list[dict]:
    """The table rows a :meth:`RevalvingSheet.to_pdf` file carries in its ``Subject`` (a small
    parser of the PDF Info dictionary's literal string: escapes ``\\\\``, ``\\(``, ``\\)``)."""
    import re

    data = open(path, "rb").read()
    m = re.search(rb"/Subject\s*\(", data)
    if m is None:
        raise InputError(f"{path}: no revalving table in the PDF's Subject")
    out, i, depth = bytearray(), m.end(), 1
    while True:
        ch = data[i:i + 1]
        if ch == b"\\":
            out += data[i + 1:i + 2]
            i += 2
            continue
        if ch == b"(":
            depth += 1
        elif ch == b")":
            depth -= 1
            if depth == 0:
                break
        out += ch
        i += 1
    return json.loads(out.decode("latin-1"))["rows"]


def revalving_sheet(doc: dict, units: str = "si", velocities: Sequence[float] | None = None) -> RevalvingSheet:
    """The supplier's revalving sheet of a result document (``result.json``).

    Parameters
    ----------
    doc : dict
        The result document.
    units : {"si", "metric-mm", "imperial"}
        Unit system of the header and of the Markdown/PDF tables' first columns.
    velocities : sequence of float, optional
        Dyno velocities [m/s]; default the result's revalving velocities, extended to
        0.5 m/s if they stop short of it.

    Raises
    ------
    InputError
        A document that is not a result, or one written before the sheet's facts were
        stored (no ``recommended_damper``).
    """
    from damperopt.units import output_units

    output_units(units)   # validates
    try:
        rev = doc["revalving"]
        axles = list(rev["axles"])
        if velocities is None:
            first = rev["axles"][axles[0]]["rows"]
            vs = sorted({float(r["velocity_m_s"]) for r in first})
            vs += [x for x in DEFAULT_VELOCITIES if x > (vs[-1] if vs else 0.0) and x >= 0.3]
            velocities = vs
        v = np.asarray(velocities, float)
        if v.ndim != 1 or v.size == 0 or not np.all(v > 0):
            raise InputError(f"velocities = {list(velocities)}: must be a non-empty list of velocities > 0 m/s")
        head = {k: rev["header"][k] for k in ("job", "spec_hash", "vehicle", "version")}
        head["damping_ratio_convention"] = CONVENTIONS[PHYSICAL]
        head["units"] = units
        return RevalvingSheet(head, tuple(_sheet_axle(a, doc, v) for a in axles), units)
    except (KeyError, TypeError, IndexError) as exc:
        raise InputError(f"result: not a damperopt result with a revalving section ({exc!r} missing)",
                         field="revalving") from None
