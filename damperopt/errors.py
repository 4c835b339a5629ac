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
