"""Vertical ride model assembled from a rigid body and suspension corners.

The quarter car (body heave, one corner) and the half car (heave and pitch, a
front and a rear corner) are the same physics with a different body: this module
holds that physics once. A full car (heave, pitch, roll, four corners) fits the
same frame.

Each corner i carries an unsprung mass on a tyre (rate and damping), joined to
the body at the point whose vertical displacement is ``G[i] @ q_b`` by a spring
and damper (given at the damper, with motion ratio MR = wheel/damper travel), an
optional inerter (at the wheel) and an optional bump stop (at the damper).

State (deviation from static equilibrium, all batched ``(batch, n)``)::

    x = [s_1..s_nc, d_1..d_nc, qdot_b (nb), zdot_u_1..zdot_u_nc]

with ``s_i = z_body_i - z_u_i`` the suspension extension at the wheel and
``d_i = z_u_i - z_r_i`` the tyre extension. The inputs are the road velocities
under each wheel. The damper is split into a linear part ``c0`` inside the state
matrix and a *residual* force (damper law minus ``c0 v``, bump stop, tyre
lift-off) that the stepping core (:mod:`models.core`, shared with the full car) feeds
back as an input.

Sign conventions (docs/vehicle-file.md): damper velocity and travel are positive in
compression, so ``travel = -s/MR`` and ``v_d = -s'/MR``; the damper force has the
sign of its velocity and pushes body and wheel apart in compression; wheel rate
``k/MR^2``, wheel damping ``c/MR^2``, wheel force ``F_damper/MR``.

References
----------
.. [1] T. D. Gillespie, *Fundamentals of Vehicle Dynamics*, SAE, 1992, ch. 5.
.. [2] D. Nowlan, "Race Car Damping" part 3 (quarter-car state space).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from damperopt.models.linear import LinearModel
from damperopt.models.metrics import RideAccumulator
from damperopt.errors import InputError

__all__ = ["RideModel", "state_space", "OUTPUT_KINDS", "residual_function", "check_physical", "G_ACC",
           "step_rule", "simulate", "RideResult", "DamperTable", "ride_stepper"]

G_ACC = 9.80665  # [m/s^2] standard gravity

#: Per-corner outputs of every ride model, in order.
OUTPUT_KINDS = ("travel", "damper_velocity", "fz", "body_acc", "suspension_force")


@dataclass(frozen=True)
class RideModel:
    """Parameters of a batched ride model (arrays shaped ``(batch, ...)``).

    Attributes
    ----------
    body_mass : ndarray (batch, nb, nb)
        Body mass matrix in body coordinates [kg, kg m^2].
    geometry : ndarray (batch, nc, nb)
        Row i maps body coordinates to the vertical displacement of corner i [m/m, m/rad].
    unsprung_mass : ndarray (batch, nc)
        [kg]
    spring_rate : ndarray (batch, nc)
        Spring rate at the damper [N/m].
    motion_ratio : ndarray (batch, nc)
        Wheel travel / damper travel [-].
    damping : ndarray (batch, nc)
        Linear damping in the state matrix, at the damper [N s/m] (the damper law's
        reference rate; the rest of the law is a residual force).
    tyre_rate, tyre_damping : ndarray (batch, nc)
        [N/m], [N s/m]
    inertance : ndarray (batch, nc)
        Inerter between body and wheel, at the wheel [kg].
    bump_stop_gap : ndarray (batch, nc)
        Free damper travel in compression from static [m] (inf: none).
    bump_stop_rate : ndarray (batch, nc)
        At the damper [N/m].
    static_tyre_load : ndarray (batch, nc)
        Static vertical tyre load, aero load included [N].
    static_travel : ndarray (batch, nc)
        Static damper compression from the free spring length [m] (reported only).
    aero_stiffness : ndarray (batch, nb, nc)
        Generalised body force per metre of ride-height increase at each corner
        (linearised aero derivatives; zero without aero) [N/m, N m/m].
    damper : object or None
        Damper law over the flattened ``(batch*nc,)`` corners (C order) with
        ``force(v)``; None for a purely linear damper ``damping``.
    body_names, corner_names : tuple of str
    body_mode_names : tuple of str
        Mode name for each body coordinate (``bounce``, ``pitch``).
    """

    body_mass: np.ndarray
    geometry: np.ndarray
    unsprung_mass: np.ndarray
    spring_rate: np.ndarray
    motion_ratio: np.ndarray
    damping: np.ndarray
    tyre_rate: np.ndarray
    tyre_damping: np.ndarray
    inertance: np.ndarray
    bump_stop_gap: np.ndarray
    bump_stop_rate: np.ndarray
    static_tyre_load: np.ndarray
    static_travel: np.ndarray
    aero_stiffness: np.ndarray
    damper: object
    body_names: tuple
    corner_names: tuple
    body_mode_names: tuple

    @property
    def batch(self) -> int:
        return self.unsprung_mass.shape[0]

    @property
    def n_corners(self) -> int:
        return self.unsprung_mass.shape[1]

    @property
    def n_body(self) -> int:
        return self.body_mass.shape[-1]

    @property
    def n_states(self) -> int:
        return 3 * self.n_corners + self.n_body

    @property
    def wheel_rate(self) -> np.ndarray:
        """k / MR^2 [N/m]."""
        return self.spring_rate / self.motion_ratio**2

    @property
    def wheel_damping(self) -> np.ndarray:
        """c0 / MR^2 [N s/m]."""
        return self.damping / self.motion_ratio**2


def check_physical(model: RideModel, prefix: str = "") -> None:
    """Reject physically invalid parameters before any analysis or simulation.

    Raises
    ------
    InputError
        Naming the corner, the field, the value and the allowed range.
    """
    p = prefix + "." if prefix else ""
    checks = [
        ("unsprung_mass", model.unsprung_mass, lambda a: a > 0, "> 0 [kg]"),
        ("spring_rate", model.spring_rate, lambda a: a > 0, "> 0 [N/m]"),
        ("motion_ratio", model.motion_ratio, lambda a: a > 0, "> 0 [-]"),
        ("damper.c", model.damping, lambda a: a >= 0, ">= 0 [N s/m]"),
        ("tyre.vertical_rate", model.tyre_rate, lambda a: a > 0, "> 0 [N/m]"),
        ("tyre.vertical_damping", model.tyre_damping, lambda a: a >= 0, ">= 0 [N s/m]"),
        ("inertance", model.inertance, lambda a: a >= 0, ">= 0 [kg]"),
        ("bump_stop.gap", model.bump_stop_gap, lambda a: a >= 0, ">= 0 [m]"),
        ("bump_stop.rate", model.bump_stop_rate, lambda a: a >= 0, ">= 0 [N/m]"),
        ("static tyre load", model.static_tyre_load, lambda a: a > 0, "> 0 [N] (the car must rest on its tyres)"),
    ]
    for name, arr, ok, allowed in checks:
        arr = np.asarray(arr, float)
        bad = ~(ok(arr) & ~np.isnan(arr))
        if np.any(bad):
            b, c = np.argwhere(bad)[0]
            corner = model.corner_names[c]
            where = f" (batch member {b})" if model.batch > 1 else ""
            raise InputError(f"{p}{corner}.{name} = {float(arr[b, c])!r}: must be {allowed}{where}",
                             field=f"{p}{corner}.{name}")
    masses = np.linalg.eigvalsh(model.body_mass)
    if np.any(masses <= 0) or np.any(~np.isfinite(masses)):
        raise InputError(f"{p}body mass and inertia = {float(masses.min())!r}: must be > 0 [kg, kg m^2]",
                         field=f"{p}sprung_mass")


def _blocks(model: RideModel):
    """Matrices S, W (velocity maps), M_tot and the force pieces."""
    B, nc, nb = model.batch, model.n_corners, model.n_body
    G = model.geometry
    eye = np.broadcast_to(np.eye(nc), (B, nc, nc))
    S = np.concatenate([G, -eye], axis=-1)  # s' = S V        (B, nc, nb+nc)
    W = np.concatenate([np.zeros((B, nc, nb)), eye], axis=-1)  # d' = W V - zr'
    St, Wt = np.swapaxes(S, -1, -2), np.swapaxes(W, -1, -2)
    Mb = np.zeros((B, nb + nc, nb + nc))
    Mb[:, :nb, :nb] = model.body_mass
    Mb[:, nb:, nb:] = model.unsprung_mass[:, :, None] * np.eye(nc)
    Mtot = Mb + St @ (model.inertance[:, :, None] * S)
    return S, W, St, Wt, Mtot


def state_space(model: RideModel) -> tuple[LinearModel, dict]:
    """State-space matrices of the linear part, and the residual-force maps.

    Returns
    -------
    linear : LinearModel
        ``x' = A x + B zr'``; outputs per corner, in :data:`OUTPUT_KINDS` order
        for each corner (``travel_front``...): damper travel [m] and velocity
        [m/s] (compression positive), dynamic tyre load [N], vertical body
        acceleration at the corner [m/s^2], suspension force at the wheel on the body [N].
    extra : dict
        ``E`` (batch, n, 2nc): state derivative per unit residual force
        ``[r_s (on the body, up, at the wheel), r_t (on the wheel, up)]``;
        ``F`` (batch, p, 2nc): outputs per unit residual force; ``Minv``.

    Notes
    -----
    With :math:`V = [\\dot q_b, \\dot z_u]`, :math:`\\dot s = S V`,
    :math:`\\dot d = W V - \\dot z_r`:

    .. math::
        M V' = S^T(-K_w s - C_w S V + r_s) + W^T(-K_t d - C_t(WV - \\dot z_r) + r_t) + H (s + d)

    where :math:`M` includes the inertance :math:`S^T B S` and H the aero stiffness.
    """
    B, nc, nb = model.batch, model.n_corners, model.n_body
    n = 3 * nc + nb
    S, W, St, Wt, Mtot = _blocks(model)
    Minv = np.linalg.inv(Mtot)
    Kw = model.wheel_rate[:, :, None] * np.eye(nc)
    Cw = model.wheel_damping[:, :, None] * np.eye(nc)
    Kt = model.tyre_rate[:, :, None] * np.eye(nc)
    Ct = model.tyre_damping[:, :, None] * np.eye(nc)
    H = np.concatenate([model.aero_stiffness, np.zeros((B, nc, nc))], axis=-2)  # (B, nb+nc, nc)

    A = np.zeros((B, n, n))
    A[:, :nc, 2 * nc:] = S
    A[:, nc:2 * nc, 2 * nc:] = W
    A[:, 2 * nc:, :nc] = Minv @ (-St @ Kw + H)
    A[:, 2 * nc:, nc:2 * nc] = Minv @ (-Wt @ Kt + H)
    A[:, 2 * nc:, 2 * nc:] = -Minv @ (St @ Cw @ S + Wt @ Ct @ W)
    Bm = np.zeros((B, n, nc))
    Bm[:, nc:2 * nc, :] = -np.eye(nc)
    Bm[:, 2 * nc:, :] = Minv @ Wt @ Ct
    E = np.zeros((B, n, 2 * nc))
    E[:, 2 * nc:, :nc] = Minv @ St
    E[:, 2 * nc:, nc:] = Minv @ Wt

    MR = model.motion_ratio
    no = len(OUTPUT_KINDS)
    p = no * nc
    C = np.zeros((B, p, n))
    D = np.zeros((B, p, nc))
    F = np.zeros((B, p, 2 * nc))
    G = model.geometry
    for i in range(nc):
        o = no * i
        C[:, o, i] = -1.0 / MR[:, i]  # travel = -s/MR
        C[:, o + 1, :] = -(1.0 / MR[:, i])[:, None] * A[:, i, :]  # v_d = -s'/MR
        # tyre load Fz = -kt d - ct (zu' - zr') + r_t
        C[:, o + 2, nc + i] = -model.tyre_rate[:, i]
        C[:, o + 2, 2 * nc + nb + i] = -model.tyre_damping[:, i]
        D[:, o + 2, i] = model.tyre_damping[:, i]
        F[:, o + 2, nc + i] = 1.0
        # body acceleration at the corner: G_i qb''
        acc = np.einsum("bj,bjn->bn", G[:, i, :], A[:, 2 * nc:2 * nc + nb, :])
        C[:, o + 3, :] = acc
        D[:, o + 3, :] = np.einsum("bj,bjm->bm", G[:, i, :], Bm[:, 2 * nc:2 * nc + nb, :])
        F[:, o + 3, :] = np.einsum("bj,bjm->bm", G[:, i, :], E[:, 2 * nc:2 * nc + nb, :])
        # suspension force at the wheel on the body (linear part; + r_s)
        C[:, o + 4, i] = -model.wheel_rate[:, i]
        C[:, o + 4, :] += -model.wheel_damping[:, i][:, None] * A[:, i, :]
        F[:, o + 4, i] = 1.0
    outputs = tuple(f"{k}_{c}" for c in model.corner_names for k in OUTPUT_KINDS)
    states = (tuple(f"s_{c}" for c in model.corner_names) + tuple(f"d_tyre_{c}" for c in model.corner_names)
              + tuple(f"{b}_dot" for b in model.body_names) + tuple(f"zu_dot_{c}" for c in model.corner_names))
    # absolute dof displacements with the road at rest: body coordinates from the
    # corner heights s + d through the pseudo-inverse of G, wheels = d
    Gp = np.linalg.pinv(G)  # (B, nb, nc)
    dof = np.zeros((B, nb + nc, n))
    dof[:, :nb, :nc] = Gp
    dof[:, :nb, nc:2 * nc] = Gp
    dof[:, nb:, nc:2 * nc] = np.eye(nc)
    dof_mass = np.concatenate([np.diagonal(model.body_mass, axis1=-2, axis2=-1), model.unsprung_mass], axis=-1)
    dof_names = tuple(model.body_names) + tuple(f"z_u_{c}" for c in model.corner_names)
    mode_names = dict(zip(model.body_names, model.body_mode_names))
    hop = "wheel_hop" if nc == 1 else None
    for c in model.corner_names:
        mode_names[f"z_u_{c}"] = hop or f"{c}_wheel_hop"
    lin = LinearModel(A, Bm, C, D, states, tuple(f"zr_dot_{c}" for c in model.corner_names), outputs,
                      dof, dof_names, dof_mass, mode_names)
    return lin, {"E": E, "F": F, "Minv": Minv, "S": S, "W": W}


def _subset(damper, index, size):
    """The members ``index`` of a DamperBatch (any batch with array fields of length size)."""
    fields = getattr(damper, "__dataclass_fields__", None)
    if not fields:
        return damper if len(index) == size else damper
    kw = {}
    for name in fields:
        val = getattr(damper, name)
        kw[name] = val[index] if isinstance(val, np.ndarray) and val.shape[:1] == (size,) else val
    return type(damper)(**kw)


@dataclass(frozen=True)
class DamperTable:
    """A batch of damper laws tabulated for fast evaluation inside the time loop.

    The law's own ``force`` is sampled once on a grid uniform in
    ``u = asinh(v / v_s)`` (``v_s`` = 20 mm/s, |v| <= 10 m/s, 1001 points: 0.28 mm/s
    spacing at rest, 0.75 mm/s at 50 mm/s, 14 mm/s at 1 m/s; beyond 10 m/s the
    end intervals extend linearly in u) and interpolated linearly in u. ``max_error`` is the largest difference from the law at the
    interval midpoints [N] (at a knee of a piecewise-linear law it is about
    slope change x spacing / 4, i.e. under 1 N for Formula Student laws).

    Attributes
    ----------
    force : ndarray (size * points,)
        Tabulated forces, member-major [N].
    points, v_s, u_max : float
        Grid definition.
    max_error : float
        [N]
    """

    force: np.ndarray
    points: int
    v_s: float
    u_max: float
    max_error: float

    def max_slope_departure(self, size: int, c0: np.ndarray, v_max: float = 2.0) -> np.ndarray:
        """Largest |dF/dv - c0| over |v| <= ``v_max`` per member [N s/m] (from the table)."""
        u = np.linspace(-self.u_max, self.u_max, self.points)
        v = self.v_s * np.sinh(u)
        F = self.force.reshape(size, self.points)
        slope = np.diff(F, axis=-1) / np.diff(v)
        vm = 0.5 * (v[1:] + v[:-1])
        sel = np.abs(vm) <= v_max
        return np.abs(slope[:, sel] - np.asarray(c0).reshape(-1, 1)).max(axis=-1)

    @classmethod
    def build(cls, damper, size: int, points: int = 1001, v_s: float = 0.02, v_max: float = 10.0):
        """Tabulate ``damper`` (``size`` members); the error is checked on up to 64 of them."""
        u_max = float(np.arcsinh(v_max / v_s))
        u = np.linspace(-u_max, u_max, points)
        v = v_s * np.sinh(u)
        F = np.asarray(damper.force(np.broadcast_to(v, (size, points)).copy()), float)
        um = 0.5 * (u[1:] + u[:-1])
        check = np.unique(np.linspace(0, size - 1, min(size, 64)).astype(int))
        sub = _subset(damper, check, size)
        Fm = np.asarray(sub.force(np.broadcast_to(v_s * np.sinh(um), (check.size, points - 1)).copy()), float)
        Fc = F[check]
        err = float(np.max(np.abs(0.5 * (Fc[:, 1:] + Fc[:, :-1]) - Fm))) if size else 0.0
        return cls(np.ascontiguousarray(F.ravel()), points, v_s, u_max, err)

    def evaluator(self, index: np.ndarray):
        """``f(v)`` for the members ``index`` (1-D), v the same shape [m/s] -> [N]."""
        N, tab = self.points, self.force
        scale = (N - 1) / (2.0 * self.u_max)
        inv_vs, um = 1.0 / self.v_s, self.u_max
        off = np.asarray(index, np.intp) * N

        hi = float(N - 2)

        def f(v):
            fi = (np.arcsinh(v * inv_vs) + um) * scale
            i0 = np.fmin(np.fmax(fi, 0.0), hi).astype(np.intp)  # fmax/fmin: NaN -> 0, w stays NaN
            w = fi - i0
            j = i0 + off
            f0 = tab[j]
            return f0 + w * (tab[j + 1] - f0)

        return f


def residual_function(model: RideModel, tabulate: bool = True, table=None):
    """Build ``r(x, zr_dot) -> (r, aux)``, the residual forces at one instant.

    Parameters
    ----------
    model : RideModel
    tabulate : bool
        Evaluate the damper law through a :class:`DamperTable` (fast; error
        ``table.max_error``) instead of calling its ``force`` every step.
    table : DamperTable, optional
        A table already built for ``model.damper``.

    Returns
    -------
    callable
        ``r(x, zr_dot)`` with ``x`` (n, batch) the state and ``zr_dot`` (nc, batch
        or 1) the road velocity under each wheel [m/s] (batch last). ``r`` (2nc, batch):
        ``r_s`` = (damper law - law at rest - c0 v + bump stop) / MR, on the body at
        the wheel [N]; ``r_t`` = ``max(-Fz, 0)`` on the wheel, which keeps the tyre
        load ``Fz = Fz0 - kt d - ct d'`` from going negative (lift-off) [N].
        ``aux`` (2nc, batch): damper velocity [m/s] and tyre load Fz >= 0 [N].
    table : DamperTable or None
        Attribute of the returned callable.

    Notes
    -----
    The damper law's force at rest (its gas force) is part of the static
    equilibrium, so only its change with velocity enters the dynamics.
    """
    nc, nb, B = model.n_corners, model.n_body, model.batch
    S, _, _, _, _ = _blocks(model)
    inv_mr = (1.0 / model.motion_ratio).T.copy()  # (nc, B)
    Sv = -(S * (1.0 / model.motion_ratio)[:, :, None])  # (B, nc, nb+nc)
    terms = [[(2 * nc + j, Sv[:, i, j].copy()) for j in range(nb + nc) if np.any(Sv[:, i, j] != 0)]
             for i in range(nc)]
    c0 = model.damping.T.copy()
    gapT = np.where(np.isfinite(model.bump_stop_gap), model.bump_stop_gap, 0.0).T.copy()
    kbsT = np.where(np.isfinite(model.bump_stop_gap), model.bump_stop_rate, 0.0).T.copy()
    has_bs = [bool(np.any(kbsT[i] > 0)) for i in range(nc)]
    fz0, kt, ct = model.static_tyre_load.T.copy(), model.tyre_rate.T.copy(), model.tyre_damping.T.copy()
    has_ct = [bool(np.any(ct[i] != 0)) for i in range(nc)]
    damper = model.damper
    laws = []
    if damper is not None:
        offset = np.asarray(damper.force(np.zeros(B * nc)), float).reshape(B, nc).T.copy()
        if tabulate and table is None:
            table = DamperTable.build(damper, B * nc)
        if not tabulate:
            table = None
        for i in range(nc):
            idx = np.arange(B) * nc + i
            if table is not None:
                laws.append(table.evaluator(idx))
            elif nc == 1:
                laws.append(damper.force)
            else:
                laws.append(None)
    iu = 2 * nc + nb

    def residual(x, zr_dot):
        r = np.empty((2 * nc, B))
        aux = np.empty((2 * nc, B))
        if damper is not None and not tabulate and nc > 1:
            vall = np.stack([sum(c * x[j] for j, c in terms[i]) for i in range(nc)], axis=-1)
            fall = np.asarray(damper.force(vall.reshape(-1)), float).reshape(B, nc).T
        for i in range(nc):
            v = sum(c * x[j] for j, c in terms[i])
            aux[i] = v
            if damper is not None:
                fd = fall[i] if laws[i] is None else laws[i](v)
                f = fd - offset[i] - c0[i] * v
            else:
                f = np.zeros(B)
            if has_bs[i]:
                f += kbsT[i] * np.maximum(-x[i] * inv_mr[i] - gapT[i], 0.0)
            r[i] = f * inv_mr[i]
            fz = fz0[i] - kt[i] * x[nc + i]
            if has_ct[i]:
                fz -= ct[i] * (x[iu + i] - zr_dot[i])
            np.maximum(-fz, 0.0, out=r[nc + i])
            np.maximum(fz, 0.0, out=aux[nc + i])
        return r, aux

    residual.table = table
    return residual


def step_rule(model: RideModel, table=None) -> tuple[float, float]:
    """Recommended and largest time step for :func:`simulate` [s].

    Returns
    -------
    (recommended, largest) : float
        ``0.2 / omega_nl`` and ``2 / omega_nl`` with ``omega_nl`` [rad/s] the
        largest rate at which a residual force acts on an unsprung mass: tyre
        lift-off ``sqrt(kt/mu)``, the bump stop ``sqrt(kbs/MR^2/mu)``, and the damper
        law's largest departure from its linear reference ``|dF/dv - c0|/MR^2/mu``
        (checked over -2..2 m/s). See :mod:`models.integrate`.
    """
    mu, mr = model.unsprung_mass, model.motion_ratio
    w = np.sqrt(model.tyre_rate / mu)
    kbs = np.where(np.isfinite(model.bump_stop_gap), model.bump_stop_rate, 0.0)
    w = np.maximum(w, np.sqrt(kbs / mr**2 / mu))
    if model.damper is not None and table is not None:
        nb, nc = model.batch, model.n_corners
        slope = table.max_slope_departure(nb * nc, model.damping.reshape(-1)).reshape(nb, nc)
        w = np.maximum(w, slope / mr**2 / mu)
    elif model.damper is not None:
        v = np.linspace(-2.0, 2.0, 801)
        nb, nc = model.batch, model.n_corners
        F = np.asarray(model.damper.force(np.broadcast_to(v, (nb * nc, v.size)).copy()), float).reshape(nb, nc, -1)
        slope = np.abs(np.diff(F, axis=-1) / np.diff(v) - model.damping[:, :, None]).max(axis=-1)
        w = np.maximum(w, slope / mr**2 / mu)
    wmax = float(np.max(w))
    return 0.2 / wmax, 2.0 / wmax


@dataclass(frozen=True)
class RideResult:
    """Result of :func:`simulate`.

    Attributes
    ----------
    wheels : tuple of str
    metrics : dict
        Arrays (batch, n_wheels) per metric (:mod:`models.metrics`).
    step, settle, duration : float
        [s]
    time : ndarray or None
        Trace times [s] (when traces were kept).
    traces : dict
        Name -> (T, batch) arrays: per wheel ``fz_<w>`` [N], ``body_acc_<w>``,
        ``travel_<w>``, ``damper_velocity_<w>``, ``body_z_<w>`` (absolute body
        displacement at the corner), ``zr_<w>`` (road), and the body coordinates.
    """

    wheels: tuple
    metrics: dict
    step: float
    settle: float
    duration: float
    time: np.ndarray | None
    traces: dict


def ride_stepper(model: RideModel, step: float, table: DamperTable | None, lin=None, extra=None):
    """The ride model as a :class:`models.core.Stepper` (exact discretisation + corners)."""
    from damperopt.models.core import Corners, Stepper, sparse_form
    from damperopt.models.integrate import discretise

    nc, nb, B = model.n_corners, model.n_body, model.batch
    if lin is None:
        lin, extra = state_space(model)
    n = lin.A.shape[-1]
    disc = discretise(lin.A, lin.B, extra["E"], step)
    M = sparse_form(np.concatenate([disc.Phi, disc.Gu, disc.Gr], axis=-1))
    S = extra["S"]
    Vm = np.zeros((B, nc, n))
    Vm[:, :, 2 * nc:] = -(S * (1.0 / model.motion_ratio)[:, :, None])  # v_d = -s'/MR
    finite = np.isfinite(model.bump_stop_gap)
    T = lambda a: np.ascontiguousarray(np.asarray(a, float).T)  # noqa: E731  (B, nc) -> (nc, B)
    damper = model.damper
    if damper is not None:
        offset = T(np.asarray(damper.force(np.zeros(B * nc)), float).reshape(B, nc))
        law_index = np.ascontiguousarray((np.arange(B)[:, None] * nc + np.arange(nc)[None, :]).T)
    else:
        offset, law_index = np.zeros((nc, B)), None
    corners = Corners(
        s_index=np.arange(nc), d_index=nc + np.arange(nc), zu_index=2 * nc + nb + np.arange(nc),
        velocity=sparse_form(Vm), inv_mr=T(1.0 / model.motion_ratio), c0=T(model.damping), offset=offset,
        gap=T(np.where(finite, model.bump_stop_gap, 0.0)), kbs=T(np.where(finite, model.bump_stop_rate, 0.0)),
        fz0=T(model.static_tyre_load), kt=T(model.tyre_rate), ct=T(model.tyre_damping),
        table=table if damper is not None else None, law_index=law_index)
    return Stepper(float(step), M, n, nc, corners)


def simulate(model: RideModel, road_height, step: float, settle: float = 0.0,
             keep_traces: bool = False, trace_every: int = 1, chunk: int = 500,
             tabulate: bool = True) -> RideResult:
    """Time-domain simulation of a batch of ride models over a road input.

    Runs on the compiled stepping core (:mod:`models.core`); the ride metrics are
    accumulated inside its time loop, so memory does not grow with the duration
    unless traces are kept.

    Parameters
    ----------
    model : RideModel
        Batch of parameter sets (validated).
    road_height : ndarray (steps+1, nc) or (steps+1, batch, nc)
        Road height under each wheel at ``t = k * step`` [m] (delays already applied).
    step : float
        Fixed time step [s]; see :func:`step_rule`.
    settle : float
        Time discarded before metrics are taken [s].
    keep_traces : bool
        Keep time histories (every ``trace_every`` steps).
    tabulate : bool
        Evaluate the damper law from a :class:`DamperTable` (default; see there
        for its error) or call the law every step (NumPy loop, slow; for laws the
        table cannot represent closely enough).

    Returns
    -------
    RideResult

    Raises
    ------
    InputError
        Step larger than the stability limit, settle not shorter than the run.
    SimulationDiverged
        A diverging run (an InputError naming the step and one suggested step).
    """
    check_physical(model)
    if not (np.isfinite(step) and step > 0):
        raise InputError(f"step = {step!r}: must be > 0 [s]", field="step")
    zr = np.asarray(road_height, float)
    nc = model.n_corners
    if zr.ndim == 2:
        zr = zr[:, None, :]
    if zr.ndim != 3 or zr.shape[-1] != nc or zr.shape[0] < 2:
        raise InputError(f"road input shape {zr.shape}: must be (steps+1, {nc}) or (steps+1, batch, {nc})")
    steps = zr.shape[0] - 1
    table = DamperTable.build(model.damper, model.batch * nc) if (tabulate and model.damper is not None) else None
    rec, largest = step_rule(model, table)
    if step > largest:
        raise InputError(
            f"step = {step!r}: must be <= {largest:.3g} s for this vehicle (the stiffest residual mode "
            f"would make the simulation unstable); use step <= {rec:.3g} s", field="step")
    k_settle = int(round(settle / step))
    if settle < 0 or k_settle >= steps:
        raise InputError(f"settle = {settle!r}: must be >= 0 and shorter than the run ({steps * step:.3g} s)",
                         field="settle")
    if model.damper is not None and not tabulate:
        return _simulate_numpy(model, zr, step, settle, k_settle, keep_traces, trace_every, chunk, rec)
    from damperopt.models.core import run, sparse_form

    lin, extra = state_space(model)
    stepper = ride_stepper(model, step, table, lin, extra)
    u = np.diff(zr, axis=0) / step
    if u.shape[1] == 1:
        u = u[:, 0, :]
    no = len(OUTPUT_KINDS)
    B, n = model.batch, stepper.n_states
    W = stepper.width
    # outputs per corner: tyre load >= 0, body acceleration [C D F] row, travel, damper velocity
    # (+ corner height s + d for traces)
    rows = 5 * nc if keep_traces else 4 * nc
    O = np.zeros((B, rows, W + 3 * nc))
    CDF = np.concatenate([lin.C, lin.D, extra["F"]], axis=-1)  # (B, p, K)
    for i in range(nc):
        O[:, i, stepper.aux("fz", i)] = 1.0
        O[:, nc + i, :W] = CDF[:, no * i + 3, :]
        O[:, 2 * nc + i, i] = -1.0 / model.motion_ratio[:, i]
        O[:, 3 * nc + i, stepper.aux("velocity", i)] = 1.0
        if keep_traces:
            O[:, 4 * nc + i, i] = 1.0
            O[:, 4 * nc + i, nc + i] = 1.0
    acc = RideAccumulator(model.batch, model.corner_names, model.static_tyre_load)
    cols = np.arange(4 * nc).reshape(4, nc)
    traces: dict = {}
    tr_idx: list = []
    Gp = np.linalg.pinv(model.geometry)

    def on_chunk(k0, Y):
        sel = np.arange((-k0) % trace_every, Y.shape[0], trace_every)
        if not sel.size:
            return
        ks = k0 + sel
        Ys = np.swapaxes(Y[sel], 1, 2)  # (T, B, rows)
        road = np.broadcast_to(zr[ks], (sel.size, B, nc))
        bz = Ys[..., 4 * nc:] + road
        tr_idx.append(ks)
        parts = {"fz": Ys[..., :nc], "body_acc": Ys[..., nc:2 * nc], "travel": Ys[..., 2 * nc:3 * nc],
                 "damper_velocity": Ys[..., 3 * nc:4 * nc], "body_z": bz, "zr": road}
        for key, arr in parts.items():
            for i, c in enumerate(model.corner_names):
                traces.setdefault(f"{key}_{c}", []).append(np.array(arr[..., i]))
        qb = np.einsum("bjc,tbc->tbj", Gp, bz)
        for jj, name in enumerate(model.body_names):
            traces.setdefault(name, []).append(qb[..., jj])

    run(stepper, np.zeros((B, n)), u, outputs=sparse_form(O), on_chunk=on_chunk if keep_traces else None,
        sums=acc, sum_cols=cols, sum_from=k_settle, chunk=chunk, recommended=rec)
    return _result(model, acc, step, settle, steps, keep_traces, tr_idx, traces)


def _result(model, acc, step, settle, steps, keep_traces, tr_idx, traces) -> RideResult:
    metrics = acc.result()
    metrics["wheels"] = model.corner_names
    time = None
    if keep_traces:
        time = np.concatenate(tr_idx) * step
        traces = {k: np.concatenate(v, axis=0) for k, v in traces.items()}
    return RideResult(model.corner_names, metrics, step, settle, steps * step, time, traces)


def _simulate_numpy(model, zr, step, settle, k_settle, keep_traces, trace_every, chunk, rec) -> RideResult:
    """The NumPy loop over the law's own ``force`` (``tabulate=False``): the residual of
    :func:`residual_function` through :func:`models.integrate.integrate`."""
    from damperopt.models.integrate import discretise, integrate

    nc = model.n_corners
    steps = zr.shape[0] - 1
    lin, extra = state_space(model)
    disc = discretise(lin.A, lin.B, extra["E"], step)
    residual = residual_function(model, tabulate=False)
    u = np.diff(zr, axis=0) / step
    if u.shape[1] == 1:
        u = u[:, 0, :]
    no = len(OUTPUT_KINDS)
    n = lin.A.shape[-1]
    CDF = np.concatenate([lin.C, lin.D, extra["F"]], axis=-1)  # (B, p, K)
    acc_terms = [[(k, CDF[:, no * i + 3, k].copy()) for k in range(CDF.shape[-1]) if np.any(CDF[:, no * i + 3, k] != 0)]
                 for i in range(nc)]
    inv_mr = (1.0 / model.motion_ratio).T.copy()
    acc = RideAccumulator(model.batch, model.corner_names, model.static_tyre_load)
    traces: dict = {}
    tr_idx: list = []
    Gp = np.linalg.pinv(model.geometry)

    def on_chunk(k0, Z, AUX):
        j0 = max(k_settle - k0, 0)
        sel = np.arange((-k0) % trace_every, Z.shape[0], trace_every) if keep_traces else np.arange(0)
        if j0 >= Z.shape[0] and sel.size == 0:
            return
        travel = -Z[:, :nc, :] * inv_mr[None]
        vel = AUX[:, :nc, :]
        fz = AUX[:, nc:, :]
        bacc = np.empty_like(travel)
        for i in range(nc):
            bacc[:, i, :] = sum(c * Z[:, k, :] for k, c in acc_terms[i])
        sw = lambda a: np.swapaxes(a, 1, 2)  # noqa: E731  (T, nc, B) -> (T, B, nc)
        if j0 < Z.shape[0]:
            acc.add(fz[j0:], bacc[j0:], travel[j0:], vel[j0:])
        if sel.size:
            ks = k0 + sel
            road = np.broadcast_to(zr[ks], (sel.size, model.batch, nc))
            bz = sw(Z[sel, :nc, :] + Z[sel, nc:2 * nc, :]) + road
            tr_idx.append(ks)
            parts = {"fz": sw(fz[sel]), "body_acc": sw(bacc[sel]), "travel": sw(travel[sel]),
                     "damper_velocity": sw(vel[sel]), "body_z": bz, "zr": road}
            for key, arr in parts.items():
                for i, c in enumerate(model.corner_names):
                    traces.setdefault(f"{key}_{c}", []).append(np.array(arr[..., i]))
            qb = np.einsum("bjc,tbc->tbj", Gp, bz)
            for jj, name in enumerate(model.body_names):
                traces.setdefault(name, []).append(qb[..., jj])

    integrate(disc, np.zeros((model.batch, n)), u, residual, on_chunk, chunk=chunk, suggest_step=rec)
    return _result(model, acc, step, settle, steps, keep_traces, tr_idx, traces)
