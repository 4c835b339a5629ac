"""Pacejka's Magic Formula, MF 5.2 and MF 6.1, steady-state forces from a property file.

Vectorised NumPy over arrays of (Fz, alpha, kappa, gamma) that broadcast together.
Axes and signs are those of the property file: the TYDEX / ISO-W contact axes of
MF-Tyre (x forward along the wheel heading, y to the left, z up; slip angle
``alpha = -atan(Vcy/|Vcx|)`` ... as defined by the file, i.e. with the usual fits
(``PKY1 < 0``) a positive ``alpha`` gives a *negative* Fy), longitudinal slip
``kappa = -(Vcx - Re Omega)/|Vcx|`` (positive when driving), inclination ``gamma``
positive with the top of the wheel to the right (ISO). Loads Fz >= 0 (negative
loads are taken as 0: a wheel off the ground gives no force).

Implemented, each from the published formulation (equation numbers of Pacejka,
*Tire and Vehicle Dynamics*, 3rd ed., 2012, section 4.3.2, which is MF 6.1; MF 5.2
as in its 2nd ed., 2006, section 4.3.2, and the PAC2002 documentation):

* load dependence ``Fz0' = FNOMIN LFZO``, ``dfz = (Fz - Fz0')/Fz0'`` (4.E1, 4.E2a);
* MF 6.1 pressure terms ``dpi = (p - NOMPRES)/NOMPRES`` (4.E2b) in the friction,
  slip and cornering stiffness and camber stiffness (PPX*, PPY*); MF 5.2 has none;
* pure longitudinal force Fx0 (4.E9-4.E18), pure lateral force Fy0 (4.E19-4.E30),
  including camber (MF 6.1: camber stiffness Kyγ0 through the shift SHy, PDY3, PEY5,
  PKY3/PKY5, with ``gamma* = gamma`` as TNO's MF-Tyre and MFeval use it -- the book's
  ``sin gamma`` belongs to its large-angle "alpha*" variant; MF 5.2: ``gamma_y = gamma LGAY``,
  PHY3, PVY3/4, PDY3, PKY3);
* combined slip by the weighting functions of the same version, Gxα (4.E54-4.E57)
  and Gyκ with the κ-induced side force SVyκ (4.E58-4.E67);
* the λ scaling factors; the digressive friction factor of the vertical shifts
  ``λ'μ = Aμ λ*μ / (1 + (Aμ - 1) λ*μ)`` (4.E8) with ``Aμ = 1``, so ``λ'μ = λμ`` (the book
  suggests 10; MFeval found 1 to match the TNO solver, and it is used here so that the
  two agree; it matters only when LMUX/LMUY differ from 1);
* relaxation lengths (:func:`relaxation_lengths`).

Not implemented, stated: turn slip (all ζ factors = 1, the MF 6.1 equations at
zero spin, as MFeval with turn slip off); the speed dependence of friction
(``LMUV``; forces are those at the file's reference speed); low-speed
(``VXLOW``) reductions and the input ranges of the file (FZMIN/FZMAX,
ALPMIN/ALPMAX, ...) which are reported by ``tyre show`` but not clipped; moments
(Mx, My, Mz) and the rolling radius. MF 6.2 files (FITTYP 62) use the MF 6.1 force
equations (6.2 changes moments, turn slip and the effective rolling radius).

References
----------
.. [1] H. B. Pacejka, *Tire and Vehicle Dynamics*, 3rd ed., Butterworth-Heinemann,
   2012, section 4.3.2 and appendix 3.
.. [2] H. B. Pacejka, *Tire and Vehicle Dynamics*, 2nd ed., 2006, section 4.3.2 (MF 5.2).
.. [3] M. Furlan, *MFeval* (MATLAB toolbox evaluating MF 5.2/6.1/6.2 property files), 2016-2020:
   the case structure of MF 5.2 vs 6.1 followed here.
"""

from __future__ import annotations

import numpy as np

from damperopt.models.tir import TyreProperties

__all__ = ["fx0", "fy0", "forces", "slip_stiffness", "cornering_stiffness", "camber_stiffness", "show_document",
           "pack_lateral", "lateral_packed", "lateral_packed_stiffness", "PACK_LATERAL",
           "peak_mu", "relaxation_lengths", "DEFAULT_RELAXATION_LENGTH", "EPS"]

#: The small numbers that keep B = K/(C D) finite at Fz = 0 (as MFeval's epsilon).
EPS = 1e-6
#: Constant of the digressive friction factor (Pacejka 3rd ed. eq. 4.E8): 1, as the TNO
#: solver (per MFeval's comparison); the book suggests 10.
A_MU = 1.0
#: Relaxation length [m] used when the file gives neither PTX/PTY (MF 5.2) nor
#: LONGITUDINAL/LATERAL_STIFFNESS (MF 6.1): 0, no lag, as the simplified model's default.
DEFAULT_RELAXATION_LENGTH = 0.0


def _is61(tyre: TyreProperties) -> bool:
    return tyre.version != "5.2"


def _coef(tyre: TyreProperties) -> dict[str, float]:
    # TyreProperties is frozen; cache the flat coefficient table on it.
    c = tyre.__dict__.get("_mf_coef")
    if c is None:
        c = tyre.coefficients()
        object.__setattr__(tyre, "_mf_coef", c)
    return c


def _basic(tyre, fz, pressure):
    p = _coef(tyre)
    fz = np.maximum(np.asarray(fz, float), 0.0)
    fz0 = p["FNOMIN"] * p["LFZO"]
    dfz = (fz - fz0) / fz0
    if _is61(tyre) and p["NOMPRES"] > 0:
        pr = p["INFLPRES"] if pressure is None else pressure
        dpi = (np.asarray(pr, float) - p["NOMPRES"]) / p["NOMPRES"]
    else:
        dpi = 0.0
    return p, fz, fz0, dfz, dpi


def _lmu_prime(lmu):
    return A_MU * lmu / (1.0 + (A_MU - 1.0) * lmu)


def _mf(B, C, D, E, x):
    bx = B * x
    return D * np.sin(C * np.arctan(bx - E * (bx - np.arctan(bx))))


def _signp(x):
    """sign with sign(0) = +1 (MFeval's convention, so that eps terms never cancel)."""
    return np.where(np.asarray(x) >= 0, 1.0, -1.0)


# ---------------------------------------------------------------- longitudinal
def _fx0_parts(tyre, fz, kappa, gamma, pressure):
    p, fz, fz0, dfz, dpi = _basic(tyre, fz, pressure)
    kappa = np.asarray(kappa, float)
    gamma = np.asarray(gamma, float)
    shx = (p["PHX1"] + p["PHX2"] * dfz) * p["LHX"]
    kx = kappa + shx
    cx = p["PCX1"] * p["LCX"]
    if _is61(tyre):
        gx = gamma
        mux = ((p["PDX1"] + p["PDX2"] * dfz) * (1 + p["PPX3"] * dpi + p["PPX4"] * dpi ** 2)
               * (1 - p["PDX3"] * gx ** 2) * p["LMUX"])
        kxk = (fz * (p["PKX1"] + p["PKX2"] * dfz) * np.exp(p["PKX3"] * dfz)
               * (1 + p["PPX1"] * dpi + p["PPX2"] * dpi ** 2) * p["LKX"])
        svx = fz * (p["PVX1"] + p["PVX2"] * dfz) * p["LVX"] * _lmu_prime(p["LMUX"])
    else:
        gx = gamma * p["LGAX"]
        mux = (p["PDX1"] + p["PDX2"] * dfz) * (1 - p["PDX3"] * gx ** 2) * p["LMUX"]
        kxk = fz * (p["PKX1"] + p["PKX2"] * dfz) * np.exp(p["PKX3"] * dfz) * p["LKX"]
        svx = fz * (p["PVX1"] + p["PVX2"] * dfz) * p["LVX"] * p["LMUX"]
    dx = mux * fz
    ex = np.minimum((p["PEX1"] + p["PEX2"] * dfz + p["PEX3"] * dfz ** 2) * (1 - p["PEX4"] * np.sign(kx))
                    * p["LEX"], 1.0)
    bx = kxk / (cx * dx + EPS * _signp(cx * dx))
    return _mf(bx, cx, dx, ex, kx) + svx, mux, kxk


def fx0(tyre: TyreProperties, fz, kappa, gamma=0.0, pressure=None):
    """Pure longitudinal force Fx0 [N] (no side slip).

    Parameters
    ----------
    tyre : TyreProperties
    fz : array_like
        Vertical load [N] (>= 0; negative taken as 0).
    kappa : array_like
        Longitudinal slip ratio [-].
    gamma : array_like, optional
        Inclination (camber) angle [rad].
    pressure : array_like, optional
        Inflation pressure [Pa] (MF 6.1 only); default INFLPRES of the file.
    """
    return _fx0_parts(tyre, fz, kappa, gamma, pressure)[0]


def slip_stiffness(tyre: TyreProperties, fz, pressure=None):
    """Longitudinal slip stiffness Kxκ = dFx0/dκ at κ = -SHx [N] (4.E15)."""
    return _fx0_parts(tyre, fz, 0.0, 0.0, pressure)[2]


# ---------------------------------------------------------------- lateral
def _fy0_parts(tyre, fz, alpha, gamma, pressure):
    p, fz, fz0, dfz, dpi = _basic(tyre, fz, pressure)
    alpha = np.asarray(alpha, float)
    gamma = np.asarray(gamma, float)
    cy = p["PCY1"] * p["LCY"]
    if _is61(tyre):
        gs = gamma
        lmu_p = _lmu_prime(p["LMUY"])
        svyg = fz * (p["PVY3"] + p["PVY4"] * dfz) * gs * p["LKYC"] * lmu_p
        svy = fz * (p["PVY1"] + p["PVY2"] * dfz) * p["LVY"] * lmu_p + svyg
        kya = (p["PKY1"] * fz0 * (1 + p["PPY1"] * dpi) * (1 - p["PKY3"] * np.abs(gs))
               * np.sin(p["PKY4"] * np.arctan(fz / ((p["PKY2"] + p["PKY5"] * gs ** 2) * (1 + p["PPY2"] * dpi) * fz0)))
               * p["LKY"])
        kyg0 = fz * (p["PKY6"] + p["PKY7"] * dfz) * (1 + p["PPY5"] * dpi) * p["LKYC"]
        shy = (p["PHY1"] + p["PHY2"] * dfz) * p["LHY"] + (kyg0 * gs - svyg) / (kya + EPS * _signp(kya))
        ay = alpha + shy
        muy = ((p["PDY1"] + p["PDY2"] * dfz) * (1 + p["PPY3"] * dpi + p["PPY4"] * dpi ** 2)
               * (1 - p["PDY3"] * gs ** 2) * p["LMUY"])
        ey = np.minimum((p["PEY1"] + p["PEY2"] * dfz) * (1 + p["PEY5"] * gs ** 2 - (p["PEY3"] + p["PEY4"] * gs)
                                                          * np.sign(ay)) * p["LEY"], 1.0)
    else:
        gs = gamma * p["LGAY"]
        kya = (p["PKY1"] * fz0 * np.sin(2 * np.arctan(fz / (p["PKY2"] * fz0))) * (1 - p["PKY3"] * np.abs(gs))
               * p["LKY"])
        kyg0 = None
        shy = (p["PHY1"] + p["PHY2"] * dfz) * p["LHY"] + p["PHY3"] * gs
        svy = fz * (p["PVY1"] + p["PVY2"] * dfz + (p["PVY3"] + p["PVY4"] * dfz) * gs) * p["LVY"] * p["LMUY"]
        ay = alpha + shy
        muy = (p["PDY1"] + p["PDY2"] * dfz) * (1 - p["PDY3"] * gs ** 2) * p["LMUY"]
        ey = np.minimum((p["PEY1"] + p["PEY2"] * dfz) * (1 - (p["PEY3"] + p["PEY4"] * gs) * np.sign(ay))
                        * p["LEY"], 1.0)
    dy = muy * fz
    by = kya / (cy * dy + EPS * _signp(cy * dy))
    return _mf(by, cy, dy, ey, ay) + svy, muy, kya, kyg0, gs


def fy0(tyre: TyreProperties, fz, alpha, gamma=0.0, pressure=None):
    """Pure lateral force Fy0 [N] (no longitudinal slip).

    Parameters
    ----------
    tyre : TyreProperties
    fz : array_like
        Vertical load [N].
    alpha : array_like
        Slip angle [rad] (file's sign convention, see the module docstring).
    gamma : array_like, optional
        Inclination angle [rad].
    pressure : array_like, optional
        Inflation pressure [Pa] (MF 6.1 only).
    """
    return _fy0_parts(tyre, fz, alpha, gamma, pressure)[0]


def cornering_stiffness(tyre: TyreProperties, fz, gamma=0.0, pressure=None):
    """Cornering stiffness Kyα [N/rad] (MF 5.2: 4.E25 of the 2nd ed.; MF 6.1: 4.E25 of the 3rd).

    Sign as the file (negative for the usual ISO-W fits). MF 5.2:
    ``PKY1 Fz0' sin(2 atan(Fz / (PKY2 Fz0'))) (1 - PKY3 |γy|) LKY``.
    """
    return _fy0_parts(tyre, fz, 0.0, gamma, pressure)[2]


def camber_stiffness(tyre: TyreProperties, fz, pressure=None):
    """dFy/dγ at α = γ = 0 [N/rad].

    MF 6.1: ``Kyγ0 = Fz (PKY6 + PKY7 dfz)(1 + PPY5 dpi) LKYC`` (4.E30), plus the slope of
    the α-shift ``PHY*`` terms, none at γ = 0. MF 5.2: ``Kyα PHY3 LGAY + Fz (PVY3 + PVY4 dfz)
    LGAY LVY LMUY`` (the camber shift and camber side force at small slip).
    """
    p, fz_, fz0, dfz, dpi = _basic(tyre, fz, pressure)
    if _is61(tyre):
        return _fy0_parts(tyre, fz, 0.0, 0.0, pressure)[3]
    kya = cornering_stiffness(tyre, fz, 0.0, pressure)
    return kya * p["PHY3"] * p["LGAY"] + fz_ * (p["PVY3"] + p["PVY4"] * dfz) * p["LGAY"] * p["LVY"] * p["LMUY"]


# ---------------------------------------------------------------- combined slip
def forces(tyre: TyreProperties, fz, alpha=0.0, kappa=0.0, gamma=0.0, pressure=None, combined: bool = True):
    """Longitudinal and lateral force (Fx, Fy) [N] under combined slip.

    ``Fx = Gxα Fx0``, ``Fy = Gyκ Fy0 + SVyκ`` with the weighting functions of the
    file's version (Pacejka 3rd ed. 4.E50-4.E67; MF 5.2 without the RBX3/RBY4
    camber terms and with ``γy = γ LGAY``). With ``combined=False`` the pure-slip forces
    Fx0(κ) and Fy0(α) are returned (the ``USE_MODE = 3`` of MF-Tyre).

    Parameters
    ----------
    tyre : TyreProperties
    fz, alpha, kappa, gamma : array_like
        Load [N], slip angle [rad], slip ratio [-], inclination [rad]; broadcast together.
    pressure : array_like, optional
        Inflation pressure [Pa] (MF 6.1 only).
    combined : bool, optional

    Returns
    -------
    fx, fy : ndarray
    """
    fx_0, mux, _ = _fx0_parts(tyre, fz, kappa, gamma, pressure)
    fy_0, muy, _, _, gs = _fy0_parts(tyre, fz, alpha, gamma, pressure)
    if not combined:
        return np.broadcast_arrays(fx_0, fy_0)
    p, fz_, fz0, dfz, dpi = _basic(tyre, fz, pressure)
    alpha = np.asarray(alpha, float)
    kappa = np.asarray(kappa, float)
    gamma = np.asarray(gamma, float)
    rbx3 = p["RBX3"] if _is61(tyre) else 0.0
    rby4 = p["RBY4"] if _is61(tyre) else 0.0
    gx = gamma if _is61(tyre) else gamma * p["LGAX"]

    # Fx: weighting by side slip (4.E50-4.E57)
    cxa = p["RCX1"]
    exa = np.minimum(p["REX1"] + p["REX2"] * dfz, 1.0)
    shxa = p["RHX1"]
    bxa = (p["RBX1"] + rbx3 * gx ** 2) * np.cos(np.arctan(p["RBX2"] * kappa)) * p["LXAL"]
    gxa0 = _mf_cos(bxa, cxa, exa, shxa)
    gxa = _mf_cos(bxa, cxa, exa, alpha + shxa) / gxa0
    fx = gxa * fx_0

    # Fy: weighting by longitudinal slip and the kappa-induced side force (4.E58-4.E67)
    dvyk = muy * fz_ * (p["RVY1"] + p["RVY2"] * dfz + p["RVY3"] * gs) * np.cos(np.arctan(p["RVY4"] * alpha))
    svyk = dvyk * np.sin(p["RVY5"] * np.arctan(p["RVY6"] * kappa)) * p["LVYKA"]
    shyk = p["RHY1"] + p["RHY2"] * dfz
    eyk = np.minimum(p["REY1"] + p["REY2"] * dfz, 1.0)
    cyk = p["RCY1"]
    byk = (p["RBY1"] + rby4 * gs ** 2) * np.cos(np.arctan(p["RBY2"] * (alpha - p["RBY3"]))) * p["LYKA"]
    gyk0 = _mf_cos(byk, cyk, eyk, shyk)
    gyk = _mf_cos(byk, cyk, eyk, kappa + shyk) / gyk0
    fy = gyk * fy_0 + svyk
    return np.broadcast_arrays(fx, fy)


def _mf_cos(B, C, E, x):
    bx = B * x
    return np.cos(C * np.arctan(bx - E * (bx - np.arctan(bx))))


# ---------------------------------------------------------------- summaries
def peak_mu(tyre: TyreProperties, fz, gamma=0.0, direction: str = "lateral", pressure=None):
    """Largest |F| / Fz of the pure-slip curve at each load [-] (found numerically).

    The maximum of |Fy0(α)| over |α| <= 30 deg (``direction="lateral"``) or of
    |Fx0(κ)| over |κ| <= 1 (``"longitudinal"``), both signs, refined by a golden
    search to 1e-6 of the slip range. With zero shifts this is ``μ = D / Fz``.
    """
    fz = np.atleast_1d(np.asarray(fz, float))
    if direction == "lateral":
        lim, f = np.radians(30.0), lambda s, z: fy0(tyre, z, s, gamma, pressure)
    elif direction == "longitudinal":
        lim, f = 1.0, lambda s, z: fx0(tyre, z, s, gamma, pressure)
    else:
        raise ValueError(f"direction = {direction!r}: must be 'lateral' or 'longitudinal'")
    grid = np.linspace(-lim, lim, 1201)
    vals = np.abs(f(grid[None, :], fz[:, None]))
    i = np.argmax(vals, axis=1)
    h = grid[1] - grid[0]
    lo = np.maximum(grid[i] - h, -lim)
    hi = np.minimum(grid[i] + h, lim)
    g = (np.sqrt(5) - 1) / 2
    for _ in range(40):
        a = hi - g * (hi - lo)
        b = lo + g * (hi - lo)
        fa, fb = np.abs(f(a, fz)), np.abs(f(b, fz))
        lo = np.where(fa > fb, lo, a)
        hi = np.where(fa > fb, b, hi)
    best = np.maximum(np.abs(f(0.5 * (lo + hi), fz)), vals.max(axis=1))
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(fz > 0, best / fz, 0.0)


def relaxation_lengths(tyre: TyreProperties, fz, gamma=0.0, pressure=None):
    """Longitudinal and lateral relaxation lengths (σκ, σα) [m].

    MF 5.2 (PAC2002, Pacejka 2nd ed. 7.2): ``σκ = Fz (PTX1 + PTX2 dfz) exp(-PTX3 dfz) R0/Fz0' LSGKP``,
    ``σα = PTY1 sin(2 atan(Fz/(PTY2 Fz0'))) (1 - PKY3 |γy|) R0 LFZO LSGAL``.
    MF 6.1 (3rd ed. 7.2, MF-Tyre 6.1): from the carcass stiffnesses, ``σκ = Kxκ / Cx``,
    ``σα = |Kyα| / Cy`` with ``Cx = LONGITUDINAL_STIFFNESS (1 + PCFX3 dpi)``,
    ``Cy = LATERAL_STIFFNESS (1 + PCFY3 dpi)`` (the deflection terms PCFX1/2, PCFY1/2 at zero
    deflection). When the file gives neither, :data:`DEFAULT_RELAXATION_LENGTH`.
    """
    p, fz_, fz0, dfz, dpi = _basic(tyre, fz, pressure)
    r0 = p["UNLOADED_RADIUS"]
    d = DEFAULT_RELAXATION_LENGTH
    if _is61(tyre):
        kxk = np.abs(slip_stiffness(tyre, fz, pressure))
        kya = np.abs(cornering_stiffness(tyre, fz, gamma, pressure))
        cx = p["LONGITUDINAL_STIFFNESS"] * (1 + p["PCFX3"] * dpi)
        cy = p["LATERAL_STIFFNESS"] * (1 + p["PCFY3"] * dpi)
        sk = kxk / cx if p["LONGITUDINAL_STIFFNESS"] > 0 else np.full_like(fz_, d)
        sa = kya / cy if p["LATERAL_STIFFNESS"] > 0 else np.full_like(fz_, d)
    else:
        gy = np.asarray(gamma, float) * p["LGAY"]
        sk = (fz_ * (p["PTX1"] + p["PTX2"] * dfz) * np.exp(-p["PTX3"] * dfz) * r0 / fz0 * p["LSGKP"]
              if p["PTX1"] else np.full_like(fz_, d))
        sa = (p["PTY1"] * np.sin(2 * np.arctan(fz_ / (p["PTY2"] * fz0))) * (1 - p["PKY3"] * np.abs(gy)) * r0
              * p["LFZO"] * p["LSGAL"] if p["PTY1"] and p["PTY2"] else np.full_like(fz_, d))
    return np.broadcast_arrays(np.asarray(sk, float), np.asarray(sa, float))


# ---------------------------------------------------------------- the `tyre show` document
#: Default points of ``tyre show`` (slip angle [deg], slip ratio [-]).
DEFAULT_SLIP_ANGLES_DEG = (-12.0, -8.0, -6.0, -4.0, -2.0, -1.0, 0.0, 1.0, 2.0, 4.0, 6.0, 8.0, 12.0)
DEFAULT_SLIP_RATIOS = (-0.2, -0.1, -0.05, -0.02, 0.0, 0.02, 0.05, 0.1, 0.2)
#: The three loads of ``tyre show``, as multiples of the central load.
LOAD_FACTORS = (0.5, 1.0, 1.5)

AXES_NOTE = ("ISO-W (TYDEX W-axis) contact axes, as the property file assumes: x forward along the wheel "
             "heading, y to the left, z up; slip angle and slip ratio as the file defines them (kappa > 0 "
             "driving gives Fx > 0; with this file's cornering stiffness a positive slip angle gives {fy_sign} Fy); "
             "camber gamma > 0 is the inclination of the ISO-W y axis (top of the wheel to the right); "
             "forces at the file's reference speed, turn slip ignored")


def show_document(tyre: TyreProperties, load: float | None = None, camber_deg: float = 0.0,
                  slip_angles_deg=DEFAULT_SLIP_ANGLES_DEG, slip_ratios=DEFAULT_SLIP_RATIOS) -> dict:
    """The JSON document of ``damperopt tyre show`` (SI, JSON-ready).

    Parameters
    ----------
    tyre : TyreProperties
    load : float, optional
        Central load [N] (default FNOMIN); the document has the loads
        :data:`LOAD_FACTORS` x ``load``.
    camber_deg : float, optional
        Inclination angle [deg].
    slip_angles_deg, slip_ratios : sequence of float
        Points of the pure-slip curves Fy(alpha) [deg] and Fx(kappa) [-].

    Returns
    -------
    dict
        File facts, the axes note, and per load: ``slip_angle_deg`` with ``fy_N``,
        ``slip_ratio`` with ``fx_N``, ``cornering_stiffness_N_per_rad``,
        ``slip_stiffness_N``, ``camber_stiffness_N_per_rad``, ``peak_mu`` (lateral),
        ``peak_mu_longitudinal`` and the relaxation lengths.
    """
    from damperopt.errors import InputError

    centre = tyre.nominal_load if load is None else float(load)
    if not (np.isfinite(centre) and centre > 0):
        raise InputError(f"load = {load!r}: must be a finite load > 0 [N]", field="load")
    if not np.isfinite(camber_deg) or abs(camber_deg) > 30:
        raise InputError(f"camber = {camber_deg!r}: must be within -30..30 deg", field="camber")
    sa = np.asarray(slip_angles_deg, float)
    sr = np.asarray(slip_ratios, float)
    if sa.size == 0 or not np.all(np.isfinite(sa)) or np.any(np.abs(sa) > 90):
        raise InputError(f"slip-angles = {list(slip_angles_deg)}: must be finite angles within -90..90 deg",
                         field="slip_angles")
    if sr.size == 0 or not np.all(np.isfinite(sr)) or np.any(np.abs(sr) > 1):
        raise InputError(f"slip-ratios = {list(slip_ratios)}: must be finite ratios within -1..1",
                         field="slip_ratios")
    g = np.radians(camber_deg)
    loads = []
    for fz in (f * centre for f in LOAD_FACTORS):
        sk, sa_len = relaxation_lengths(tyre, fz, g)
        loads.append({
            "fz_N": float(fz),
            "slip_angle_deg": [float(x) for x in sa],
            "fy_N": [float(x) for x in fy0(tyre, fz, np.radians(sa), g)],
            "slip_ratio": [float(x) for x in sr],
            "fx_N": [float(x) for x in fx0(tyre, fz, sr, g)],
            "cornering_stiffness_N_per_rad": float(cornering_stiffness(tyre, fz, g)),
            "slip_stiffness_N": float(slip_stiffness(tyre, fz)),
            "camber_stiffness_N_per_rad": float(camber_stiffness(tyre, fz)),
            "peak_mu": float(peak_mu(tyre, fz, g)[0]),
            "peak_mu_longitudinal": float(peak_mu(tyre, fz, g, "longitudinal")[0]),
            "relaxation_length_longitudinal_m": float(sk),
            "relaxation_length_lateral_m": float(sa_len),
        })
    kya = cornering_stiffness(tyre, tyre.nominal_load)
    return {
        "file": tyre.source,
        "fittyp": tyre.fittyp,
        "magic_formula_version": tyre.version,
        "tyre_side": tyre.tyre_side,
        "axes": AXES_NOTE.format(fy_sign="a negative" if kya < 0 else "a positive"),
        "nominal_load_N": tyre.nominal_load,
        "unloaded_radius_m": tyre.unloaded_radius,
        "vertical_stiffness_N_per_m": tyre.vertical_stiffness,
        "camber_deg": float(camber_deg),
        "pressure_Pa": tyre.coefficients()["INFLPRES"] or None,
        "notes": list(tyre.notes),
        "unknown_keys": list(tyre.unknown),
        "loads": loads,
    }


# ---------------------------------------------------------------- packed pure lateral force (compiled loops)
#: Layout of :func:`pack_lateral`: the pure lateral force at zero camber and zero longitudinal
#: slip, reduced to 16 numbers per wheel, for the compiled time loop of the vehicle models.
PACK_LATERAL = ("model", "side", "fz0", "kya_a", "pky4", "kya_q", "shy1", "shy2", "svy1", "svy2",
                "mu1", "mu2", "ey1", "ey2", "ey3", "cy")


def pack_lateral(tyre: TyreProperties, side: float = 1.0, pressure=None) -> np.ndarray:
    """Coefficients of :func:`lateral_packed` for one wheel (16 numbers, :data:`PACK_LATERAL`).

    Parameters
    ----------
    tyre : TyreProperties
    side : float
        +1 for a wheel on the side the file was measured on (TYRESIDE; 'Left' when the file
        does not say), -1 for the other side (the characteristic is mirrored:
        ``Fy(alpha) -> -Fy(-alpha)``, as MF-Tyre does for a tyre mounted on the other side).
    pressure : float, optional
        Inflation pressure [Pa] (MF 6.1; default INFLPRES).

    Notes
    -----
    At gamma = 0 and kappa = 0 both versions reduce to
    ``Kya = A sin(P4 atan(Fz / Q))``, ``SHy = h1 + h2 dfz``, ``SVy = Fz (v1 + v2 dfz)``,
    ``mu_y = m1 + m2 dfz``, ``Ey = (e1 + e2 dfz)(1 - e3 sgn(alpha_y)) <= 1``, ``Cy``, with
    MF 5.2's ``P4 = 2`` and no pressure terms (tested equal to :func:`fy0`).
    """
    p = _coef(tyre)
    fz0 = p["FNOMIN"] * p["LFZO"]
    if _is61(tyre):
        dpi = (p["INFLPRES"] if pressure is None else float(pressure)) - p["NOMPRES"]
        dpi = dpi / p["NOMPRES"] if p["NOMPRES"] > 0 else 0.0
        a = p["PKY1"] * fz0 * (1 + p["PPY1"] * dpi) * p["LKY"]
        p4, q = p["PKY4"], p["PKY2"] * (1 + p["PPY2"] * dpi) * fz0
        pmu = 1 + p["PPY3"] * dpi + p["PPY4"] * dpi ** 2
        code = 2.0
    else:
        a, p4, q, pmu, code = p["PKY1"] * fz0 * p["LKY"], 2.0, p["PKY2"] * fz0, 1.0, 1.0
    lv = p["LVY"] * _lmu_prime(p["LMUY"])
    return np.array([code, float(side), fz0, a, p4, q, p["PHY1"] * p["LHY"], p["PHY2"] * p["LHY"],
                     p["PVY1"] * lv, p["PVY2"] * lv, p["PDY1"] * pmu * p["LMUY"], p["PDY2"] * pmu * p["LMUY"],
                     p["PEY1"] * p["LEY"], p["PEY2"] * p["LEY"], p["PEY3"], p["PCY1"] * p["LCY"]])


def lateral_packed(c, alpha, fz):
    """Lateral force [N] in the *vehicle* convention from :func:`pack_lateral` coefficients.

    ``alpha`` [rad] positive gives a positive (leftward) force for a fit with negative
    cornering stiffness, as :mod:`models.tyres` (``alpha = delta - (v + x r)/u``): the ISO-W
    slip angle of the file is ``-alpha``; with ``s`` = ``side``, ``Fy = s Fy0_file(-s alpha)``.
    Plain NumPy operations, so that the compiled loop (numba) runs this same function on
    scalars; ``c`` is (..., 16) and broadcasts with ``alpha`` and ``fz``.

    The compiled loop (:mod:`models._compiled`) inlines this function and numba caches the
    loop on disk keyed by *that* file only: after editing this function, delete
    ``models/__pycache__/_compiled.*.nbi`` / ``.nbc`` (a fresh clone, as in CI, has none).
    ``tests/models/test_tir_full_car.py`` compares the loop's forces with :func:`fy0` and
    fails on a stale cache.
    """
    s = c[..., 1]
    fz0 = c[..., 2]
    fzc = np.maximum(fz, 0.0)
    dfz = (fzc - fz0) / fz0
    kya = c[..., 3] * np.sin(c[..., 4] * np.arctan(fzc / c[..., 5]))
    ay = -s * alpha + c[..., 6] + c[..., 7] * dfz
    svy = fzc * (c[..., 8] + c[..., 9] * dfz)
    dy = (c[..., 10] + c[..., 11] * dfz) * fzc
    ey = np.minimum((c[..., 12] + c[..., 13] * dfz) * (1.0 - c[..., 14] * np.sign(ay)), 1.0)
    cd = c[..., 15] * dy
    by = kya / (cd + EPS * np.where(cd >= 0.0, 1.0, -1.0))
    bx = by * ay
    return s * (dy * np.sin(c[..., 15] * np.arctan(bx - ey * (bx - np.arctan(bx)))) + svy)


def lateral_packed_stiffness(c, fz):
    """``dFy/dalpha`` at alpha = 0 in the vehicle convention [N/rad] (``-Kya``, positive for usual fits).

    The slope of the curve at its own origin (alpha_y = 0), i.e. the cornering stiffness the
    linear bicycle model uses; the MF curve at alpha = 0 differs from it by the shifts SHy, SVy.
    """
    fzc = np.maximum(np.asarray(fz, float), 0.0)
    return -c[..., 3] * np.sin(c[..., 4] * np.arctan(fzc / c[..., 5]))
