"""Units of logged channels and their conversion to SI.

An explicit table rather than a units library: the set of units a chassis logger
writes is small, every entry here is tested, and a unit not in the table is refused
by name instead of being guessed. Each unit belongs to one *quantity*; a channel that
damperopt uses must carry a unit of the quantity it expects (a damper position in
``mm/s`` is an error, not a silent mistake).

Conversion is ``si = value * factor`` (no unit here needs an offset).
Unit strings are matched after normalisation: surrounding whitespace and brackets
removed, case kept only where it matters (``G`` and ``g`` both mean standard
gravity; ``ms`` is milliseconds), the degree sign read as ``deg``, ``²`` as ``^2``,
``sec`` as ``s``.
"""

from __future__ import annotations

import numpy as np

from damperopt.errors import InputError

__all__ = ["G0", "UNITS", "QUANTITY_SI", "normalise_unit", "unit_info", "to_si"]

G0 = 9.80665
"""Standard gravity [m/s^2] (the ``g`` of accelerometer channels)."""

INCH = 0.0254
FOOT = 0.3048
MILE = 1609.344

#: normalised unit -> (quantity, factor to SI)
UNITS: dict[str, tuple[str, float]] = {
    # time
    "s": ("time", 1.0), "ms": ("time", 1e-3), "us": ("time", 1e-6), "min": ("time", 60.0),
    # length (damper position, distance)
    "m": ("length", 1.0), "mm": ("length", 1e-3), "cm": ("length", 1e-2), "um": ("length", 1e-6),
    "km": ("length", 1e3), "in": ("length", INCH), "inch": ("length", INCH), "ft": ("length", FOOT),
    # velocity (damper velocity, vehicle speed)
    "m/s": ("velocity", 1.0), "mm/s": ("velocity", 1e-3), "cm/s": ("velocity", 1e-2),
    "in/s": ("velocity", INCH), "ips": ("velocity", INCH), "ft/s": ("velocity", FOOT),
    "km/h": ("velocity", 1.0 / 3.6), "kph": ("velocity", 1.0 / 3.6), "kmh": ("velocity", 1.0 / 3.6),
    "mph": ("velocity", MILE / 3600.0),
    # acceleration
    "m/s^2": ("acceleration", 1.0), "g": ("acceleration", G0), "ft/s^2": ("acceleration", FOOT),
    # angle
    "rad": ("angle", 1.0), "deg": ("angle", np.pi / 180.0),
    # angular rate
    "rad/s": ("angular_rate", 1.0), "deg/s": ("angular_rate", np.pi / 180.0),
    # force (load cells, pushrod strain gauges)
    "n": ("force", 1.0), "kn": ("force", 1e3), "kgf": ("force", G0), "lbf": ("force", 4.4482216152605),
    # dimensionless
    "-": ("dimensionless", 1.0), "%": ("dimensionless", 0.01),
}

#: SI unit written for each quantity
QUANTITY_SI: dict[str, str] = {
    "time": "s", "length": "m", "velocity": "m/s", "acceleration": "m/s^2", "angle": "rad",
    "angular_rate": "rad/s", "force": "N", "dimensionless": "-",
}

_ALIASES = {
    "sec": "s", "secs": "s", "second": "s", "seconds": "s", "msec": "ms", "µs": "us",
    "µm": "um", "inches": "in", '"': "in", "mm/sec": "mm/s", "m/sec": "m/s", "in/sec": "in/s",
    "km/hr": "km/h", "kmph": "km/h", "m/s2": "m/s^2", "m/s/s": "m/s^2", "ft/s2": "ft/s^2",
    "deg/sec": "deg/s", "dps": "deg/s", "degree": "deg", "degrees": "deg", "rad/sec": "rad/s",
    "radians": "rad",
}


def normalise_unit(unit: str) -> str:
    """The table key for a unit as written in a log (``"°/s"`` -> ``deg/s``, ``"[mm]"`` -> ``mm``)."""
    u = str(unit).strip().strip("[]()").strip()
    u = u.replace("°", "deg").replace("º", "deg").replace("²", "^2").replace(" ", "")
    low = u.lower()
    if low in ("", "none"):
        return ""
    if low == "degs":
        low = "deg"
    low = _ALIASES.get(low, low)
    return low


def unit_info(unit: str, channel: str) -> tuple[str, float]:
    """(quantity, factor to SI) of ``unit``.

    Raises
    ------
    InputError
        A unit not in :data:`UNITS`, naming the channel and the known units.
    """
    key = normalise_unit(unit)
    if key not in UNITS:
        raise InputError(
            f"{channel}: unit {unit!r} is not known; known units: {', '.join(sorted(UNITS))}",
            field=channel,
        )
    return UNITS[key]


def to_si(values, unit: str, channel: str, quantity: str | None = None) -> np.ndarray:
    """Values converted to SI.

    Parameters
    ----------
    values : array_like
    unit : str
        As written in the log.
    channel : str
        Channel name, used in error messages.
    quantity : str, optional
        Expected quantity (``length``, ``velocity``...); a unit of another quantity is refused.

    Raises
    ------
    InputError
        Unknown unit, or a unit of the wrong quantity (both naming the channel).
    """
    q, factor = unit_info(unit, channel)
    if quantity is not None and q != quantity:
        raise InputError(
            f"{channel}: unit {unit!r} is a {q.replace('_', ' ')}; this channel needs a "
            f"{quantity.replace('_', ' ')} (e.g. {QUANTITY_SI[quantity]})",
            field=channel,
        )
    return np.asarray(values, dtype=float) * factor
