"""Discrete road events superposed on a profile: steps, half-sine bumps, potholes.

Each event acts on the left, the right or both wheel tracks. Heights are added to
the profile [m]; positions are distances along the road [m].
"""

from __future__ import annotations

from typing import Annotated, Iterable, Literal, Union

import numpy as np
from numpy.typing import ArrayLike
from pydantic import Field

from damperopt.spec import Spec

__all__ = ["StepEvent", "BumpEvent", "PotholeEvent", "Event", "event_height", "apply_events"]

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


Event = Annotated[Union[StepEvent, BumpEvent, PotholeEvent], Field(discriminator="kind")]


def event_height(event: StepEvent | BumpEvent | PotholeEvent, x: ArrayLike) -> np.ndarray:
    """Height [m] that one event adds at positions ``x`` [m]."""
    x = np.asarray(x, dtype=float)
    if isinstance(event, StepEvent):
        return np.where(x >= event.at, event.height, 0.0)
    inside = (x >= event.at) & (x <= event.at + event.length)
    if isinstance(event, BumpEvent):
        return np.where(inside, event.height * np.sin(np.pi * (x - event.at) / event.length), 0.0)
    return np.where(inside, -event.depth, 0.0)


def apply_events(
    x: ArrayLike, z_left: ArrayLike, z_right: ArrayLike, events: Iterable[StepEvent | BumpEvent | PotholeEvent]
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
