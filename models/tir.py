"""Reader of TNO / MF-Tyre tyre property files (``.tir``), MF 5.2 and MF 6.1/6.2.

A property file is a text file of ``[SECTION]`` headers and ``KEY = value`` lines::

    [MODEL]
    FITTYP                   = 61                $Magic Formula version number
    TYRESIDE                 = 'Left'
    [LATERAL_COEFFICIENTS]
    PCY1                     = 1.53              $Shape factor Cfy for lateral forces

Rules applied here (those of the MF-Tyre/MF-Swift and Adams property-file format):

* Section names and keys are case-insensitive (stored upper case).
* ``$`` starts a comment anywhere on a line (outside quotes); a line starting with
  ``!`` is a comment (the header block), as is one starting with ``{`` (a table
  heading); blank lines are ignored.
* A value is a number (``1.5``, ``-2.4e0``, ``+0.31``, ``1.5D-3`` Fortran style) or a
  quoted string (``'Left'`` or ``"Left"``). Anything else is an error naming the line.
* Sections holding tables (``[SHAPE]``, and any section whose lines are not
  ``KEY = value``) are kept as raw rows.
* ``[UNITS]`` is honoured: the dimensional parameters (radius, width, nominal load,
  stiffnesses, pressures, ranges, speeds, masses; see :data:`DIMENSIONS`) are
  converted to SI. The Magic Formula coefficients themselves are dimensionless by
  definition of the format (shifts in radians) and are not converted.
* Unknown keys and sections are kept and reported in :attr:`TyreProperties.unknown`
  (not fatal) -- except an unknown key that is a near miss of a *required* key that
  is missing (a typo): that is an error naming the line, the key and the intended key.
* Required keys (:data:`REQUIRED`) missing are an error naming the section and key;
  a required section missing is an error naming the section (and the line where its
  keys were found under another section, if they were).
* ``FITTYP`` must be one of :data:`FITTYP_VERSIONS` (a file without it whose
  ``PROPERTY_FILE_FORMAT`` is one of :data:`PROPERTY_FILE_FORMATS`, e.g. ``'PAC2002'``,
  is read as that version, noted in :attr:`TyreProperties.notes`); a key defined twice in one
  section is an error naming both lines.

Every error is an :class:`~damperopt.errors.InputError` whose message starts with
``FILE:LINE:`` where a line exists.

References
----------
.. [1] H. B. Pacejka, *Tire and Vehicle Dynamics*, 3rd ed., Butterworth-Heinemann,
   2012, ch. 4 and appendix 3 (the MF-Tyre parameter names).
.. [2] TNO Automotive, *MF-Tyre/MF-Swift 6.1 Equation Manual*, 2010 (section and
   key names of the property file).
"""

from __future__ import annotations

import difflib
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Mapping

from damperopt.errors import InputError

__all__ = ["TyreProperties", "read_tir", "parse_tir", "FITTYP_VERSIONS", "PROPERTY_FILE_FORMATS", "KNOWN_KEYS", "REQUIRED",
           "DIMENSIONS", "SCALING_DEFAULT"]

#: FITTYP -> the Magic Formula version whose equations are used.
#: 5, 6 and 21 are the MF 5.x / PAC2002 family (MF 5.2 equations); 61 and 62 use the
#: MF 6.1 force equations (MF 6.2 changes moments, turn slip and rolling radius, not Fx/Fy).
FITTYP_VERSIONS: Mapping[int, str] = MappingProxyType({5: "5.2", 6: "5.2", 21: "5.2", 61: "6.1", 62: "6.2"})


def _n(prefix: str, count: int) -> tuple[str, ...]:
    return tuple(f"{prefix}{i}" for i in range(1, count + 1))


#: The keys of each section that this reader knows (MF 5.2 and MF 6.1/6.2 together).
KNOWN_KEYS: Mapping[str, frozenset[str]] = MappingProxyType({k: frozenset(v) for k, v in {
    "MDI_HEADER": ("FILE_TYPE", "FILE_VERSION", "FILE_FORMAT"),
    "UNITS": ("LENGTH", "FORCE", "ANGLE", "MASS", "TIME"),
    "MODEL": ("FITTYP", "TYRESIDE", "LONGVL", "VXLOW", "ROAD_INCREMENT", "ROAD_DIRECTION",
              "PROPERTY_FILE_FORMAT", "USE_MODE", "HMAX_LOCAL", "TIME_SWITCH_INTEG", "USER_SUB_ID",
              "N_TIRE_STATES", "FUNCTION_NAME", "MFSAFE1", "MFSAFE2", "MFSAFE3", "SWITCH_INTEG",
              "TYRE_SIDE"),
    "DIMENSION": ("UNLOADED_RADIUS", "WIDTH", "RIM_RADIUS", "RIM_WIDTH", "ASPECT_RATIO"),
    "OPERATING_CONDITIONS": ("INFLPRES", "NOMPRES"),
    "INERTIA": ("MASS", "IXX", "IYY", "BELT_MASS", "BELT_IXX", "BELT_IYY", "GRAVITY"),
    "VERTICAL": ("FNOMIN", "VERTICAL_STIFFNESS", "VERTICAL_DAMPING", "MC_CONTOUR_A", "MC_CONTOUR_B",
                 "BREFF", "DREFF", "FREFF", "Q_RE0", "Q_V1", "Q_V2", "Q_FZ1", "Q_FZ2", "Q_FZ3", "Q_FCX",
                 "Q_FCY", "Q_FCY2", "Q_CAM", "Q_CAM1", "Q_CAM2", "Q_CAM3", "Q_FYS1", "Q_FYS2", "Q_FYS3",
                 "PFZ1", "BOTTOM_OFFST", "BOTTOM_STIFF", "TIRE_MASS"),
    "STRUCTURAL": ("LONGITUDINAL_STIFFNESS", "LATERAL_STIFFNESS", "YAW_STIFFNESS", "FREQ_LONG",
                   "FREQ_LAT", "FREQ_YAW", "FREQ_WINDUP", "DAMP_LONG", "DAMP_LAT", "DAMP_YAW",
                   "DAMP_WINDUP", "DAMP_RESIDUAL", "DAMP_VLOW", "Q_BVX", "Q_BVT", "PCFX1", "PCFX2",
                   "PCFX3", "PCFY1", "PCFY2", "PCFY3", "PCMZ1"),
    "CONTACT_PATCH": ("Q_RA1", "Q_RA2", "Q_RB1", "Q_RB2", "ELLIPS_SHIFT", "ELLIPS_LENGTH",
                      "ELLIPS_HEIGHT", "ELLIPS_ORDER", "ELLIPS_MAX_STEP", "ELLIPS_NWIDTH",
                      "ELLIPS_NLENGTH", "ENV_C1", "ENV_C2", "Q_A1", "Q_A2"),
    "INFLATION_PRESSURE_RANGE": ("PRESMIN", "PRESMAX"),
    "VERTICAL_FORCE_RANGE": ("FZMIN", "FZMAX"),
    "LONG_SLIP_RANGE": ("KPUMIN", "KPUMAX"),
    "SLIP_ANGLE_RANGE": ("ALPMIN", "ALPMAX"),
    "INCLINATION_ANGLE_RANGE": ("CAMMIN", "CAMMAX"),
    "SCALING_COEFFICIENTS": ("LFZO", "LCX", "LMUX", "LEX", "LKX", "LHX", "LVX", "LCY", "LMUY", "LEY",
                             "LKY", "LKYC", "LKZC", "LHY", "LVY", "LTR", "LRES", "LXAL", "LYKA",
                             "LVYKA", "LS", "LMX", "LVMX", "LMY", "LMP", "LGAX", "LGAY", "LGAZ",
                             "LSGKP", "LSGAL", "LGYR", "LMUV", "LCZ"),
    "LONGITUDINAL_COEFFICIENTS": ("PCX1",) + _n("PDX", 3) + _n("PEX", 4) + _n("PKX", 3) + _n("PHX", 2)
                                 + _n("PVX", 2) + _n("PPX", 4) + _n("RBX", 3) + ("RCX1",) + _n("REX", 2)
                                 + ("RHX1",) + _n("PTX", 3),
    "OVERTURNING_COEFFICIENTS": _n("QSX", 14) + ("PPMX1",),
    "LATERAL_COEFFICIENTS": ("PCY1",) + _n("PDY", 3) + _n("PEY", 5) + _n("PKY", 7) + _n("PHY", 3)
                            + _n("PVY", 4) + _n("PPY", 5) + _n("RBY", 4) + ("RCY1",) + _n("REY", 2)
                            + _n("RHY", 2) + _n("RVY", 6) + _n("PTY", 2),
    "ROLLING_COEFFICIENTS": _n("QSY", 8),
    "ALIGNING_COEFFICIENTS": _n("QBZ", 10) + ("QCZ1",) + _n("QDZ", 11) + _n("QEZ", 5) + _n("QHZ", 4)
                             + _n("PPZ", 2) + _n("SSZ", 4) + ("QTZ1", "MBELT"),
    "TURNSLIP_COEFFICIENTS": _n("PDXP", 3) + ("PKYP1",) + _n("PDYP", 4) + _n("PHYP", 4) + _n("PECP", 2)
                             + ("QDTP1",) + _n("QCRP", 2) + ("QBRP1",) + _n("QDRP", 2),
}.items()})

#: PROPERTY_FILE_FORMAT values that stand for a FITTYP when a file gives none (PAC2002
#: files written by Adams often omit FITTYP).
PROPERTY_FILE_FORMATS: Mapping[str, int] = MappingProxyType({"PAC2002": 6, "MF_52": 6, "MF52": 6,
                                                             "MF_61": 61, "MF61": 61, "MF_62": 62, "MF62": 62})

#: Sections whose content is a table, kept as raw rows.
TABLE_SECTIONS = frozenset({"SHAPE", "DEFLECTION_LOAD_CURVE", "LOADED_RADIUS_CURVE", "BOTTOMING_CURVE"})

#: Keys without which the force equations cannot be evaluated, by section.
REQUIRED: Mapping[str, tuple[str, ...]] = MappingProxyType({
    "MODEL": ("FITTYP",),
    "DIMENSION": ("UNLOADED_RADIUS",),
    "VERTICAL": ("FNOMIN",),
    "LONGITUDINAL_COEFFICIENTS": ("PCX1", "PDX1", "PKX1"),
    "LATERAL_COEFFICIENTS": ("PCY1", "PDY1", "PKY1", "PKY2"),
})

#: Scaling factors default to 1 when absent (all other coefficients default to 0).
SCALING_DEFAULT = 1.0

#: Dimension of each dimensional key as exponents of the [UNITS] base units
#: (length, force, angle, mass, time); every key not listed is dimensionless.
DIMENSIONS: Mapping[str, tuple[int, int, int, int, int]] = MappingProxyType({
    **{k: (1, 0, 0, 0, 0) for k in ("UNLOADED_RADIUS", "WIDTH", "RIM_RADIUS", "RIM_WIDTH", "BOTTOM_OFFST",
                                    "ROAD_INCREMENT", "ELLIPS_SHIFT", "ELLIPS_LENGTH", "ELLIPS_HEIGHT",
                                    "MC_CONTOUR_A", "MC_CONTOUR_B")},
    **{k: (0, 1, 0, 0, 0) for k in ("FNOMIN", "FZMIN", "FZMAX")},
    **{k: (-1, 1, 0, 0, 0) for k in ("VERTICAL_STIFFNESS", "LONGITUDINAL_STIFFNESS", "LATERAL_STIFFNESS",
                                     "BOTTOM_STIFF")},
    "VERTICAL_DAMPING": (-1, 1, 0, 0, 1),
    "YAW_STIFFNESS": (1, 1, -1, 0, 0),
    **{k: (-2, 1, 0, 0, 0) for k in ("INFLPRES", "NOMPRES", "PRESMIN", "PRESMAX")},
    **{k: (0, 0, 1, 0, 0) for k in ("ALPMIN", "ALPMAX", "CAMMIN", "CAMMAX")},
    **{k: (1, 0, 0, 0, -1) for k in ("LONGVL", "VXLOW")},
    **{k: (0, 0, 0, 1, 0) for k in ("MASS", "BELT_MASS", "TIRE_MASS")},
    **{k: (2, 0, 0, 1, 0) for k in ("IXX", "IYY", "BELT_IXX", "BELT_IYY")},
    "GRAVITY": (1, 0, 0, 0, -2),
    **{k: (0, 0, 0, 0, -1) for k in ("FREQ_LONG", "FREQ_LAT", "FREQ_YAW", "FREQ_WINDUP")},
})

_BASE = ("LENGTH", "FORCE", "ANGLE", "MASS", "TIME")
_KIND = {"LENGTH": "length", "FORCE": "force", "ANGLE": "angle", "MASS": "mass", "TIME": "time"}
_SI_SPELLINGS = {
    "LENGTH": {"meter", "meters", "metre", "metres", "m"},
    "FORCE": {"newton", "newtons", "n"},
    "ANGLE": {"radian", "radians", "rad"},
    "MASS": {"kg", "kilogram", "kilograms"},
    "TIME": {"second", "seconds", "s", "sec"},
}

_SECTION = re.compile(r"^\[\s*([A-Za-z0-9_]+)\s*\]\s*$")
_KEYVAL = re.compile(r"^([A-Za-z][A-Za-z0-9_]*)\s*=\s*(.*?)\s*$")
_NUMBER = re.compile(r"^[+-]?(\d+\.?\d*|\.\d+)([eEdD][+-]?\d+)?$")


@dataclass(frozen=True)
class TyreProperties:
    """A validated tyre property file, values in SI.

    Attributes
    ----------
    source : str
        File name (or ``"<text>"``), used in messages.
    fittyp : int
        ``FITTYP`` of the file.
    version : str
        ``"5.2"``, ``"6.1"`` or ``"6.2"`` (see :data:`FITTYP_VERSIONS`).
    sections : Mapping[str, Mapping[str, float | str]]
        Every ``KEY = value`` by section (upper case), numbers converted to SI.
    tables : Mapping[str, tuple[str, ...]]
        Raw rows of table sections (``SHAPE``).
    lines : Mapping[tuple[str, str], int]
        Line number of each ``(section, key)``.
    unknown : tuple[str, ...]
        ``"line N: [SECTION] KEY"`` for each key or section this reader does not know
        (kept in :attr:`sections`, not used by the equations).
    unit_factors : Mapping[str, float]
        SI factor of each ``[UNITS]`` base unit (1.0 for SI files).
    notes : tuple[str, ...]
        What the reader assumed (a FITTYP taken from PROPERTY_FILE_FORMAT).
    """

    source: str
    fittyp: int
    version: str
    sections: Mapping[str, Mapping[str, float | str]]
    tables: Mapping[str, tuple[str, ...]] = field(default_factory=lambda: MappingProxyType({}))
    lines: Mapping[tuple[str, str], int] = field(default_factory=lambda: MappingProxyType({}))
    unknown: tuple[str, ...] = ()
    unit_factors: Mapping[str, float] = field(default_factory=lambda: MappingProxyType({}))
    notes: tuple[str, ...] = ()

    def get(self, section: str, key: str, default: float | None = None):
        """The value of ``[section] key`` (case-insensitive), or ``default``."""
        return self.sections.get(section.upper(), {}).get(key.upper(), default)

    def number(self, section: str, key: str, default: float | None = None) -> float | None:
        """A numeric value (``default`` when absent)."""
        v = self.get(section, key, default)
        return None if v is None else float(v)

    @property
    def nominal_load(self) -> float:
        """FNOMIN, the nominal (rated) load Fz0 [N] (before the LFZO scaling)."""
        return float(self.sections["VERTICAL"]["FNOMIN"])

    @property
    def unloaded_radius(self) -> float:
        """UNLOADED_RADIUS, R0 [m]."""
        return float(self.sections["DIMENSION"]["UNLOADED_RADIUS"])

    @property
    def vertical_stiffness(self) -> float | None:
        """VERTICAL_STIFFNESS [N/m], or None when the file does not give it."""
        return self.number("VERTICAL", "VERTICAL_STIFFNESS")

    @property
    def vertical_damping(self) -> float | None:
        """VERTICAL_DAMPING [N s/m], or None."""
        return self.number("VERTICAL", "VERTICAL_DAMPING")

    @property
    def tyre_side(self) -> str:
        """TYRESIDE (``'Left'`` when absent)."""
        return str(self.get("MODEL", "TYRESIDE", "Left"))

    def coefficients(self) -> dict[str, float]:
        """Every numeric coefficient the force equations may use, with their defaults.

        Scaling factors default to 1, all other coefficients to 0; ``FNOMIN``,
        ``UNLOADED_RADIUS``, ``NOMPRES``/``INFLPRES`` (pressure; 0 = no pressure effect)
        and the structural stiffnesses are included.
        """
        out: dict[str, float] = {}
        for sec in ("SCALING_COEFFICIENTS",):
            for k in KNOWN_KEYS[sec]:
                out[k] = SCALING_DEFAULT
        for sec in ("LONGITUDINAL_COEFFICIENTS", "LATERAL_COEFFICIENTS", "OVERTURNING_COEFFICIENTS",
                    "ROLLING_COEFFICIENTS", "ALIGNING_COEFFICIENTS", "STRUCTURAL", "TURNSLIP_COEFFICIENTS"):
            for k in KNOWN_KEYS[sec]:
                out[k] = 0.0
        for sec in ("SCALING_COEFFICIENTS", "LONGITUDINAL_COEFFICIENTS", "LATERAL_COEFFICIENTS",
                    "OVERTURNING_COEFFICIENTS", "ROLLING_COEFFICIENTS", "ALIGNING_COEFFICIENTS",
                    "STRUCTURAL", "TURNSLIP_COEFFICIENTS"):
            for k, v in self.sections.get(sec, {}).items():
                if isinstance(v, float):
                    out[k] = v
        out["FNOMIN"] = self.nominal_load
        out["UNLOADED_RADIUS"] = self.unloaded_radius
        nom = self.number("OPERATING_CONDITIONS", "NOMPRES", None)
        if nom is None:
            nom = self.number("VERTICAL", "NOMPRES", 0.0)
        inf = self.number("OPERATING_CONDITIONS", "INFLPRES", None)
        out["NOMPRES"] = nom
        out["INFLPRES"] = nom if inf is None else inf
        out["VERTICAL_STIFFNESS"] = self.number("VERTICAL", "VERTICAL_STIFFNESS", 0.0)
        return out


def _strip_comment(text: str) -> str:
    """Remove a ``$`` comment outside quotes."""
    quote = None
    for i, ch in enumerate(text):
        if quote:
            if ch == quote:
                quote = None
        elif ch in "'\"":
            quote = ch
        elif ch == "$":
            return text[:i]
    return text


def _value(raw: str, where: str, section: str, key: str):
    raw = raw.strip()
    if len(raw) >= 2 and raw[0] == raw[-1] and raw[0] in "'\"":
        return raw[1:-1].strip()
    if _NUMBER.match(raw):
        v = float(raw.replace("d", "e").replace("D", "e"))
        if math.isfinite(v):
            return v
    shown = raw if raw else "(empty)"
    raise InputError(f"{where}: [{section}] {key} = {shown}: not a number (a value must be a number "
                     f"such as 1.5 or -2.4e-3, or a quoted string such as 'Left')", field=f"{section}.{key}")


def _units(sections, lines, source) -> dict[str, float]:
    factors = {}
    given = sections.get("UNITS", {})
    for base in _BASE:
        unit = given.get(base)
        if unit is None or (isinstance(unit, str) and unit.strip().lower() in _SI_SPELLINGS[base]):
            factors[base] = 1.0
            continue
        where = f"{source}:{lines.get(('UNITS', base), '?')}"
        if not isinstance(unit, str):
            raise InputError(f"{where}: [UNITS] {base} = {unit!r}: must be a quoted unit name such as 'meter'",
                             field=f"UNITS.{base}")
        from damperopt.units import unit_factor  # pint, loaded only for non-SI files
        try:
            factors[base] = unit_factor(unit.replace("_", " "), _KIND[base], f"UNITS.{base}")
        except InputError as exc:
            msg = str(exc).removeprefix(f"UNITS.{base}: ")
            raise InputError(f"{where}: [UNITS] {base} = '{unit}': {msg}", field=f"UNITS.{base}") from None
    return factors


def parse_tir(text: str, source: str = "<text>") -> TyreProperties:
    """Parse the text of a property file.

    Parameters
    ----------
    text : str
        The file's content.
    source : str, optional
        Name used in messages.

    Returns
    -------
    TyreProperties

    Raises
    ------
    InputError
        Naming the line, section and key: a non-numeric value, a wrong FITTYP, a
        required section or key missing, a typo of a required key, a key twice.
    """
    sections: dict[str, dict[str, float | str]] = {}
    tables: dict[str, list[str]] = {}
    lines: dict[tuple[str, str], int] = {}
    section_line: dict[str, int] = {}
    unknown: list[str] = []
    unknown_keys: list[tuple[int, str, str]] = []
    current = None
    for number, line in enumerate(text.splitlines(), start=1):
        stripped = line.strip()
        if not stripped or stripped.startswith("!") or stripped.startswith("$"):
            continue
        where = f"{source}:{number}"
        m = _SECTION.match(_strip_comment(stripped).strip())
        if m:
            current = m.group(1).upper()
            if current in section_line:
                raise InputError(f"{where}: section [{current}] appears twice (first at line "
                                 f"{section_line[current]})", field=current)
            section_line[current] = number
            sections.setdefault(current, {})
            if current not in KNOWN_KEYS and current not in TABLE_SECTIONS:
                unknown.append(f"line {number}: section [{current}]")
            continue
        body = _strip_comment(stripped).strip()
        if not body:
            continue
        if current is None:
            raise InputError(f"{where}: '{body}' before any [SECTION] header", field=None)
        kv = _KEYVAL.match(body)
        if current in TABLE_SECTIONS or (kv is None and current not in KNOWN_KEYS):
            tables.setdefault(current, []).append(body)
            continue
        if body.startswith("{"):
            tables.setdefault(current, []).append(body)
            continue
        if kv is None:
            raise InputError(f"{where}: [{current}] '{body}': expected KEY = value", field=current)
        key = kv.group(1).upper()
        value = _value(kv.group(2), where, current, key)
        if (current, key) in lines:
            raise InputError(f"{where}: [{current}] {key} defined twice (also at line "
                             f"{lines[(current, key)]})", field=f"{current}.{key}")
        sections[current][key] = value
        lines[(current, key)] = number
        if current in KNOWN_KEYS and key not in KNOWN_KEYS[current]:
            unknown_keys.append((number, current, key))

    # FITTYP first: it decides the meaning of everything else.
    if "MODEL" not in sections:
        raise InputError(f"{source}: section [MODEL] missing (it must give FITTYP, the Magic Formula "
                         f"version: one of {sorted(FITTYP_VERSIONS)})", field="MODEL")
    fit = sections["MODEL"].get("FITTYP")
    notes: list[str] = []
    fmt = sections["MODEL"].get("PROPERTY_FILE_FORMAT")
    if fit is None and isinstance(fmt, str) and fmt.upper().replace("-", "_") in PROPERTY_FILE_FORMATS:
        fit = float(PROPERTY_FILE_FORMATS[fmt.upper().replace("-", "_")])
        lines[("MODEL", "FITTYP")] = lines[("MODEL", "PROPERTY_FILE_FORMAT")]
        notes.append(f"line {lines[('MODEL', 'PROPERTY_FILE_FORMAT')]}: FITTYP absent; PROPERTY_FILE_FORMAT = "
                     f"'{fmt}' read as FITTYP {int(fit)} (MF {FITTYP_VERSIONS[int(fit)]})")
    if fit is None:
        raise InputError(f"{source}:{section_line['MODEL']}: [MODEL] FITTYP missing (the Magic Formula "
                         f"version: one of {sorted(FITTYP_VERSIONS)})", field="MODEL.FITTYP")
    where = f"{source}:{lines[('MODEL', 'FITTYP')]}"
    if not isinstance(fit, float) or fit != int(fit) or int(fit) not in FITTYP_VERSIONS:
        shown = fit if isinstance(fit, str) else (int(fit) if isinstance(fit, float) and fit == int(fit) else fit)
        raise InputError(f"{where}: [MODEL] FITTYP = {shown}: not a supported Magic Formula version; allowed "
                         f"5, 6, 21 (MF 5.2 / PAC2002) and 61, 62 (MF 6.1 / 6.2)", field="MODEL.FITTYP")
    fittyp = int(fit)

    # Required sections and keys; an unknown key that is a near miss of a missing required key is a typo.
    for sec, keys in REQUIRED.items():
        if sec not in sections:
            found = [(n, s, k) for (s, k), n in lines.items() if k in keys]
            hint = ""
            if found:
                n, s, k = min(found)
                hint = f"; its key {k} was found at line {n} under [{s}] (a missing or misspelt section header?)"
            raise InputError(f"{source}: section [{sec}] missing (required for keys {', '.join(keys)}){hint}",
                             field=sec)
        for key in keys:
            if key in sections[sec] or (sec, key) == ("MODEL", "FITTYP"):  # FITTYP checked above
                continue
            for n, s, k in unknown_keys:
                if s == sec and difflib.get_close_matches(k, [key], n=1, cutoff=0.75):
                    raise InputError(f"{source}:{n}: [{s}] {k} is not a key of [{s}]; did you mean {key} "
                                     f"(required, missing)?", field=f"{s}.{k}")
            raise InputError(f"{source}:{section_line[sec]}: [{sec}] {key} missing (required by the Magic "
                             f"Formula; the section starts at line {section_line[sec]})", field=f"{sec}.{key}")
        for key in keys:
            if (sec, key) != ("MODEL", "FITTYP") and not isinstance(sections[sec][key], float):
                raise InputError(f"{source}:{lines[(sec, key)]}: [{sec}] {key} = '{sections[sec][key]}': "
                                 f"must be a number", field=f"{sec}.{key}")

    for n, s, k in unknown_keys:
        close = difflib.get_close_matches(k, sorted(KNOWN_KEYS[s]), n=1, cutoff=0.75)
        unknown.append(f"line {n}: [{s}] {k}" + (f" (did you mean {close[0]}?)" if close else ""))

    factors = _units(sections, lines, source)
    for sec, values in sections.items():
        for key, v in list(values.items()):
            dims = DIMENSIONS.get(key)
            if dims and isinstance(v, float) and sec != "UNITS":
                f = 1.0
                for base, e in zip(_BASE, dims):
                    f *= factors[base] ** e
                values[key] = v * f

    for sec, key, lo in (("VERTICAL", "FNOMIN", 0.0), ("DIMENSION", "UNLOADED_RADIUS", 0.0)):
        v = sections[sec][key]
        if not v > lo:
            raise InputError(f"{source}:{lines[(sec, key)]}: [{sec}] {key} = {v!r}: must be > 0",
                             field=f"{sec}.{key}")

    frozen = MappingProxyType({s: MappingProxyType(dict(v)) for s, v in sections.items()})
    return TyreProperties(source=source, fittyp=fittyp, version=FITTYP_VERSIONS[fittyp], sections=frozen,
                          tables=MappingProxyType({s: tuple(r) for s, r in tables.items()}),
                          lines=MappingProxyType(dict(lines)), unknown=tuple(unknown),
                          unit_factors=MappingProxyType(factors), notes=tuple(notes))


def read_tir(path: str | Path) -> TyreProperties:
    """Read a ``.tir`` file (see :func:`parse_tir`).

    Raises
    ------
    InputError
        The file cannot be read, or its content is invalid (message ``FILE:LINE: ...``).
    """
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8", errors="replace")
    except OSError as exc:
        raise InputError(f"{p}: cannot read the tyre property file: {exc.strerror or exc}", field="file") from None
    return parse_tir(text, str(p))
