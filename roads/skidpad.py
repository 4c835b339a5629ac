"""Mapping a straight two-track road onto a skidpad circle (URE05e study, appendix B).

With the car's centre on radius R and track t, the inner wheel runs on
R_i = R - t/2 and the outer on R_o = R + t/2. When the centre has travelled s,
the inner wheel has travelled s R_i / R and the outer s R_o / R, so

.. math:: z_{inner}(s) = z_{left}(s R_i / R), \\qquad z_{outer}(s) = z_{right}(s R_o / R)

and the left/right phase of the straight road is disrupted as on the real
skidpad. The inner wheel always reads the road's left profile and the outer wheel
its right profile, whichever way the car turns, so that a clockwise and a
counter-clockwise run see exactly mirrored inputs. A clockwise run turns right:
its inner wheels are the right-hand wheels.

(The study's MATLAB scales the inner track by R_o / R instead; that is close but
not the geometry, which is implemented here.)

References
----------
.. [1] S. van Rijk, *Optimization of the Damper Settings of the URE05e*, TU
   Eindhoven, 2010, appendix B (R_i = 7.6875 m, R = 8.3 m, R_o = 8.9125 m for a
   1.225 m track).
.. [2] Formula Student Rules, skidpad: inner circles 15.25 m in diameter, outer
   21.25 m, centres 18.25 m apart.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike

from damperopt.errors import InputError, require

__all__ = ["FS_SKIDPAD", "SkidpadPath", "wheel_radii"]

FS_SKIDPAD = {
    "inner_circle_diameter": 15.25,  # [m]
    "outer_circle_diameter": 21.25,  # [m]
    "centre_distance": 18.25,  # [m]
    "driven_radius": 8.3,  # [m] radius of the car's centre hugging the inner cones
}
"""Formula Student skidpad geometry [m]."""


def wheel_radii(radius: float, track: float) -> tuple[float, float]:
    """(R_i, R_o) [m]: the inner and outer wheels' path radii for a centre radius and track."""
    require(radius > 0, "radius", radius, "> 0 m")
    require(track > 0, "track", track, "> 0 m")
    if radius <= track / 2:
        raise InputError(
            f"radius = {radius}: must exceed half the track ({track / 2:g} m) so the inner wheel has a path",
            field="radius",
        )
    return radius - track / 2, radius + track / 2


@dataclass(frozen=True)
class SkidpadPath:
    """A circular path of the car's centre.

    Attributes
    ----------
    radius : float
        Radius of the car centre's path R [m].
    direction : {"clockwise", "counterclockwise"}
        Clockwise turns right (right wheels inner).
    """

    radius: float
    direction: Literal["clockwise", "counterclockwise"]

    def __post_init__(self) -> None:
        require(self.radius > 0, "radius", self.radius, "> 0 m")
        if self.direction not in ("clockwise", "counterclockwise"):
            raise InputError(
                f"direction = {self.direction!r}: must be 'clockwise' or 'counterclockwise'", field="direction"
            )

    def road_positions(self, s: ArrayLike, track: float) -> tuple[np.ndarray, str, np.ndarray, str]:
        """Road coordinates and source profiles for the left and right wheels of one axle.

        Parameters
        ----------
        s : array_like
            Distance the car's centre has travelled along its path [m].
        track : float
            The axle's track [m].

        Returns
        -------
        (x_left_wheel, profile_left_wheel, x_right_wheel, profile_right_wheel)
            Positions along the straight road [m] and which road profile
            (``"left"`` or ``"right"``) each wheel reads.
        """
        r_i, r_o = wheel_radii(self.radius, track)
        s_arr = np.asarray(s, dtype=float)
        x_inner, x_outer = s_arr * r_i / self.radius, s_arr * r_o / self.radius
        if self.direction == "counterclockwise":  # left turn: left wheel inner
            return x_inner, "left", x_outer, "right"
        return x_outer, "right", x_inner, "left"
