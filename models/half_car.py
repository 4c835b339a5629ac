"""Half car: pitch-plane model of one side of the car (4 DOF).

Body heave ``z`` (up) at the CG and pitch ``theta`` (positive nose *down*, so the
front body point moves by ``z - a theta`` and the rear by ``z + b theta``), a front
and a rear corner. The body carries half the sprung mass and half the pitch
inertia; ``a = (1 - wdf) wb`` and ``b = wdf wb`` are the CG-to-axle distances.
Built on :mod:`models.ride`; the rear wheel sees the front input wheelbase/speed later.

Optional aero: the side's downforce ``F = q ClA / 2`` (``q = rho v^2 / 2``), split
``balance`` / ``1 - balance``, adds to the static loads, and its ride-height
derivatives enter the state matrix (Nowlan's aero derivatives) with the ride
height at each axle ``rh_i = rh_i0 + (body displacement at the axle above the
road)``, i.e. ``rh_f = rh_f0 + (z - a theta)``, ``rh_r = rh_r0 + (z + b theta)``
(Nowlan writes the same with z and theta positive the other way).

References
----------
.. [1] D. Nowlan, "Race Car Damping" part 4: bicycle model with aero derivatives.
.. [2] Half-car (4-DOF) model with externally valved ("smart") dampers, MSc thesis
   (docs/references.md), chapter 3.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from damperopt.models.ride import G_ACC, RideModel, check_physical
from damperopt.errors import InputError

__all__ = ["AeroDerivatives", "half_car", "aero_forces"]


@dataclass(frozen=True)
class AeroDerivatives:
    """Downforce coefficient and its ride-height derivatives for one side.

    Attributes
    ----------
    cl_a : float
        Downforce coefficient x area of the whole car [m^2] (positive = downforce).
    balance_front : float
        Share of downforce on the front axle [-].
    dcla_drh_front, dcla_drh_rear : float
        d(ClA)/d(ride height) at each axle [m^2/m] (negative: more downforce lower).
    dbalance_drh_front, dbalance_drh_rear : float
        d(balance)/d(ride height) [1/m].
    air_density : float
        [kg/m^3]
    """

    cl_a: float = 0.0
    balance_front: float = 0.5
    dcla_drh_front: float = 0.0
    dcla_drh_rear: float = 0.0
    dbalance_drh_front: float = 0.0
    dbalance_drh_rear: float = 0.0
    air_density: float = 1.225


def aero_forces(aero: AeroDerivatives, speed, drh_front=0.0, drh_rear=0.0):
    """Downforce on one side at each axle [N], linearised in ride height.

    Returns
    -------
    (F_front, F_rear) : float or ndarray
        ``q/2 * ClA(rh) * balance(rh)`` and ``q/2 * ClA(rh) * (1 - balance(rh))`` with
        ClA and balance to first order in the ride-height changes [m].
    """
    q = 0.25 * aero.air_density * np.asarray(speed, float) ** 2  # half of 0.5 rho v^2: one side
    cla = aero.cl_a + aero.dcla_drh_front * drh_front + aero.dcla_drh_rear * drh_rear
    bal = aero.balance_front + aero.dbalance_drh_front * drh_front + aero.dbalance_drh_rear * drh_rear
    return q * cla * bal, q * cla * (1.0 - bal)


def _col(*arrays):
    arrs = np.broadcast_arrays(*[np.atleast_1d(np.asarray(a, float)) for a in arrays])
    return [a.reshape(-1, 1) for a in arrs]


def half_car(body_mass, pitch_inertia, a, b, front: dict, rear: dict, damper=None,
             aero: AeroDerivatives | None = None, speed: float = 0.0, g: float = G_ACC) -> RideModel:
    """Batched half-car parameters.

    Parameters
    ----------
    body_mass : array_like (batch,)
        Sprung mass of the modelled side (half the car's) [kg].
    pitch_inertia : array_like
        Pitch inertia of that mass about its CG (half the car's) [kg m^2].
    a, b : array_like
        CG to front and rear axle [m].
    front, rear : dict
        Corner parameters (arrays or floats): ``unsprung_mass`` [kg], ``spring_rate``
        (at the damper) [N/m], ``motion_ratio`` [-], ``damping`` (linear part, at the
        damper) [N s/m], ``tyre_rate`` [N/m], optional ``tyre_damping`` [N s/m],
        ``inertance`` [kg], ``bump_stop_gap`` [m], ``bump_stop_rate`` [N/m].
    damper : object, optional
        Damper law over the flattened ``(batch*2,)`` corners, front then rear of
        each member (C order); None for linear dampers.
    aero : AeroDerivatives, optional
    speed : float
        [m/s], for the aero load.

    Returns
    -------
    RideModel
    """
    m, I, a, b = _col(body_mass, pitch_inertia, a, b)
    nb = m.shape[0]
    keys = ("unsprung_mass", "spring_rate", "motion_ratio", "damping", "tyre_rate", "tyre_damping",
            "inertance", "bump_stop_gap", "bump_stop_rate")
    defaults = {"tyre_damping": 0.0, "inertance": 0.0, "bump_stop_gap": np.inf, "bump_stop_rate": 0.0}
    par = {}
    for k in keys:
        vals = []
        for name, corner in (("front", front), ("rear", rear)):
            if k not in corner and k not in defaults:
                raise InputError(f"{name}.{k}: required field is missing", field=f"{name}.{k}")
            vals.append(np.broadcast_to(np.asarray(corner.get(k, defaults.get(k)), float), (nb,)))
        par[k] = np.stack(vals, axis=-1)
    for name, arr, allowed in (("sprung_mass", m, "> 0 [kg]"), ("inertia.pitch", I, "> 0 [kg m^2]"),
                               ("a (CG to front axle)", a, "> 0 [m]"), ("b (CG to rear axle)", b, "> 0 [m]")):
        if np.any(~(arr > 0)):
            raise InputError(f"{name} = {float(arr[~(arr > 0)][0])!r}: must be {allowed}", field=name)
    L = a + b
    Mb = np.zeros((nb, 2, 2))
    Mb[:, 0, 0] = m[:, 0]
    Mb[:, 1, 1] = I[:, 0]
    G = np.zeros((nb, 2, 2))
    G[:, 0, 0] = 1.0
    G[:, 0, 1] = -a[:, 0]
    G[:, 1, 0] = 1.0
    G[:, 1, 1] = b[:, 0]
    w_corner = np.concatenate([m * g * b / L, m * g * a / L], axis=-1)  # static sprung load per corner
    H = np.zeros((nb, 2, 2))
    if aero is not None and speed > 0:
        Ff, Fr = aero_forces(aero, speed)
        w_corner = w_corner + np.array([Ff, Fr])[None, :]
        q = 0.25 * aero.air_density * speed**2
        dF = np.array([
            [q * (aero.balance_front * aero.dcla_drh_front + aero.cl_a * aero.dbalance_drh_front),
             q * (aero.balance_front * aero.dcla_drh_rear + aero.cl_a * aero.dbalance_drh_rear)],
            [q * ((1 - aero.balance_front) * aero.dcla_drh_front - aero.cl_a * aero.dbalance_drh_front),
             q * ((1 - aero.balance_front) * aero.dcla_drh_rear - aero.cl_a * aero.dbalance_drh_rear)],
        ])  # dF_i / drh_j, downward forces
        # downforce pushes the body down at corner i: generalised force -G_i^T F_i
        H = -np.einsum("bij,ik->bjk", G, dF)
    mr, k = par["motion_ratio"], par["spring_rate"]
    rest = 0.0 if damper is None else np.asarray(damper.force(np.zeros(nb * 2)), float).reshape(nb, 2)
    model = RideModel(
        body_mass=Mb, geometry=G,
        unsprung_mass=par["unsprung_mass"], spring_rate=k, motion_ratio=mr, damping=par["damping"],
        tyre_rate=par["tyre_rate"], tyre_damping=par["tyre_damping"], inertance=par["inertance"],
        bump_stop_gap=par["bump_stop_gap"], bump_stop_rate=par["bump_stop_rate"],
        static_tyre_load=w_corner + par["unsprung_mass"] * g,
        static_travel=(w_corner * mr - rest) / k,
        aero_stiffness=H, damper=damper,
        body_names=("z", "theta"), corner_names=("front", "rear"), body_mode_names=("bounce", "pitch"),
    )
    check_physical(model)
    return model


def half_car_from_vehicle(vehicles, speed: float = 0.0, aero_derivatives: dict | None = None,
                          g: float = G_ACC) -> RideModel:
    """Half car (one side) from one vehicle or a batch of vehicles.

    Body mass ``m_f + m_r`` (the two corner sprung masses; ``sprung_mass / 2`` with
    the whole-car keys), pitch inertia ``inertia.pitch / 2``, ``a = (1 - wdf) wb``,
    ``b = wdf wb`` with ``wdf = m_f / (m_f + m_r)``. ``aero_derivatives`` (keys of
    :class:`AeroDerivatives` other than ``cl_a``, ``balance_front``, ``air_density``)
    linearise the vehicle's ``aero`` block about its static ride height.
    """
    from damperopt.models.dampers import DamperBatch
    from damperopt.models.quarter_car import _as_list, corner_parameters, reference_damping
    from damperopt.models.vehicle import require_fields

    vs = _as_list(vehicles)
    for v in vs:
        require_fields(v, ["wheelbase", "inertia.pitch", "front.corner_sprung_mass", "rear.corner_sprung_mass"],
                       "the half-car model")
    pf, pr = corner_parameters(vs, "front"), corner_parameters(vs, "rear")
    m = pf["sprung_mass"] + pr["sprung_mass"]
    wdf = pf["sprung_mass"] / m
    wb = np.array([v.wheelbase for v in vs])
    I = np.array([v.inertia.pitch / 2.0 for v in vs])
    specs = [d for v in vs for d in (v.front.damper, v.rear.damper)]
    damper = DamperBatch.from_specs(specs)
    c0 = reference_damping(damper, len(specs)).reshape(-1, 2)
    keys = ("unsprung_mass", "spring_rate", "motion_ratio", "tyre_rate", "tyre_damping", "inertance",
            "bump_stop_gap", "bump_stop_rate")
    front = {k: pf[k] for k in keys} | {"damping": c0[:, 0]}
    rear = {k: pr[k] for k in keys} | {"damping": c0[:, 1]}
    aero = None
    a0 = vs[0].aero
    if a0 is not None:
        if any(v.aero != a0 for v in vs):
            raise InputError("aero: a batch must share one aero block")
        aero = AeroDerivatives(cl_a=a0.cl_a, balance_front=a0.balance_front, air_density=a0.air_density,
                               **(aero_derivatives or {}))
    return half_car(m, I, (1 - wdf) * wb, wdf * wb, front, rear, damper=damper, aero=aero, speed=speed, g=g)
