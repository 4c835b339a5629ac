"""Eighth car: one mass on a spring, damper and optional inerter over a moving base.

The mass m (a corner's sprung mass) sits on the wheel rate ``k = k_damper/MR^2``,
the wheel damping ``c = c_damper/MR^2`` and an inerter ``b`` (at the wheel) between
the mass and the base (road). Equation of motion, base displacement u:

.. math::
    m\\ddot x + b(\\ddot x - \\ddot u) + c(\\dot x - \\dot u) + k(x - u) = 0

so the characteristic equation is :math:`m(1 + b/m)s^2 + c s + k = 0` [1]_.

References
----------
.. [1] S. Rath, *1/8 Car Single DOF Vibration Model Study with Inertance*, IUPUI.
.. [2] C. M. Harris and A. G. Piersol, *Harris' Shock and Vibration Handbook*,
   5th ed., McGraw-Hill, 2002, ch. 2 (transmissibility, Coulomb damping).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from damperopt.models.linear import LinearModel
from damperopt.models.ride import G_ACC
from damperopt.errors import InputError

__all__ = [
    "EighthCar", "eighth_car", "static_deflection", "natural_frequency", "critical_damping",
    "damping_ratio", "damped_natural_frequency", "characteristic_roots", "step_response",
    "free_response", "transmissibility", "root_locus", "coulomb_free_response",
    "coulomb_equivalent_damping", "eighth_car_state_space",
]


def static_deflection(mass, wheel_rate, g: float = G_ACC):
    """Static deflection at the wheel :math:`\\Delta = m g / k` [m]."""
    return np.asarray(mass, float) * g / np.asarray(wheel_rate, float)


def natural_frequency(mass, wheel_rate, inertance=0.0):
    """Undamped natural frequency :math:`\\omega_n = \\sqrt{k/(m + b)}` [rad/s]."""
    return np.sqrt(np.asarray(wheel_rate, float) / (np.asarray(mass, float) + inertance))


def critical_damping(mass, wheel_rate, inertance=0.0):
    """Critical damping :math:`c_{crit} = 2\\sqrt{k(m + b)}` [N s/m] (at the wheel)."""
    return 2.0 * np.sqrt(np.asarray(wheel_rate, float) * (np.asarray(mass, float) + inertance))


def damping_ratio(damping, mass, wheel_rate, inertance=0.0):
    """:math:`\\zeta = c / c_{crit}` [-]."""
    return np.asarray(damping, float) / critical_damping(mass, wheel_rate, inertance)


def damped_natural_frequency(damping, mass, wheel_rate, inertance=0.0):
    """:math:`\\omega_d = \\omega_n\\sqrt{1 - \\zeta^2}` [rad/s] (0 when overdamped)."""
    z = damping_ratio(damping, mass, wheel_rate, inertance)
    return natural_frequency(mass, wheel_rate, inertance) * np.sqrt(np.clip(1.0 - z**2, 0.0, None))


def characteristic_roots(damping, mass, wheel_rate, inertance=0.0):
    """Roots of :math:`(m+b)s^2 + cs + k = 0` [1/s], shape (..., 2) complex.

    Equal to Rath's :math:`s = (\\omega_n/A)(-\\zeta \\pm i\\sqrt{A - \\zeta^2})` with
    :math:`A = 1 + b/m`, :math:`\\omega_n = \\sqrt{k/m}`, :math:`\\zeta = c/2\\sqrt{km}`.
    """
    M = np.asarray(mass, float) + inertance
    c = np.asarray(damping, float)
    disc = np.sqrt((c**2 - 4 * M * wheel_rate).astype(complex))
    return np.stack([(-c + disc) / (2 * M), (-c - disc) / (2 * M)], axis=-1)


def root_locus(mass, wheel_rate, damping_values, inertance=0.0):
    """Characteristic roots as the damping varies (root-locus data).

    Returns
    -------
    ndarray (n, 2) complex
        Roots for each damping value [1/s].
    """
    return characteristic_roots(np.asarray(damping_values, float), mass, wheel_rate, inertance)


def step_response(t, height, mass, wheel_rate, damping, inertance=0.0):
    """Mass displacement after an ideal base step of ``height`` at t = 0 (closed form).

    Parameters
    ----------
    t : array_like
        Time [s], >= 0.
    height : float
        Step height [m].

    Returns
    -------
    ndarray
        x(t) [m].

    Notes
    -----
    With :math:`M = m + b` and :math:`D(s) = Ms^2 + cs + k`,
    :math:`X/U = (bs^2 + cs + k)/D = 1 - m s^2/D`, so the step response is
    :math:`x = h[1 - m\\,g'(t)]`, :math:`g = \\mathcal{L}^{-1}\\{1/D\\}`:
    underdamped, :math:`x = h[1 - \\frac{m}{M}e^{-\\sigma t}(\\cos\\omega_d t -
    \\frac{\\sigma}{\\omega_d}\\sin\\omega_d t)]`, :math:`\\sigma = c/2M`: the inerter
    gives an initial jump :math:`hb/M` and the damper an initial velocity :math:`chm/M^2`.
    """
    t = np.asarray(t, float)
    M = mass + inertance
    s1, s2 = np.moveaxis(characteristic_roots(damping, mass, wheel_rate, inertance), -1, 0)
    if abs(s1 - s2) < 1e-9 * abs(s1):  # critically damped
        gp = (1.0 + s1.real * t) * np.exp(s1.real * t) / M
    else:
        gp = ((s1 * np.exp(s1 * t) - s2 * np.exp(s2 * t)) / (M * (s1 - s2))).real
    return height * (1.0 - mass * gp)


def free_response(t, x0, v0, mass, wheel_rate, damping, inertance=0.0):
    """Free response from displacement ``x0`` [m] and velocity ``v0`` [m/s] (closed form).

    Notes
    -----
    :math:`x = \\frac{(\\dot x_0 - s_2 x_0)e^{s_1 t} - (\\dot x_0 - s_1 x_0)e^{s_2 t}}{s_1 - s_2}`;
    Rath's amplitude-phase form is the same for the underdamped case.
    """
    t = np.asarray(t, float)
    s1, s2 = np.moveaxis(characteristic_roots(damping, mass, wheel_rate, inertance), -1, 0)
    if abs(s1 - s2) < 1e-9 * abs(s1):
        s = s1.real
        return (x0 + (v0 - s * x0) * t) * np.exp(s * t)
    return (((v0 - s2 * x0) * np.exp(s1 * t) - (v0 - s1 * x0) * np.exp(s2 * t)) / (s1 - s2)).real


def transmissibility(r, zeta, inertance_ratio=0.0):
    """Displacement transmissibility |x/u| against frequency ratio (Rath's form).

    Parameters
    ----------
    r : array_like
        Frequency ratio :math:`\\Omega/\\omega_n`, :math:`\\omega_n = \\sqrt{k/m}` [-].
    zeta : float
        :math:`c/2\\sqrt{km}` [-] (without the inerter).
    inertance_ratio : float
        b/m [-].

    Notes
    -----
    .. math::
        \\left|\\frac{x}{u}\\right| = \\sqrt{\\frac{(1 - (b/m)r^2)^2 + (2\\zeta r)^2}
        {(1 - (1 + b/m)r^2)^2 + (2\\zeta r)^2}}
    """
    r = np.asarray(r, float)
    mu = inertance_ratio
    return np.sqrt(((1 - mu * r**2) ** 2 + (2 * zeta * r) ** 2) / ((1 - (1 + mu) * r**2) ** 2 + (2 * zeta * r) ** 2))


def coulomb_free_response(t, x0, friction, mass, wheel_rate):
    """Free response of a mass on a spring with Coulomb friction (closed form).

    Parameters
    ----------
    t : array_like
        [s]
    x0 : float
        Initial displacement from the spring's free position, at rest [m].
    friction : float
        Friction force F [N] (``mu M g`` in Rath).

    Notes
    -----
    Each half period :math:`\\pi/\\omega_n` the motion is a harmonic oscillation
    about :math:`\\pm x_F = \\pm F/k` (opposing the motion), so the amplitude falls by
    :math:`2F/k` per half cycle and the frequency is the undamped one; motion stops
    at the first turning point with :math:`|x| \\le F/k` [1]_ [2]_.
    """
    t = np.asarray(t, float)
    wn = np.sqrt(wheel_rate / mass)
    xf = friction / wheel_rate
    half = np.pi / wn
    x = np.empty_like(t)
    amp = float(x0)
    t0 = 0.0
    out = np.full(t.shape, np.nan)
    while True:
        moving = abs(amp) > xf
        sel = t >= t0
        if not moving:
            out[sel & np.isnan(out)] = amp
            break
        centre = np.sign(amp) * xf  # friction opposes the motion towards the centre
        seg = sel & (t < t0 + half)
        out[seg] = centre + (amp - centre) * np.cos(wn * (t[seg] - t0))
        amp = 2 * centre - amp
        t0 += half
        if t0 > t.max():
            break
    x[:] = out
    return x


def coulomb_equivalent_damping(friction, amplitude, omega):
    """Equivalent viscous damping of Coulomb friction :math:`4F/(\\pi\\omega X)` [N s/m].

    Equal energy dissipated per cycle at amplitude X [m] and frequency omega [rad/s].
    """
    return 4.0 * np.asarray(friction, float) / (np.pi * np.asarray(omega, float) * np.asarray(amplitude, float))


@dataclass(frozen=True)
class EighthCar:
    r"""First-principles properties of an eighth car (all SI).

    Attributes
    ----------
    mass : float
        [kg]
    wheel_rate, wheel_damping, inertance : float
        [N/m], [N s/m], [kg] at the wheel.
    motion_ratio : float
        [-]
    static_deflection_wheel, static_deflection_damper : float
        [m]; the damper one is the wheel one / MR.
    natural_frequency : float
        :math:`\\sqrt{k/(m+b)}` [rad/s]; ``natural_frequency_hz`` [Hz].
    damped_natural_frequency : float
        [rad/s]
    critical_damping_wheel, critical_damping_damper : float
        [N s/m] physical; at the damper it is MR^2 times the wheel value.
    critical_damping_spec : float
        :math:`2\sqrt{k(m+b)}` with k at the damper (docs/vehicle-file.md convention) [N s/m].
    damping_ratio : float
        Physical :math:`c_w/2\sqrt{k_w(m+b)}` [-].
    damping_ratio_spec : float
        Damper coefficient / ``critical_damping_spec`` [-].
    """

    mass: float
    wheel_rate: float
    wheel_damping: float
    inertance: float
    motion_ratio: float
    static_deflection_wheel: float
    static_deflection_damper: float
    natural_frequency: float
    natural_frequency_hz: float
    damped_natural_frequency: float
    critical_damping_wheel: float
    critical_damping_damper: float
    damping_ratio: float
    critical_damping_spec: float
    damping_ratio_spec: float


def eighth_car(mass, spring_rate, motion_ratio=1.0, damping=0.0, inertance=0.0, g: float = G_ACC) -> EighthCar:
    r"""Eighth-car properties from parameters at the damper.

    Parameters
    ----------
    mass : float
        Corner sprung mass [kg].
    spring_rate : float
        At the damper [N/m].
    motion_ratio : float
        Wheel travel / damper travel [-].
    damping : float
        At the damper [N s/m].
    inertance : float
        At the wheel [kg].

    Notes
    -----
    Wheel rate :math:`k_w = k/MR^2`, wheel damping :math:`c_w = c/MR^2`,
    :math:`\zeta = c_w / 2\sqrt{k_w(m+b)}` (physical). The damper coefficient that
    makes :math:`\zeta = 1` is :math:`MR^2 \cdot 2\sqrt{k_w(m+b)} = MR\cdot 2\sqrt{k(m+b)}`.
    docs/vehicle-file.md (the URE05e study's convention) quotes
    :math:`C_{crit} = 2\sqrt{k m}` with k at the damper, which is the physical value
    only for MR = 1; both are reported (``critical_damping_spec`` and
    ``damping_ratio_spec``).
    """
    for name, val, ok, allowed in (("mass", mass, mass > 0, "> 0 [kg]"),
                                   ("spring_rate", spring_rate, spring_rate > 0, "> 0 [N/m]"),
                                   ("motion_ratio", motion_ratio, motion_ratio > 0, "> 0 [-]"),
                                   ("damping", damping, damping >= 0, ">= 0 [N s/m]"),
                                   ("inertance", inertance, inertance >= 0, ">= 0 [kg]")):
        if not (ok and np.isfinite(val)):
            raise InputError(f"{name} = {val!r}: must be {allowed}", field=name)
    kw = spring_rate / motion_ratio**2
    cw = damping / motion_ratio**2
    dw = float(static_deflection(mass, kw, g))
    cc = float(critical_damping(mass, kw, inertance))
    return EighthCar(
        mass=float(mass), wheel_rate=float(kw), wheel_damping=float(cw), inertance=float(inertance),
        motion_ratio=float(motion_ratio), static_deflection_wheel=dw, static_deflection_damper=dw / motion_ratio,
        natural_frequency=float(natural_frequency(mass, kw, inertance)),
        natural_frequency_hz=float(natural_frequency(mass, kw, inertance) / (2 * np.pi)),
        damped_natural_frequency=float(damped_natural_frequency(cw, mass, kw, inertance)),
        critical_damping_wheel=cc, critical_damping_damper=cc * motion_ratio**2,
        damping_ratio=float(cw / cc),
        critical_damping_spec=float(2.0 * np.sqrt(spring_rate * (mass + inertance))),
        damping_ratio_spec=float(damping / (2.0 * np.sqrt(spring_rate * (mass + inertance)))),
    )


def eighth_car_state_space(car: EighthCar) -> LinearModel:
    """Linear model of the eighth car for eigen and frequency analysis.

    State ``[y, p]`` with ``y = x - u`` the deflection and ``p = (m+b) x' - b u'``;
    input the base velocity u'. Outputs ``deflection`` [m] and ``velocity`` x' [m/s].

    Notes
    -----
    :math:`\\dot y = p/M - (m/M)\\dot u`, :math:`\\dot p = -k y - (c/M) p + (cm/M)\\dot u`,
    :math:`\\dot x = p/M + (b/M)\\dot u` with :math:`M = m + b` (exact, inerter included).
    """
    m, b, k, c = car.mass, car.inertance, car.wheel_rate, car.wheel_damping
    M = m + b
    A = np.array([[0.0, 1.0 / M], [-k, -c / M]])
    B = np.array([[-m / M], [c * m / M]])
    C = np.array([[1.0, 0.0], [0.0, 1.0 / M]])
    D = np.array([[0.0], [b / M]])
    return LinearModel(A, B, C, D, ("y", "p"), ("u_dot",), ("deflection", "velocity"),
                       np.array([[1.0, 0.0]]), ("z_s",), np.array([M]), {"z_s": "bounce"})
