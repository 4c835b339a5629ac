"""The one error type for invalid input, shared by every layer.

It lives in ``roads`` because that is the lowest layer of the package stack
(roads -> models -> optimizer -> api), so every package can raise it without
importing anything above itself.

The CLI prints the message and exits with status 2; the API answers 422 with
the message as ``detail``. A message always names the field (by its dotted path),
the offending value and the allowed range, so a user can act on it without
reading code.
"""

from __future__ import annotations

from typing import Any


class InputError(ValueError):
    """Invalid input: a spec field out of range, an unknown key, a bad file.

    Parameters
    ----------
    message : str
        What is wrong, naming the field, the value and the allowed range.
    field : str, optional
        Dotted path of the offending field (``front.damper.e_d``).
    """

    def __init__(self, message: str, field: str | None = None):
        super().__init__(message)
        self.field = field


def require(condition: bool, field: str, value: Any, allowed: str) -> None:
    """Raise :class:`InputError` unless ``condition`` holds.

    Parameters
    ----------
    condition : bool
        The check; ``False`` raises.
    field : str
        Dotted path of the field being checked.
    value : Any
        The value given.
    allowed : str
        The allowed range, in words a user can act on (``"> 0"``).
    """
    if not condition:
        raise InputError(f"{field} = {value!r}: must be {allowed}", field=field)


class SimulationDiverged(InputError):
    """A time integration turned non-finite or unbounded.

    Raised by the one divergence check of the stepping core. Because a diverging
    run on a handling scenario usually means the car spun or slid (not a bad step),
    callers decide by this type, never by the text of a message.

    Parameters
    ----------
    message : str
        What diverged, when, with which step, and the one suggested step.
    time : float
        Simulated time [s] by which the state was found non-finite or unbounded.
    step : float
        The integration step used [s].
    suggested_step : float or None
        A step [s] that the model's stiffest mode allows, when known.
    """

    def __init__(self, message: str, time: float, step: float, suggested_step: float | None = None):
        super().__init__(message, field="step")
        self.time = float(time)
        self.step = float(step)
        self.suggested_step = None if suggested_step is None else float(suggested_step)
