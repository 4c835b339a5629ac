"""Channel maps: which column of a log is which damperopt channel.

damperopt's channels and the quantity each must carry:

=========================  ================  ==========================================
name                       quantity          meaning
=========================  ================  ==========================================
``time``                   time              sample time
``damper_FL`` .. ``_RR``   length            damper position, compression positive
``speed``                  velocity          forward speed
``ax``, ``ay``             acceleration      longitudinal (forward +), lateral (left +)
``yaw_rate``               angular rate      left turn positive
``steering_wheel_angle``   angle             left positive
=========================  ================  ==========================================

A map (YAML) names a log column for each channel, as a string or as a mapping with
``name``, ``invert`` (multiply by -1, e.g. a potentiometer that reads positive in
rebound) and ``unit`` (when the log gives none, or to override a wrong one)::

    channels:
      time: Time
      damper_FL: {name: Damper Pos FL, invert: true}
      speed: {name: GPS Speed, unit: km/h}

A channel named in a map must exist in the log. Channels the map does not name are
looked up in :data:`DEFAULT_NAMES` (common MoTeC and AiM names and damperopt's own),
matched without regard to case, spaces, underscores and dots.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from pydantic import Field, field_validator

from damperopt.errors import InputError
from damperopt.spec import Spec, load_document, parse

__all__ = ["CHANNELS", "CORNERS", "DAMPERS", "DEFAULT_NAMES", "ChannelRef", "ChannelMap", "load_channel_map"]

CORNERS = ("FL", "FR", "RL", "RR")
DAMPERS = tuple(f"damper_{c}" for c in CORNERS)

#: damperopt channel -> quantity its unit must have
CHANNELS: dict[str, str] = {
    "time": "time", **{d: "length" for d in DAMPERS}, "speed": "velocity", "ax": "acceleration",
    "ay": "acceleration", "yaw_rate": "angular_velocity", "steering_wheel_angle": "angle",
}


def _dampers(*patterns: str) -> dict:
    return {f"damper_{c}": [p.format(c=c) for p in patterns] for c in CORNERS}


#: Default log names per channel, tried in order (MoTeC M1/C1xx/ADL names, AiM Race
#: Studio names, generic spellings, damperopt's own name).
DEFAULT_NAMES: dict[str, list[str]] = {
    "time": ["Time", "Elapsed Time", "Session Time", "time"],
    **_dampers("Damper Pos {c}", "Damper Position {c}", "Susp Pos {c}", "Suspension Position {c}",
               "Suspension Pos {c}", "Damper {c}", "DamperPos {c}", "Shock Pos {c}", "Shock {c}",
               "Susp {c}", "Damper Travel {c}", "damper_{c}"),
    "speed": ["Ground Speed", "Vehicle Speed", "Corr Speed", "Speed", "GPS Speed", "Drive Speed", "speed"],
    "ax": ["G Force Long", "Acceleration Longitudinal", "Vehicle Accel Longitudinal", "InlineAcc",
           "GPS LonAcc", "Accel Long", "LonAcc", "ax"],
    "ay": ["G Force Lat", "Acceleration Lateral", "Vehicle Accel Lateral", "LateralAcc", "GPS LatAcc",
           "Accel Lat", "LatAcc", "ay"],
    "yaw_rate": ["Gyro Yaw Velocity", "Yaw Rate", "Vehicle Yaw Rate", "YawRate", "Gyro Z", "yaw_rate"],
    "steering_wheel_angle": ["Steering Wheel Angle", "Steering Angle", "Steered Angle", "Steering",
                             "Steer Angle", "steering_wheel_angle"],
}


class ChannelRef(Spec):
    """One map entry: the log column, an optional sign flip and unit."""

    name: str = Field(min_length=1)
    invert: bool = False
    unit: str | None = None


class ChannelMap(Spec):
    """A channel map: damperopt channel -> log column (see the module doc)."""

    channels: dict[str, ChannelRef] = Field(default_factory=dict)

    @field_validator("channels", mode="before")
    @classmethod
    def _refs(cls, v: Any):
        if not isinstance(v, dict):
            raise ValueError("must be a mapping of damperopt channel -> log column")
        unknown = [k for k in v if k not in CHANNELS]
        if unknown:
            raise ValueError(f"unknown channel(s) {', '.join(map(str, unknown))}; allowed: {', '.join(CHANNELS)}")
        return {k: ({"name": r} if isinstance(r, str) else r) for k, r in v.items()}


def load_channel_map(source=None) -> ChannelMap:
    """A :class:`ChannelMap` from a YAML file, a mapping, or None (empty: defaults only)."""
    if source is None:
        return ChannelMap()
    if isinstance(source, ChannelMap):
        return source
    if isinstance(source, (str, Path)):
        p = Path(source)
        if not p.is_file():
            raise InputError(f"map = {str(p)!r}: file not found", field="map")
        data = load_document(p)
    else:
        data = source
    if not isinstance(data, dict):
        raise InputError("map: expected a mapping with 'channels'", field="map")
    return parse(ChannelMap, data, "map")
