"""Plausibility of a vehicle file: catch the unit slips a team makes, with the fix.

A schema check accepts ``spring_rate: 61`` (a rate in N/mm written as N/m): it is a
positive number. The car it describes has a static deflection of 45 m. This module
holds, per quantity, the range that any Formula Student to GT car has, and for a value
outside it names the likely unit slip ("61 N/m: did you mean 61 N/mm = 61000 N/m?").
A car that really is unusual lists the field in ``allow_implausible``.

The ranges are deliberately wide (about a decade beyond the FSAE values of the
URE05e and RT12e examples either side): they catch factor-1000 slips (mm/m, g/kg,
N/mm vs N/m) and the inverted motion ratio, never a legitimate design.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Iterator

import pydantic

from damperopt.errors import InputError

__all__ = ["PlausibleRange", "RANGES", "check_vehicle"]

_LBF = 0.45359237 * 9.80665  # [N] (exact)
_IN = 0.0254  # [m] (exact)
_LB = 0.45359237  # [kg] (exact)


@dataclass(frozen=True)
class PlausibleRange:
    """The range of one quantity [SI] and the unit slips to suggest outside it.

    Attributes
    ----------
    low, high : float
        Plausible range, SI.
    unit : str
        SI unit, for the message.
    slips : tuple of (float, str)
        ``(factor, unit)``: a value ``v`` that is really ``v unit`` is ``v * factor`` SI.
    """

    low: float
    high: float
    unit: str
    slips: tuple[tuple[float, str], ...] = ()


STIFFNESS = ((1e3, "N/mm"), (_LBF / _IN, "lbf/in"), (1e3 * 9.80665, "kgf/mm"))
MASS = ((1e-3, "g"), (_LB, "lb"))
LENGTH = ((1e-3, "mm"), (1e-2, "cm"), (_IN, "in"))
DAMPING = ((1e3, "N s/mm"), (_LBF / _IN, "lbf s/in"))
VELOCITY = ((1e-3, "mm/s"), (_IN, "in/s"))
FORCE = ((9.80665, "kgf"), (_LBF, "lbf"))

#: Plausible range per field name (the last part of its dotted path).
RANGES: dict[str, PlausibleRange] = {
    "sprung_mass": PlausibleRange(50.0, 3000.0, "kg", MASS),
    "corner_sprung_mass": PlausibleRange(10.0, 800.0, "kg", MASS),
    "unsprung_mass": PlausibleRange(2.0, 150.0, "kg", MASS),
    "spring_rate": PlausibleRange(5e3, 1e6, "N/m", STIFFNESS),
    "vertical_rate": PlausibleRange(3e4, 2e6, "N/m", STIFFNESS),
    "rate": PlausibleRange(5e3, 1e7, "N/m", STIFFNESS),  # bump stop
    "track": PlausibleRange(0.5, 2.5, "m", LENGTH),
    "wheelbase": PlausibleRange(1.0, 5.0, "m", LENGTH),
    "cg_height": PlausibleRange(0.05, 1.5, "m", LENGTH),
    "radius": PlausibleRange(0.1, 0.8, "m", LENGTH),
    "damper_stroke": PlausibleRange(0.01, 0.5, "m", LENGTH),
    "c": PlausibleRange(50.0, 1e5, "N s/m", DAMPING),
    "c_high": PlausibleRange(20.0, 1e5, "N s/m", DAMPING),
    "low_speed_compression": PlausibleRange(50.0, 1e5, "N s/m", DAMPING),
    "low_speed_rebound": PlausibleRange(50.0, 1e5, "N s/m", DAMPING),
    "high_speed_compression": PlausibleRange(20.0, 1e5, "N s/m", DAMPING),
    "high_speed_rebound": PlausibleRange(20.0, 1e5, "N s/m", DAMPING),
    "knee": PlausibleRange(0.002, 1.0, "m/s", VELOCITY),
    "knee_compression": PlausibleRange(0.002, 1.0, "m/s", VELOCITY),
    "knee_rebound": PlausibleRange(0.002, 1.0, "m/s", VELOCITY),
    "motion_ratio": PlausibleRange(0.3, 3.0, "-"),
}

#: Corner ride frequency sqrt(k_wheel / m_corner) / 2 pi [Hz] of any car of this kind
#: (Formula Student 2-5 Hz, high-downforce cars up to about 6 Hz). An inverted motion
#: ratio moves it by MR^2: caught for MR = 2 (URE05e: 2.35 -> 9.4 Hz), not for MR near 1,
#: where the slip is also harmless.
RIDE_FREQUENCY = (0.5, 8.0)

#: Damper fields where 0 is a meaningful setting (no low-speed range, no high-speed slope).
_ZERO_ALLOWED = {"knee", "knee_compression", "knee_rebound", "c_high", "high_speed_compression",
                 "high_speed_rebound", "c"}


def _fmt(x: float) -> str:
    return f"{x:.6g}"


def _problem(path: str, value: float, rng: PlausibleRange) -> str:
    hints = [f"did you mean {_fmt(value)} {unit} = {_fmt(value * f)} {rng.unit}?"
             for f, unit in rng.slips if rng.low <= value * f <= rng.high]
    hint = " " + " or ".join(hints) if hints else ""
    return (f"{path} = {_fmt(value)} {rng.unit}: implausible for a car of this kind (plausible "
            f"{_fmt(rng.low)}..{_fmt(rng.high)} {rng.unit}).{hint}")


def _fields(vehicle) -> Iterator[tuple[str, float]]:
    """(dotted path, value) of every numeric field of the vehicle that has a range."""
    def walk(node, prefix: str):
        for name in type(node).model_fields:
            value = getattr(node, name)
            path = f"{prefix}{name}"
            if isinstance(value, pydantic.BaseModel):
                yield from walk(value, path + ".")
            elif isinstance(value, (int, float)) and not isinstance(value, bool) and name in RANGES:
                yield path, float(value)
    yield from walk(vehicle, "")


def check_vehicle(vehicle, allow: frozenset[str] | set[str] = frozenset()) -> None:
    """Raise :class:`InputError` if any value of ``vehicle`` is implausible.

    Parameters
    ----------
    vehicle : damperopt.models.vehicle.Vehicle
    allow : set of str
        Dotted paths exempt from the check (the vehicle's ``allow_implausible``).

    Raises
    ------
    InputError
        One line per implausible field: the field, the value, the plausible range and
        the likely unit slip; the field of the first one as ``field``.
    """
    problems: list[tuple[str, str]] = []
    for path, value in _fields(vehicle):
        if path in allow or (value == 0.0 and path.rsplit(".", 1)[-1] in _ZERO_ALLOWED):
            continue
        rng = RANGES[path.rsplit(".", 1)[-1]]
        if not rng.low <= value <= rng.high:
            problems.append((path, _problem(path, value, rng)))
    problems.extend(_ride_frequency_problems(vehicle, allow, {p for p, _ in problems}))
    if problems:
        lines = "; ".join(msg for _, msg in problems)
        raise InputError(f"{lines} (list a field under allow_implausible to accept an unusual value)",
                         field=problems[0][0])


def _ride_frequency_problems(vehicle, allow, flagged: set[str]) -> list[tuple[str, str]]:
    """A corner ride frequency outside :data:`RIDE_FREQUENCY`, blamed on the motion ratio.

    With every input in range, the usual remaining slip is a motion ratio given as
    damper / wheel travel (the inverse of the convention): it moves the wheel rate by
    MR^4 and the frequency by MR^2.
    """
    from damperopt.models.vehicle import AXLES, corner_sprung_mass

    out = []
    for axle in AXLES:
        a = getattr(vehicle, axle)
        path = f"{axle}.motion_ratio"
        if a is None or (allow | flagged) & {path, f"{axle}.spring_rate", f"{axle}.corner_sprung_mass", "sprung_mass"}:
            continue
        try:
            m = corner_sprung_mass(vehicle, axle)
        except InputError:
            continue
        freq = math.sqrt(a.spring_rate / a.motion_ratio**2 / m) / (2 * math.pi)
        lo, hi = RIDE_FREQUENCY
        if lo <= freq <= hi:
            continue
        inv = 1.0 / a.motion_ratio
        f_inv = math.sqrt(a.spring_rate / inv**2 / m) / (2 * math.pi)
        hint = (f" Motion ratio is wheel travel / damper travel: did you give damper / wheel? "
                f"With {path} = {_fmt(inv)} the frequency is {f_inv:.3g} Hz." if lo <= f_inv <= hi else "")
        out.append((path, f"{path} = {_fmt(a.motion_ratio)}: the corner ride frequency "
                          f"sqrt(spring_rate / motion_ratio^2 / corner mass) / 2 pi = {freq:.3g} Hz is outside "
                          f"the {lo:g}..{hi:g} Hz of any car of this kind.{hint}"))
    return out
