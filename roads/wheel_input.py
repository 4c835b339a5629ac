"""Road inputs at the wheels in time: straight line or skidpad, rear delayed by wheelbase / speed.

At speed v the front axle is at x_f(t) = start + wheelbase + v t and the rear
axle at x_r(t) = start + v t, so the rear wheels see the front wheels' input
delayed by exactly wheelbase / v. On a skidpad the distance the car's centre has
travelled is mapped to each wheel's position on the road by
:class:`roads.skidpad.SkidpadPath`.

Resampling from space to the time grid
--------------------------------------
The time grid samples the road every v dt [m]. When that is coarser than the
road's dx the profile is first low-passed by an ideal (FFT) filter at the time
grid's Nyquist wavenumber 1 / (2 v dt), on a mirror-extended copy so the record's
ends do not wrap; this removes what would alias and leaves everything below
untouched. A random road whose synthesised band reaches above 0.9 of that Nyquist
wavenumber would lose part of its band, and is refused with a message naming the
largest step that keeps it. The profile is then evaluated with a cubic
interpolating spline (its amplitude error for a wavelength of m samples is of
order (pi / m)^4 / 10: below 0.05 % for the ISO band at dx = 0.05 m), and the
height rate dz/dt = v dz/dx from the spline's derivative.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike
from scipy.interpolate import make_interp_spline

from damperopt.errors import InputError, require
from damperopt.roads.profile import Road
from damperopt.roads.skidpad import SkidpadPath

__all__ = ["WheelInputs", "WHEELS", "wheel_inputs", "lowpass_profile", "max_time_step"]

WHEELS = ("FL", "FR", "RL", "RR")


@dataclass(frozen=True)
class WheelInputs:
    """Road heights and height rates at the four wheels on a time grid.

    Attributes
    ----------
    t : numpy.ndarray
        Time [s], shape (nt,).
    z : numpy.ndarray
        Road height under each wheel [m], shape (4, nt), rows FL, FR, RL, RR.
    zdot : numpy.ndarray
        Rate of the road height under each wheel [m/s], shape (4, nt).
    speed : float
        Forward speed of the car's centre [m/s].
    wheelbase : float
        [m]
    """

    t: np.ndarray
    z: np.ndarray
    zdot: np.ndarray
    speed: float
    wheelbase: float

    def wheel(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        """(z, zdot) of one wheel (``FL``, ``FR``, ``RL``, ``RR``)."""
        return self.z[WHEELS.index(name)], self.zdot[WHEELS.index(name)]


def max_time_step(road: Road, speed: float) -> float:
    """Largest time step [s] that keeps a random road's band: 0.9 / (2 v n_upper)."""
    if road.band is None:
        return float("inf")
    return 0.9 / (2.0 * speed * road.band[1])


def lowpass_profile(z: ArrayLike, dx: float, n_cut: float) -> np.ndarray:
    """Ideal low-pass of a profile at ``n_cut`` [cycles/m] (mirror-extended FFT filter)."""
    z = np.asarray(z, dtype=float)
    ext = np.concatenate([z, z[-2:0:-1]])  # even extension: no jump at the wrap
    spec = np.fft.rfft(ext)
    n = np.fft.rfftfreq(ext.size, d=dx)
    spec[n > n_cut] = 0.0
    return np.fft.irfft(spec, n=ext.size)[: z.size]


def wheel_inputs(
    road: Road,
    speed: float,
    t: ArrayLike,
    wheelbase: float = 0.0,
    start: float = 0.0,
    path: SkidpadPath | None = None,
    track_front: float | None = None,
    track_rear: float | None = None,
) -> WheelInputs:
    """Road heights and rates under the four wheels at times ``t``.

    Parameters
    ----------
    road : Road
        The two-track road.
    speed : float
        Speed of the car's centre [m/s], > 0.
    t : array_like
        Uniform time grid [s], starting at 0 or later.
    wheelbase : float
        [m]; the rear wheels lag the front by wheelbase / speed.
    start : float
        Road position of the rear axle at t = 0 [m].
    path : SkidpadPath, optional
        A circular path; straight line when None.
    track_front, track_rear : float, optional
        Axle tracks [m], needed on a skidpad.

    Raises
    ------
    InputError
        Non-positive speed, a run longer than the road, a time step that would cut
        the road's band, a skidpad without tracks.
    """
    require(speed > 0, "speed", speed, "> 0 m/s")
    require(wheelbase >= 0, "wheelbase", wheelbase, ">= 0 m")
    t = np.asarray(t, dtype=float)
    if t.ndim != 1 or t.size < 2:
        raise InputError("t: needs a 1-D time grid of at least 2 points")
    dt = float(t[1] - t[0])
    require(dt > 0, "dt", dt, "> 0 s")
    dt_max = max_time_step(road, speed)
    if dt > dt_max * (1 + 1e-12):
        assert road.band is not None  # dt_max is finite only for a band-limited road
        raise InputError(
            f"dt = {dt:g} s: too coarse for the road band up to {road.band[1]:g} cycles/m at {speed:g} m/s; "
            f"use dt <= {dt_max:.4g} s"
        )
    s_rear = start + speed * t
    s_front = s_rear + wheelbase
    if path is None:
        positions = [(s_front, "left"), (s_front, "right"), (s_rear, "left"), (s_rear, "right")]
    else:
        if track_front is None or track_rear is None:
            raise InputError("skidpad: track_front and track_rear [m] are needed to map the road onto the circle")
        xl, pl, xr, pr = path.road_positions(s_front, track_front)
        xrl, prl, xrr, prr = path.road_positions(s_rear, track_rear)
        positions = [(xl, pl), (xr, pr), (xrl, prl), (xrr, prr)]
    x_end = road.x[-1]
    furthest = max(float(np.max(p[0])) for p in positions)
    if furthest > x_end + 1e-9 or start < road.x[0]:
        raise InputError(
            f"road.length = {road.length:g} m: too short for this run; the wheels reach {furthest:.1f} m "
            f"(speed {speed:g} m/s for {t[-1]:g} s plus the wheelbase); lengthen the road or shorten the run"
        )
    profiles = {"left": road.z_left, "right": road.z_right}
    if speed * dt > road.dx * (1 + 1e-9):
        n_cut = 1.0 / (2.0 * speed * dt)
        profiles = {k: lowpass_profile(v, road.dx, n_cut) for k, v in profiles.items()}
    splines = {k: make_interp_spline(road.x, v, k=3) for k, v in profiles.items()}
    derivs = {k: s.derivative() for k, s in splines.items()}
    z = np.empty((4, t.size))
    zdot = np.empty((4, t.size))
    for i, (x, src) in enumerate(positions):
        z[i] = splines[src](x)
        # dz/dt = dz/dx * dx/dt; on a skidpad each wheel moves at speed * r_wheel / R.
        zdot[i] = derivs[src](x) * np.gradient(x, t)
    return WheelInputs(t=t, z=z, zdot=zdot, speed=float(speed), wheelbase=float(wheelbase))
