"""Corner damping: critical damping, damping ratios, natural frequencies, Nowlan's method.

Two conventions for the damping ratio of a corner are in use, and this module gives
both, by name (:data:`CONVENTIONS`):

* **physical** (the default everywhere a ratio is reported; Nowlan's wheel form [2]_,
  the damping ratio of the sprung mass on its suspension): wheel rate
  ``k_w = k / MR^2``, wheel damping ``c_w = c / MR^2``,
  ``zeta = c_w / (2 sqrt(k_w m_s))``. As a coefficient at the damper, critical damping
  is ``C_crit = MR^2 * 2 sqrt(k_w m_s) = 2 MR sqrt(k m_s)``
  (:func:`critical_damping_physical`); URE05e (MR = 2): 8263 N s/m. It is the ratio
  the eigenvalues of the linear eighth car give (tested).
* **at the damper** (the URE05e study's convention [1]_, ``at_damper``):
  ``C_crit = 2 sqrt(k m_s)`` with the spring rate ``k`` at the damper,
  ``zeta = c / C_crit`` with ``c`` at the damper; URE05e: ``2 sqrt(61000 * 69.95) =
  4131 N s/m``. It equals the physical ratio times MR, so with the URE05e's MR = 2 it
  reads twice the physical ratio: always labelled as the study's convention.

References
----------
.. [1] S. van Rijk, "Optimization of the Damper Settings of the URE05e", TU Eindhoven,
   2010, eqs. (2.6)-(2.7).
.. [2] D. Nowlan, "Race Car Damping 2", Racecar Engineering: eqs. (5)-(7), the
   dual-rate damper specified from target damping ratios.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from damperopt.models.dampers import DamperSpec, DualRateDamper, TableDamper, damper_force, to_four_way
from damperopt.errors import InputError, require

__all__ = [
    "CONVENTIONS", "PHYSICAL", "AT_DAMPER", "critical_damping_physical", "damping_ratio_physical",
    "critical_damping", "critical_damping_wheel", "damping_ratio", "damping_ratio_wheel",
    "wheel_rate", "ride_rate", "natural_frequency", "body_frequency", "wheel_hop_frequency",
    "CornerDamping", "corner_damping", "nowlan_dual_rate",
]


PHYSICAL = "physical"
AT_DAMPER = "at_damper"

#: How each damping-ratio convention is stated on every output that reports a ratio.
CONVENTIONS = {
    PHYSICAL: "physical (wheel) damping ratio: zeta = c_wheel / (2 sqrt(k_wheel m_s)), c_wheel = c / MR^2, "
              "k_wheel = k / MR^2; C_crit at the damper = 2 MR sqrt(k m_s)",
    AT_DAMPER: "URE05e study's at-the-damper ratio: zeta = c / (2 sqrt(k m_s)) with c and k at the damper "
               "(= physical ratio x MR)",
}


def critical_damping_physical(spring_rate, sprung_mass, motion_ratio):
    r"""Physical critical damping of a corner as a coefficient at the damper [N s/m].

    Parameters
    ----------
    spring_rate : array_like
        Spring rate at the damper [N/m].
    sprung_mass : array_like
        Corner sprung mass [kg].
    motion_ratio : array_like
        Wheel travel / damper travel [-].

    Notes
    -----
    The damper coefficient ``c`` acts at the wheel as ``c / MR^2``; critical at the wheel
    is ``2 sqrt(k_w m_s)`` with ``k_w = k / MR^2``, so at the damper

    .. math:: C_{crit} = MR^2 \cdot 2\sqrt{\frac{k}{MR^2} m_s} = 2\,MR\sqrt{k m_s}

    URE05e front (61000 N/m, 69.95 kg, MR 2): 8263 N s/m.
    """
    mr = np.asarray(motion_ratio, float)
    return mr ** 2 * critical_damping_wheel(spring_rate, sprung_mass, mr)



def critical_damping(spring_rate, sprung_mass):
    """Critical damping of a corner at the damper in the URE05e study's convention [N s/m].

    Not the physical critical damping unless MR = 1 (that is
    :func:`critical_damping_physical`).

    Parameters
    ----------
    spring_rate : array_like
        Spring rate at the damper [N/m].
    sprung_mass : array_like
        Corner sprung mass [kg].

    Notes
    -----
    .. math:: C_{crit} = 2 \\sqrt{k m_s}

    References
    ----------
    van Rijk (2010), eq. (2.6): 2 sqrt(61000 * 69.95) = 4131 N s/m.
    """
    return 2.0 * np.sqrt(np.asarray(spring_rate, float) * np.asarray(sprung_mass, float))


def wheel_rate(spring_rate, motion_ratio):
    """Spring rate at the wheel [N/m]: ``k / MR^2`` with MR = wheel travel / damper travel."""
    return np.asarray(spring_rate, float) / np.asarray(motion_ratio, float) ** 2


def critical_damping_wheel(spring_rate, sprung_mass, motion_ratio):
    """Critical damping at the wheel [N s/m]: ``2 sqrt(k_w m_s)``, ``k_w = k / MR^2``."""
    return 2.0 * np.sqrt(wheel_rate(spring_rate, motion_ratio) * np.asarray(sprung_mass, float))


def damping_ratio(coefficient, spring_rate, sprung_mass):
    """Damping ratio in the URE05e at-the-damper form [-]: ``c / (2 sqrt(k m_s))``, all at the damper
    (the physical ratio times MR)."""
    return np.asarray(coefficient, float) / critical_damping(spring_rate, sprung_mass)


def damping_ratio_wheel(coefficient, spring_rate, sprung_mass, motion_ratio):
    """Damping ratio in the wheel form [-] (Nowlan).

    Parameters
    ----------
    coefficient : array_like
        Damping coefficient at the damper [N s/m].
    spring_rate : array_like
        Spring rate at the damper [N/m].
    sprung_mass : array_like
        Corner sprung mass [kg].
    motion_ratio : array_like
        Wheel travel / damper travel [-].

    Notes
    -----
    .. math:: \\zeta_w = \\frac{c/MR^2}{2 \\sqrt{(k/MR^2) m_s}} = \\frac{c}{2 MR \\sqrt{k m_s}}

    Nowlan's worked example (MR 1, 175000 N/m, 21333 N s/m, 157 kg): 2.03.
    """
    mr = np.asarray(motion_ratio, float)
    return (np.asarray(coefficient, float) / mr ** 2) / critical_damping_wheel(spring_rate, sprung_mass, mr)


def ride_rate(wheel_rate_, tyre_rate):
    """Ride rate [N/m]: wheel rate and tyre rate in series, ``k_w k_t / (k_w + k_t)``."""
    kw = np.asarray(wheel_rate_, float)
    kt = np.asarray(tyre_rate, float)
    return kw * kt / (kw + kt)


def natural_frequency(stiffness, mass):
    """Undamped natural frequency [rad/s]: ``sqrt(k / m)`` (Nowlan eq. 5)."""
    return np.sqrt(np.asarray(stiffness, float) / np.asarray(mass, float))


def body_frequency(spring_rate, sprung_mass, motion_ratio=1.0, tyre_rate=None):
    """Body (sprung-mass) natural frequency of a corner [Hz].

    Parameters
    ----------
    spring_rate : array_like
        At the damper [N/m].
    sprung_mass : array_like
        Corner sprung mass [kg].
    motion_ratio : array_like, default 1
    tyre_rate : array_like, optional
        Tyre vertical rate [N/m]; when given the ride rate (wheel rate in series with
        the tyre) is used, otherwise the wheel rate.

    Notes
    -----
    .. math:: f_b = \\frac{1}{2\\pi} \\sqrt{k_r / m_s}, \\quad k_r = \\frac{k_w k_t}{k_w + k_t}
    """
    k = wheel_rate(spring_rate, motion_ratio)
    if tyre_rate is not None:
        k = ride_rate(k, tyre_rate)
    return natural_frequency(k, sprung_mass) / (2 * np.pi)


def wheel_hop_frequency(spring_rate, unsprung_mass, tyre_rate, motion_ratio=1.0):
    """Wheel-hop natural frequency [Hz]: ``sqrt((k_w + k_t) / m_u) / 2 pi`` (body held fixed)."""
    k = wheel_rate(spring_rate, motion_ratio) + np.asarray(tyre_rate, float)
    return natural_frequency(k, unsprung_mass) / (2 * np.pi)


@dataclass(frozen=True)
class CornerDamping:
    """Damping summary of one corner; coefficients at the damper.

    Attributes
    ----------
    critical_damping : float
        ``2 sqrt(k m_s)`` at the damper [N s/m] (URE05e at-the-damper form).
    critical_damping_wheel : float
        ``2 sqrt(k_w m_s)`` at the wheel [N s/m].
    critical_damping_physical : float
        ``2 MR sqrt(k m_s)``: physical critical damping as a coefficient at the damper [N s/m].
    coefficients : dict
        ``low_speed_compression``, ``low_speed_rebound``, ``high_speed_compression``,
        ``high_speed_rebound`` [N s/m] (for a table: mean slopes below and above
        ``knee``).
    zeta : dict
        The same keys, URE05e at-the-damper form [-].
    zeta_wheel : dict
        The same keys, physical (wheel) form [-].
    body_frequency_hz, wheel_hop_frequency_hz : float or None
        [Hz]; None when the tyre or unsprung mass is unknown.
    """

    critical_damping: float
    critical_damping_wheel: float
    motion_ratio: float
    coefficients: dict
    zeta: dict
    zeta_wheel: dict
    body_frequency_hz: float | None = None
    wheel_hop_frequency_hz: float | None = None

    @property
    def critical_damping_physical(self) -> float:
        return self.critical_damping_wheel * self.motion_ratio ** 2


def _coefficients(damper: DamperSpec, knee: float, v_high: float) -> dict:
    if isinstance(damper, TableDamper):
        bare = damper.model_copy(update={"friction": 0.0, "gas_force": 0.0})
        f = damper_force(bare, np.array([-v_high, -knee, 0.0, knee, v_high]))
        return {
            "low_speed_compression": (f[3] - f[2]) / knee,
            "low_speed_rebound": (f[2] - f[1]) / knee,
            "high_speed_compression": (f[4] - f[3]) / (v_high - knee),
            "high_speed_rebound": (f[1] - f[0]) / (v_high - knee),
        }
    fw = to_four_way(damper)
    return {k: float(getattr(fw, k)) for k in
            ("low_speed_compression", "low_speed_rebound", "high_speed_compression", "high_speed_rebound")}


def corner_damping(damper: DamperSpec, spring_rate: float, sprung_mass: float, motion_ratio: float = 1.0,
                   unsprung_mass: float | None = None, tyre_rate: float | None = None,
                   table_knee: float = 0.05, table_high_velocity: float = 0.25) -> CornerDamping:
    """Critical damping, damping ratios and natural frequencies of one corner.

    Parameters
    ----------
    damper : DamperSpec
    spring_rate : float
        At the damper [N/m].
    sprung_mass : float
        Corner sprung mass [kg].
    motion_ratio : float, default 1
    unsprung_mass, tyre_rate : float, optional
        [kg], [N/m]; give both for the frequencies.
    table_knee, table_high_velocity : float
        For a table: the velocities [m/s] separating low and high speed and ending
        the high-speed range over which mean slopes are taken.

    Returns
    -------
    CornerDamping

    Notes
    -----
    The coefficients are the slopes of the law (for ``progressivity`` != 1, the
    secant ``c_ls`` at the knee). ``zeta = c / C_crit``, ``zeta_wheel = zeta / MR``.
    """
    require(spring_rate > 0, "spring_rate", spring_rate, "> 0 [N/m]")
    require(sprung_mass > 0, "sprung_mass", sprung_mass, "> 0 [kg]")
    require(motion_ratio > 0, "motion_ratio", motion_ratio, "> 0")
    coeffs = _coefficients(damper, table_knee, table_high_velocity)
    cc = float(critical_damping(spring_rate, sprung_mass))
    ccw = float(critical_damping_wheel(spring_rate, sprung_mass, motion_ratio))
    zeta = {k: c / cc for k, c in coeffs.items()}
    zeta_w = {k: float(damping_ratio_wheel(c, spring_rate, sprung_mass, motion_ratio)) for k, c in coeffs.items()}
    fb = fh = None
    if tyre_rate is not None:
        fb = float(body_frequency(spring_rate, sprung_mass, motion_ratio, tyre_rate))
        if unsprung_mass is not None:
            fh = float(wheel_hop_frequency(spring_rate, unsprung_mass, tyre_rate, motion_ratio))
    return CornerDamping(cc, ccw, float(motion_ratio), coeffs, zeta, zeta_w, fb, fh)


def nowlan_dual_rate(zeta_low: float, zeta_high: float, knee: float, e_d: float, spring_rate: float,
                     sprung_mass: float, motion_ratio: float = 1.0,
                     convention: Literal["damper", "wheel"] = "damper", progressivity: float = 1.0,
                     ) -> DualRateDamper:
    """Nowlan's inverse method: a dual-rate damper from target damping ratios.

    Parameters
    ----------
    zeta_low : float
        Target mean low-speed damping ratio [-] (> 0).
    zeta_high : float
        Target high-speed damping ratio [-] (>= 0).
    knee : float
        Knee velocity at the damper [m/s] (>= 0).
    e_d : float
        Asymmetry [-], -1 < e_d < 1: rebound ratio ``zeta_low (1 + e_d)``,
        compression ``zeta_low (1 - e_d)``.
    spring_rate : float
        At the damper [N/m].
    sprung_mass : float
        Corner sprung mass [kg].
    motion_ratio : float, default 1
    convention : {"damper", "wheel"}
        What the target ratios mean: the project's damper form (``C_crit = 2 sqrt(k
        m_s)`` at the damper) or Nowlan's wheel form (``c_w = 2 zeta w0 m_s`` with
        ``w0 = sqrt(k_w / m_s)``, then ``c = c_w MR^2``).

    Returns
    -------
    DualRateDamper
        Coefficients at the damper.

    Notes
    -----
    Nowlan eqs. (5)-(6): :math:`\\omega_0 = \\sqrt{K_B/m_B}`,
    :math:`C_B = 2 \\omega_0 m_B \\zeta`, in wheel rates; then ``c = C_crit zeta_low``,
    ``c_high = C_crit zeta_high`` with the ``C_crit`` of the chosen convention.
    """
    require(zeta_low > 0, "zeta_low", zeta_low, "> 0")
    require(zeta_high >= 0, "zeta_high", zeta_high, ">= 0")
    require(-1 < e_d < 1, "e_d", e_d, "between -1 and 1 (exclusive)")
    require(knee >= 0, "knee", knee, ">= 0 [m/s]")
    require(spring_rate > 0, "spring_rate", spring_rate, "> 0 [N/m]")
    require(sprung_mass > 0, "sprung_mass", sprung_mass, "> 0 [kg]")
    require(motion_ratio > 0, "motion_ratio", motion_ratio, "> 0")
    if convention == "damper":
        cc = float(critical_damping(spring_rate, sprung_mass))
    elif convention == "wheel":
        w0 = float(natural_frequency(wheel_rate(spring_rate, motion_ratio), sprung_mass))
        cc = 2.0 * w0 * sprung_mass * motion_ratio ** 2
    else:
        raise InputError(f"convention = {convention!r}: must be one of damper, wheel", field="convention")
    return DualRateDamper(c=zeta_low * cc, e_d=e_d, knee=knee, c_high=zeta_high * cc, progressivity=progressivity)


#: The physical (wheel) damping ratio [-] of a coefficient at the damper [N s/m]: the
#: same quantity as :func:`damping_ratio_wheel` (``c / critical_damping_physical``), one
#: implementation under the name the convention tables use.
damping_ratio_physical = damping_ratio_wheel
