"""Discrete road events superposed on a profile: steps, half-sine bumps, potholes, kerbs.

Each event acts on the left, the right or both wheel tracks. Heights are added to
the profile [m]; positions are distances along the road [m].
"""

from __future__ import annotations

from typing import Annotated, Iterable, Literal, Union

import numpy as np
from numpy.typing import ArrayLike
from pydantic import Field

from damperopt.spec import Spec

__all__ = ["StepEvent", "BumpEvent", "PotholeEvent", "KerbShape", "KerbEvent", "Event", "kerb_height",
           "event_height", "apply_events"]

Tracks = Literal["left", "right", "both"]


class StepEvent(Spec):
    """A step of ``height`` [m] at ``at`` [m] that persists to the end of the road."""

    kind: Literal["step"]
    at: float = Field(ge=0)
    height: float
    tracks: Tracks = "both"


class BumpEvent(Spec):
    """A half-sine bump h sin(pi (x - at) / L) for at <= x <= at + L (the half-car rig's bump)."""

    kind: Literal["bump"]
    at: float = Field(ge=0)
    length: float = Field(gt=0)
    height: float
    tracks: Tracks = "both"


class PotholeEvent(Spec):
    """A flat-bottomed pothole of ``depth`` [m] (> 0, the road drops by it) over ``length`` [m].

    The edges are vertical; the tyre's envelopment of the edges is not modelled,
    so a wheel model sees the full drop (a conservative, severe input).
    """

    kind: Literal["pothole"]
    at: float = Field(ge=0)
    length: float = Field(gt=0)
    depth: float = Field(gt=0)
    tracks: Tracks = "both"


class KerbShape(Spec):
    """A kerb of ``height`` [m] (> 0) over ``length`` [m] (> 0) of road that returns to the road level.

    Shapes (``xi = x - at``, ``0 <= xi <= length``):

    - ``half_sine``: ``h sin(pi xi / L)`` (a rounded kerb or bump);
    - ``step``: ``h`` over the whole length, vertical edges (a square-edged kerb; the
      tyre's envelopment of the edge is not modelled, so the wheel sees the full step);
    - ``ramp``: ``h`` at the middle, linear up over ``L/2`` and down over ``L/2`` (a
      sloped kerb).
    """

    shape: Literal["half_sine", "step", "ramp"] = "half_sine"
    height: float = Field(gt=0, allow_inf_nan=False, description="[m]")
    length: float = Field(gt=0, allow_inf_nan=False, description="[m]")
    tracks: Tracks = "both"


class KerbEvent(KerbShape):
    """A kerb (:class:`KerbShape`) starting at ``at`` [m]."""

    kind: Literal["kerb"]
    at: float = Field(ge=0)


def kerb_height(shape: str, height: float, length: float, xi: ArrayLike) -> np.ndarray:
    """Height [m] of a kerb at ``xi`` [m] from its start (zero outside ``0 <= xi <= length``)."""
    xi = np.asarray(xi, dtype=float)
    inside = (xi >= 0.0) & (xi <= length)
    if shape == "half_sine":
        h = height * np.sin(np.pi * np.clip(xi, 0.0, length) / length)
    elif shape == "step":
        h = np.full_like(xi, height)
    else:
        h = height * (1.0 - np.abs(2.0 * np.clip(xi, 0.0, length) / length - 1.0))
    return np.where(inside, h, 0.0)


Event = Annotated[Union[StepEvent, BumpEvent, PotholeEvent, KerbEvent], Field(discriminator="kind")]


def event_height(event: StepEvent | BumpEvent | PotholeEvent | KerbEvent, x: ArrayLike) -> np.ndarray:
    """Height [m] that one event adds at positions ``x`` [m]."""
    x = np.asarray(x, dtype=float)
    if isinstance(event, StepEvent):
        return np.where(x >= event.at, event.height, 0.0)
    if isinstance(event, KerbEvent):
        return kerb_height(event.shape, event.height, event.length, x - event.at)
    inside = (x >= event.at) & (x <= event.at + event.length)
    if isinstance(event, BumpEvent):
        return np.where(inside, event.height * np.sin(np.pi * (x - event.at) / event.length), 0.0)
    return np.where(inside, -event.depth, 0.0)


def apply_events(
    x: ArrayLike, z_left: ArrayLike, z_right: ArrayLike, events: Iterable[StepEvent | BumpEvent | PotholeEvent | KerbEvent]
) -> tuple[np.ndarray, np.ndarray]:
    """Return copies of the two profiles [m] with ``events`` added."""
    zl = np.array(z_left, dtype=float, copy=True)
    zr = np.array(z_right, dtype=float, copy=True)
    for ev in events:
        h = event_height(ev, x)
        if ev.tracks in ("left", "both"):
            zl += h
        if ev.tracks in ("right", "both"):
            zr += h
    return zl, zr
