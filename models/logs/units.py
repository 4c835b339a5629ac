"""Units of logged channels, converted to SI through the core's :mod:`damperopt.units`.

Logger exports spell some units in their own way; :func:`normalise_unit` turns those
spellings into pint's before the one conversion of the project
(:func:`damperopt.units.unit_factor`) is applied:

- ``g`` / ``G`` in an accelerometer channel is standard gravity (9.80665 m/s^2), not
  the gram or the gauss;
- the degree sign (``°``, ``º``) is ``deg``; ``°/s``, ``dps`` are ``deg/s``;
- ``ips`` is ``in/s``, ``kmh`` and ``km/hr`` are ``km/h``, ``sec`` is ``s``;
- ``m/s2``, ``m/s/s`` and ``m/s²`` are ``m/s^2``.

Each damperopt channel expects one kind of quantity (:data:`channel_map.CHANNELS`):
a unit of another kind (a damper position in ``mm/s``) is refused, naming the channel,
and so is a unit pint does not know.
"""

from __future__ import annotations

import re

import numpy as np

from damperopt.units import SI_UNITS, unit_factor

__all__ = ["G0", "normalise_unit", "factor", "to_si", "SI_UNITS"]

G0 = 9.80665
"""Standard gravity [m/s^2]."""

_SPELLINGS = {
    "g": "standard_gravity", "G": "standard_gravity", "gs": "standard_gravity", "Gs": "standard_gravity",
    "ips": "in/s", "kmh": "km/h", "km/hr": "km/h", "kmph": "km/h", "dps": "deg/s", "m/s2": "m/s^2",
    "m/s/s": "m/s^2", "ft/s2": "ft/s^2", "secs": "s", "msec": "ms", "mm/sec": "mm/s", "in/sec": "in/s",
    "m/sec": "m/s", "deg/sec": "deg/s", "rad/sec": "rad/s", "degs": "deg", "µm": "um", "µs": "us",
}


def normalise_unit(unit: str) -> str:
    """A logger's unit spelling in pint's notation (``"[°/s]"`` -> ``deg/s``, ``"G"`` -> standard gravity)."""
    u = str(unit).strip()
    if len(u) >= 2 and u[0] + u[-1] in ("[]", "()"):
        u = u[1:-1].strip()
    u = u.replace("°", "deg").replace("º", "deg").replace("²", "^2")
    u = re.sub(r"\s+", "", u)
    if u.lower() in ("", "none", "-"):
        return ""
    return _SPELLINGS.get(u, _SPELLINGS.get(u.lower(), u))


def factor(unit: str, kind: str, channel: str) -> float:
    """The factor from ``unit`` to SI for a quantity of ``kind`` (InputError naming ``channel``)."""
    return unit_factor(normalise_unit(unit), kind, channel)


def to_si(values, unit: str, channel: str, kind: str) -> np.ndarray:
    """Values in ``unit`` as SI values of a quantity of ``kind``.

    Raises
    ------
    InputError
        An unknown unit or one of another kind, naming ``channel``.
    """
    return np.asarray(values, dtype=float) * factor(unit, kind, channel)
