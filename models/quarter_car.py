"""Quarter car: sprung and unsprung mass on suspension and tyre (2 DOF).

Built on :mod:`models.ride` (body = heave only, one corner). Motion ratio, tyre
rate and damping, inerter, bump stop, any damper law (through a damper batch)
and tyre lift-off are included.

References
----------
.. [1] D. Nowlan, "Race Car Damping" part 3: state-space analysis of the
   quarter car, x = [xb', xb, xw', xw].
.. [2] S. van Rijk, *Optimization of the Damper Settings of the URE05e*, TU
   Eindhoven, 2010, section 3.2.
"""

from __future__ import annotations

import numpy as np

from damperopt.models.linear import LinearModel
from damperopt.models.ride import G_ACC, RideModel, check_physical, state_space

__all__ = ["quarter_car", "quarter_car_state_space", "nowlan_matrix", "reference_damping"]


def _batch(*arrays):
    arrs = [np.atleast_1d(np.asarray(a, float)) for a in arrays]
    return np.broadcast_arrays(*arrs)


def quarter_car(sprung_mass, unsprung_mass, spring_rate, motion_ratio, damping, tyre_rate,
                tyre_damping=0.0, inertance=0.0, bump_stop_gap=np.inf, bump_stop_rate=0.0,
                damper=None, corner: str = "corner", g: float = G_ACC) -> RideModel:
    """Batched quarter-car parameters.

    Parameters
    ----------
    sprung_mass : array_like (batch,)
        Corner sprung mass [kg].
    unsprung_mass : array_like
        [kg]
    spring_rate : array_like
        At the damper [N/m].
    motion_ratio : array_like
        Wheel travel / damper travel [-].
    damping : array_like
        Linear damping at the damper [N s/m]: the damper itself when ``damper`` is
        None, otherwise the reference rate of the law held in the state matrix.
    tyre_rate, tyre_damping : array_like
        [N/m], [N s/m]
    inertance : array_like
        Between body and wheel, at the wheel [kg].
    bump_stop_gap, bump_stop_rate : array_like
        Free compression travel from static and rate, at the damper [m], [N/m].
    damper : object, optional
        Damper law with ``force(v)`` over the batch (velocity at the shaft,
        compression positive) [N].
    corner : str
        Name used in output labels (``front``, ``rear``).
    g : float
        [m/s^2]

    Returns
    -------
    RideModel
        Validated by :func:`models.ride.check_physical`.
    """
    ms, mu, k, mr, c, kt, ct, b, gap, kbs = _batch(sprung_mass, unsprung_mass, spring_rate, motion_ratio,
                                                   damping, tyre_rate, tyre_damping, inertance,
                                                   bump_stop_gap, bump_stop_rate)
    nb = ms.shape[0]
    col = lambda a: np.ascontiguousarray(a.reshape(nb, 1))  # noqa: E731
    if np.any(~(ms > 0)):
        from damperopt.errors import InputError
        raise InputError(f"{corner}.corner_sprung_mass = {float(ms[~(ms > 0)][0])!r}: must be > 0 [kg]",
                         field=f"{corner}.corner_sprung_mass")
    rest = 0.0 if damper is None else np.asarray(damper.force(np.zeros(nb)), float)
    model = RideModel(
        body_mass=ms.reshape(nb, 1, 1).copy(),
        geometry=np.ones((nb, 1, 1)),
        unsprung_mass=col(mu), spring_rate=col(k), motion_ratio=col(mr), damping=col(c),
        tyre_rate=col(kt), tyre_damping=col(ct), inertance=col(b),
        bump_stop_gap=col(gap), bump_stop_rate=col(kbs),
        static_tyre_load=col((ms + mu) * g),
        static_travel=col((ms * g * mr - rest) / k),
        aero_stiffness=np.zeros((nb, 1, 1)),
        damper=damper, body_names=("z_s",), corner_names=(corner,), body_mode_names=("bounce",),
    )
    check_physical(model)
    return model


def quarter_car_state_space(model: RideModel) -> LinearModel:
    """The linear part of a quarter car as a :class:`~models.linear.LinearModel`.

    State ``[s, d, zs', zu']`` (suspension and tyre extension at the wheel,
    body and wheel velocity); input road velocity; outputs ``travel``,
    ``damper_velocity``, ``fz`` (dynamic), ``body_acc``, ``suspension_force``.
    """
    return state_space(model)[0]


def nowlan_matrix(model: LinearModel) -> np.ndarray:
    """State matrix in Nowlan's coordinates x = [xb', xb, xw', xw] (road at rest).

    Parameters
    ----------
    model : LinearModel
        A quarter car from :func:`quarter_car_state_space` (batched or not).

    Returns
    -------
    ndarray (..., 4, 4)
        :math:`T^{-1} A T` with :math:`[s, d, \\dot z_s, \\dot z_u] = T x`; the
        same eigenvalues as ``model.A``.
    """
    T = np.array([[0, 1, 0, -1], [0, 0, 0, 1], [1, 0, 0, 0], [0, 0, 1, 0]], float)
    return np.linalg.inv(T) @ model.A @ T


def reference_damping(damper, size: int, v_ref: float = 0.1) -> np.ndarray:
    """Linear part of a damper law held in the state matrix [N s/m].

    Parameters
    ----------
    damper : object
        Damper law with ``force(v)`` over ``size`` dampers.
    size : int
        Number of dampers in the law's batch.
    v_ref : float
        [m/s]

    Returns
    -------
    ndarray (size,)
        The secant slope over +-``v_ref``, (F(v_ref) - F(-v_ref)) / (2 v_ref): for a
        linear damper the damper itself, so the residual force vanishes and the
        integration is exact.
    """
    v = np.full(size, float(v_ref))
    return (np.asarray(damper.force(v)) - np.asarray(damper.force(-v))) / (2.0 * v_ref)


def _as_list(vehicles):
    from damperopt.models.vehicle import Vehicle
    return [vehicles] if isinstance(vehicles, Vehicle) else list(vehicles)


def corner_parameters(vehicles, axle: str) -> dict:
    """Per-corner arrays (batch,) from one vehicle or a batch of vehicles.

    Returns
    -------
    dict
        ``sprung_mass``, ``unsprung_mass``, ``spring_rate``, ``motion_ratio``,
        ``damping`` (the damper law's linear reference, see :func:`reference_damping`),
        ``tyre_rate``, ``tyre_damping``, ``inertance``, ``bump_stop_gap``,
        ``bump_stop_rate`` and ``damper`` (a :class:`~models.dampers.DamperBatch`).

    Raises
    ------
    InputError
        A key the model needs is missing (named by its path).
    """
    from damperopt.models.dampers import DamperBatch
    from damperopt.models.vehicle import corner_sprung_mass, require_fields

    vs = _as_list(vehicles)
    rows = []
    for v in vs:
        require_fields(v, [f"{axle}.corner_sprung_mass", f"{axle}.unsprung_mass", f"{axle}.tyre.vertical_rate"],
                       "the ride models")
        ax = getattr(v, axle)
        rows.append(dict(
            sprung_mass=corner_sprung_mass(v, axle), unsprung_mass=ax.unsprung_mass, spring_rate=ax.spring_rate,
            motion_ratio=ax.motion_ratio, tyre_rate=ax.tyre.vertical_rate, tyre_damping=ax.tyre.vertical_damping,
            inertance=ax.inertance,
            bump_stop_gap=np.inf if ax.bump_stop is None else ax.bump_stop.gap,
            bump_stop_rate=0.0 if ax.bump_stop is None else ax.bump_stop.rate,
        ))
    out = {k: np.array([r[k] for r in rows], float) for k in rows[0]}
    damper = DamperBatch.from_specs([getattr(v, axle).damper for v in vs])
    out["damper"] = damper
    out["damping"] = reference_damping(damper, len(vs))
    return out


def quarter_car_from_vehicle(vehicles, axle: str = "front", g: float = G_ACC) -> RideModel:
    """Quarter car of one axle's corner, for one vehicle or a batch of vehicles.

    The damper law is the vehicle's (a :class:`~models.dampers.DamperBatch`), with
    its secant rate over +-0.1 m/s in the state matrix.
    """
    p = corner_parameters(vehicles, axle)
    return quarter_car(p["sprung_mass"], p["unsprung_mass"], p["spring_rate"], p["motion_ratio"], p["damping"],
                       p["tyre_rate"], p["tyre_damping"], p["inertance"], p["bump_stop_gap"], p["bump_stop_rate"],
                       damper=p["damper"], corner=axle, g=g)
