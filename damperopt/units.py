"""Quantities with units at the edges: text such as ``61 N/mm`` or ``Force (lbf)`` to SI.

Inside damperopt every number is SI. At the edges (vehicle, job, dyno and log files)
a user may write a quantity with its unit; this module turns it into the SI number of
the quantity's kind, through pint (a maintained units library), and refuses a unit of
the wrong kind with a message naming the field. A plain number is taken as SI, as it
always was.

The registry is built once per process on first use (building it costs ~0.5 s, so
nothing imports pint until a unit is actually read).
"""

from __future__ import annotations

import functools
import math
import re
from typing import TYPE_CHECKING, Any

from damperopt.errors import InputError

if TYPE_CHECKING:  # imported lazily at run time (building a registry costs ~0.5 s)
    import pint
    from pydantic import BeforeValidator

__all__ = ["SI_UNITS", "registry", "to_si", "unit_factor", "split_header", "quantity", "UNIT_SYSTEMS",
           "OutputUnits", "output_units"]

#: The SI unit of each kind of quantity damperopt reads, in pint's notation.
SI_UNITS: dict[str, str] = {
    "length": "m",
    "velocity": "m/s",
    "acceleration": "m/s**2",
    "force": "N",
    "mass": "kg",
    "time": "s",
    "stiffness": "N/m",
    "damping": "N*s/m",
    "angle": "rad",
    "angular_velocity": "rad/s",
    "frequency": "Hz",
    "dimensionless": "",
}


@functools.lru_cache(maxsize=1)
def registry() -> pint.UnitRegistry[Any]:
    """The process's pint registry (built on first use, then shared; it is read-only here)."""
    import pint

    ureg: pint.UnitRegistry[Any] = pint.UnitRegistry(autoconvert_offset_to_baseunit=True)
    # Spellings found in dyno and logger exports.
    ureg.define("kph = kilometer / hour")
    return ureg


def _normalise(text: str) -> str:
    t = text.strip().replace("·", "*").replace("²", "**2").replace("³", "**3")
    t = re.sub(r"(?<=[A-Za-z])\s+(?=[A-Za-z])", "*", t)  # "lbf s/in" -> "lbf*s/in"
    return t


def unit_factor(unit: str, kind: str, field: str) -> float:
    """The factor that turns a number in ``unit`` into SI for a quantity of ``kind``.

    Parameters
    ----------
    unit : str
        A unit in pint's notation (``mm/s``, ``lbf``, ``N/mm``, ``in``, ``g``).
    kind : str
        A key of :data:`SI_UNITS`.
    field : str
        The field or column being read, for the error message.

    Raises
    ------
    InputError
        An unknown unit, or one of another kind (``N`` for a velocity).
    """
    import pint

    ureg = registry()
    target = SI_UNITS[kind]
    try:
        q = ureg.Quantity(1.0, _normalise(unit)) if unit.strip() else ureg.Quantity(1.0)
        return float(q.to(target).magnitude) if target else float(q.to("dimensionless").magnitude)
    except pint.errors.DimensionalityError:
        raise InputError(f"{field}: unit {unit!r} is not a unit of {kind.replace('_', ' ')} "
                         f"(SI: {target or '1'})", field=field) from None
    except (pint.errors.UndefinedUnitError, pint.errors.DefinitionSyntaxError, AttributeError,
            TypeError, ValueError, AssertionError):
        raise InputError(f"{field}: unknown unit {unit!r} (expected a unit of {kind.replace('_', ' ')}, "
                         f"e.g. {target or '1'})", field=field) from None


def to_si(value: Any, kind: str, field: str) -> float:
    """``value`` as the SI number of a quantity of ``kind``.

    Parameters
    ----------
    value : float or str
        A number (taken as SI) or a text with a unit (``"61 N/mm"``, ``"50 mm/s"``,
        ``"17 lbf s/in"``).
    kind : str
        A key of :data:`SI_UNITS`.
    field : str
        Dotted path of the field, for the error message.

    Raises
    ------
    InputError
        Not a number, a non-finite number, an unknown unit or one of another kind.
    """
    if isinstance(value, bool):
        raise InputError(f"{field} = {value!r}: must be a number or a quantity with a unit", field=field)
    example = "61 N/mm" if kind == "stiffness" else f"1 {SI_UNITS[kind]}".strip()
    if isinstance(value, (int, float)):
        out = float(value)
    elif isinstance(value, str):
        m = re.fullmatch(r"\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*(.*?)\s*", value)
        if m is None:
            raise InputError(f"{field} = {value!r}: must be a number or a number with a unit "
                             f"such as '{example}'", field=field)
        number, unit = float(m.group(1)), m.group(2)
        if not unit:  # a quoted bare number is a typing slip, not a quantity
            raise InputError(f"{field} = {value!r}: a number in quotes; write it as a number (SI) or "
                             f"with its unit, such as '{example}'", field=field)
        out = number * unit_factor(unit, kind, field)
    else:
        raise InputError(f"{field} = {value!r}: must be a number or a quantity with a unit", field=field)
    if not math.isfinite(out):
        raise InputError(f"{field} = {value!r}: must be finite", field=field)
    return out


_HEADER_RE = re.compile(r"^\s*(?P<name>.*?)\s*(?:[\(\[](?P<unit>[^\)\]]*)[\)\]])\s*$")


def split_header(header: str) -> tuple[str, str | None]:
    """A column header's name and unit: ``"Velocity (in/s)"`` → ``("velocity", "in/s")``.

    Units may be in round or square brackets. Without brackets, the unit is ``None``
    (the caller decides from the name, e.g. ``velocity_m_s``).
    """
    m = _HEADER_RE.match(header)
    if m and m.group("unit") is not None:
        return m.group("name").strip().lower(), m.group("unit").strip()
    return header.strip().lower(), None


def quantity(kind: str) -> BeforeValidator:
    """A pydantic ``BeforeValidator`` that reads numbers (SI) or texts with a unit.

    Use as ``Annotated[float, quantity("stiffness"), Field(gt=0)]``: ``"61 N/mm"``
    becomes ``61000.0`` before the range check, a plain number passes as SI, a
    boolean or a quoted bare number is refused. The JSON Schema stays ``number``
    (the SI form); the unit form is an input convenience of the files.
    """
    from pydantic import BeforeValidator

    if kind not in SI_UNITS:
        raise KeyError(kind)

    def _convert(value: Any) -> Any:
        if isinstance(value, (str, bool)):
            try:
                return to_si(value, kind, "value")
            except InputError as exc:  # pydantic adds the field's path
                raise ValueError(re.sub(r"^value(?: = .*?)?: ", "", str(exc), count=1)) from None
        return value

    return BeforeValidator(_convert)


#: Exact definitions [SI per unit]: the international inch and pound (1959) and standard gravity.
_INCH = 0.0254
_LBF = 0.45359237 * 9.80665

#: Output unit systems (``--units``): kind -> (label, SI per unit). A value in SI divided by
#: the factor is the value in the label's unit (tested against pint).
UNIT_SYSTEMS: dict[str, dict[str, tuple[str, float]]] = {
    "si": {"force": ("N", 1.0), "velocity": ("m/s", 1.0), "damping": ("N s/m", 1.0),
           "stiffness": ("N/m", 1.0), "length": ("m", 1.0), "mass": ("kg", 1.0)},
    "metric-mm": {"force": ("N", 1.0), "velocity": ("mm/s", 1e-3), "damping": ("N s/mm", 1e3),
                  "stiffness": ("N/mm", 1e3), "length": ("mm", 1e-3), "mass": ("kg", 1.0)},
    "imperial": {"force": ("lbf", _LBF), "velocity": ("in/s", _INCH), "damping": ("lbf s/in", _LBF / _INCH),
                 "stiffness": ("lbf/in", _LBF / _INCH), "length": ("in", _INCH), "mass": ("lb", 0.45359237)},
}


class OutputUnits:
    """One output unit system: ``label(kind)`` and ``value(si, kind)``."""

    def __init__(self, system: str):
        if system not in UNIT_SYSTEMS:
            raise InputError(f"--units = {system!r}: must be one of {', '.join(UNIT_SYSTEMS)}", field="units")
        self.system = system
        self._table = UNIT_SYSTEMS[system]

    def label(self, kind: str) -> str:
        return self._table[kind][0]

    def value(self, si: Any, kind: str) -> Any:
        """The SI number (or array) in this system's unit of ``kind``."""
        return si / self._table[kind][1]


def output_units(system: str = "si") -> OutputUnits:
    """The output unit system named by ``--units`` (``si``, ``metric-mm``, ``imperial``)."""
    return OutputUnits(system)
