"""Full car: ride and handling at constant forward speed (14 states of motion).

The sprung body moves in heave ``z``, roll ``phi`` and pitch ``theta``; four
unsprung masses move vertically; the whole car has a lateral velocity ``v`` and a
yaw rate ``r`` at constant forward speed ``u``. Batched over parameter sets
(arrays ``(batch, ...)``), fixed step, on the one stepping core :mod:`models.core`
(exact discretisation of the linear part, residual forces held over a step, compiled
time loop).

Axes and signs
--------------
Vehicle axes x forward, y left, z up; the reference point is the sprung-mass CG
(``a = (1 - wdf) L`` behind the front axle, ``b = wdf L`` ahead of the rear).
Wheels FL, FR, RL, RR at ``(x_i, y_i)`` = ``(a, +t_f/2), (a, -t_f/2), (-b, +t_r/2),
(-b, -t_r/2)``. Roll ``phi`` is positive left side up, i.e. rolling towards the
right side, which is what a left-hand turn does; pitch ``theta`` is positive nose
down. The body point above corner i moves by ``z + y_i phi - x_i theta``. Damper
velocity and force are positive in compression (docs/vehicle-file.md).

Model
-----
Per corner (the :mod:`models.ride` corner): spring at wheel rate ``k / MR^2``, any
damper law through the motion ratio (``v_damper = -s' / MR``, wheel force
``F_damper / MR``), inerter, bump stop, tyre rate and damping with lift-off
(``Fz >= 0``). Per axle: an anti-roll bar (a couple ``+-K_arb (s_L - s_R) / t^2``
at the wheels) and a roll centre at height ``h_rc``. Lateral force of each tyre
from :mod:`models.tyres` at its own load, with a first-order relaxation of the
slip angle over the relaxation length ``sigma``:

.. math::
    \\alpha_i^{kin} = \\delta_i - (v + x_i r)/u,\\qquad
    \\frac{\\sigma}{u}\\dot\\alpha_i + \\alpha_i = \\alpha_i^{kin},\\qquad
    F_{y,i} = f(\\alpha_i, F_{z,i})

(with ``sigma = 0`` the slip angle is the kinematic one). Front wheels steer by
``delta = steering_wheel_angle / steering_ratio``.
Each wheel also steers by roll steer and bump steer, a linear form of the state
(:func:`_kinematic_steer`): ``delta_i += -eps phi + sign(y_i) beta w_i`` (``eps`` =
``roll_steer`` [rad/rad], positive towards the outside of the turn for outward body
roll; ``beta`` = ``bump_steer`` [rad/m], toe-out in bump, wheel travel ``w_i``
compression positive).

Load transfer: the lateral force a wheel passes to the body, ``L_i = F_{y,i} -
m_{u,i} a_{y,i}``, acts at the roll centre along the line from the contact patch to
the roll centre, so the body also gets the vertical (jacking) force ``J_i = -(h_rc
/ y_i) L_i`` at the axle centreline and the wheel ``-J_i`` (geometric load
transfer ``L_axle h_rc / t``). The body rolls about the roll axis: its CG moves by
``-h' phi`` laterally, ``h' = h - (wdf h_rcf + (1 - wdf) h_rcr)``, and gravity adds
the moment ``m_s g h' phi``; the moment ``(h - h_rc) L_i`` goes through springs,
bars and dampers (elastic load transfer). The unsprung masses' lateral inertia
acts at the wheel centre height ``r_w`` (the tyre radius) and passes directly to
the two tyres of its axle, ``+-r_w sum(m_u a_y) / t``.

Equations of motion (linear in the states; the tyre law, damper law, bump stop
and lift-off enter as residual forces):

.. math::
    m_s \\ddot z = \\sum F_{s,i} + \\sum J_i,\\qquad
    I_x \\ddot\\phi = \\sum y_i F_{s,i} + \\sum (h - h_{rc,i}) L_i + m_s g h' \\phi

    I_y \\ddot\\theta = -\\sum x_i (F_{s,i} + J_i),\\qquad
    m_{u,i} \\ddot z_{u,i} = F_{z,i} - F_{s,i} - J_i + Q_i

    m_s(\\dot v + u r - h'\\ddot\\phi) + \\sum m_{u,i}(\\dot v + x_i \\dot r + u r) = \\sum F_{y,i}

    I_{z} \\dot r + \\sum m_{u,i} x_i (\\dot v + x_i \\dot r + u r) = \\sum x_i F_{y,i}

Steady-state consequences (tested): roll gradient and axle load transfers
(:func:`models.handling.steady_state_cornering`), the linear bicycle model's yaw
rate gain for linear tyres.

Path following: states ``e_y`` (offset from the path, left positive) and
``e_psi`` (heading error) with ``e_y' = v + u e_psi`` and ``e_psi' = r - u kappa``;
an optional feedback steer ``delta_fb = -k_y (e_y + T_p (u e_psi + v))`` holds a
skidpad radius (``k_y = 0`` elsewhere).

Left out
--------
Kinematic camber and camber thrust, compliance steer, Ackermann
and toe (both front wheels steer by the mean angle), aligning moment and steering
compliance, longitudinal tyre forces, drive/brake and drag (constant speed), the
tyre's own roll compliance shifting the roll axis, the yaw of the body relative to
the wheels that an inclined roll axis implies, products of inertia, aero
ride-height and pitch sensitivity (the downforce is constant at the run's speed
and acts on the roll axis at the axles), large-angle terms (small angles
throughout; lateral forces are not projected through the steer angle), the
wheel's scrub motion and the change of roll-centre height with travel.

References
----------
.. [1] W. F. Milliken, D. L. Milliken, *Race Car Vehicle Dynamics*, SAE, 1995,
   ch. 16-18 (roll centres, geometric and elastic load transfer, roll gradient).
.. [2] T. D. Gillespie, *Fundamentals of Vehicle Dynamics*, SAE, 1992, ch. 6, 8.
.. [3] H. B. Pacejka, *Tire and Vehicle Dynamics*, 3rd ed., 2012, ch. 1, 7.
.. [4] L. Kostrzewski, MSc thesis, Wroclaw 2021, ch. 4: 7-DOF ride
   model with lateral dynamics, RT12e data.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from damperopt.models.integrate import discretise
from damperopt.models.ride import G_ACC, DamperTable
from damperopt.models.tyres import TyreLateral
from damperopt.errors import InputError

__all__ = ["WHEELS", "FullCar", "full_car_from_vehicle", "FullCarRun", "simulate_full_car", "OUTPUTS",
           "required_handling_keys", "static_loads", "step_rule", "full_car_stepper"]

WHEELS = ("FL", "FR", "RL", "RR")
_PAIR = (1, 0, 3, 2)
_AXLE = (0, 0, 1, 1)

# state layout
_S, _D, _V = 0, 4, 8          # s (4), d (4), velocities (9): z', phi', theta', zu'(4), v, r
_IZ, _IPHI, _ITH, _IZU, _IV, _IR = 8, 9, 10, 11, 15, 16
_PHI, _DEL, _EY, _EPSI, _AL = 17, 18, 19, 20, 21
N_STATES = 25
# inputs: zr' (4), delta_ff' , u kappa
N_INPUTS = 6
_U_ZR, _U_DEL, _U_PATH = 0, 4, 5
# residuals: r_s (4), r_t (4), delta Fy (4)
N_RESID = 12

#: Outputs of :func:`simulate_full_car`, per wheel (``fz_FL``...) and whole car.
OUTPUTS = (tuple(f"{k}_{w}" for k in ("fz", "body_acc", "travel", "damper_velocity", "fy", "slip_angle")
                 for w in WHEELS)
           + ("lateral_acceleration", "yaw_rate", "roll_angle", "roll_rate", "pitch_angle_rate", "heave_rate",
              "road_wheel_angle", "lateral_velocity", "path_offset", "heading_error"))


def required_handling_keys(axles=("front", "rear")) -> list:
    """Vehicle keys the handling model needs (dotted paths)."""
    keys = ["sprung_mass", "wheelbase", "weight_distribution_front", "cg_height", "inertia.roll",
            "inertia.pitch", "inertia.yaw", "steering_ratio"]
    for a in axles:
        keys += [f"{a}.track", f"{a}.unsprung_mass", f"{a}.roll_centre_height", f"{a}.tyre.vertical_rate",
                 f"{a}.tyre.radius", f"{a}.tyre.lateral"]
    return keys


@dataclass(frozen=True)
class FullCar:
    """A batch of full cars at one forward speed, with its linear part built.

    Attributes
    ----------
    speed : float
        Forward speed u [m/s].
    p : dict
        Parameter arrays (batch,) or (batch, 4) [SI]: ``ms, Ix, Iy, Iz, wb, a, b, h,
        hp`` (CG height above the roll axis), ``x, y`` (wheel positions), ``mu,
        kw, cw0`` (wheel rate, reference wheel damping), ``mr, kt, ct, hrc, rw,
        karb, track, gap, kbs, inertance, fz0`` (static tyre loads incl. aero),
        ``aero`` (downforce per wheel), ``ratio`` (steering), ``sigma``.
    tyres : TyreLateral
        Lateral tyre parameters shaped (batch, 4).
    c0 : ndarray (batch, 4)
        Damper reference rates at the shaft held in the state matrix [N s/m].
    damper : DamperBatch
        Laws of the (batch*4) dampers, member-major, wheels FL, FR, RL, RR.
    A, B, E : ndarray
        ``x' = A x + B u + E r`` (batch, n, n), (batch, n, m), (batch, n, q).
    C : ndarray (batch, p, n+m+q)
        Output map over ``[x, u, r]`` (outputs :data:`OUTPUTS`, deviations from static
        except ``fz`` which is absolute).
    feedback : tuple
        ``(k_y [rad/m], T_p [s])`` of the path-holding steer.
    """

    speed: float
    p: dict
    tyres: TyreLateral
    c0: np.ndarray
    damper: object
    A: np.ndarray
    B: np.ndarray
    E: np.ndarray
    C: np.ndarray
    feedback: tuple = (0.0, 0.0)
    outputs: tuple = field(default=OUTPUTS)

    @property
    def batch(self) -> int:
        return self.A.shape[0]

    def output_index(self, name: str) -> int:
        return self.outputs.index(name)


def static_loads(p: dict, g: float = G_ACC) -> np.ndarray:
    """Static tyre loads (batch, 4) [N]: sprung share + unsprung weight + downforce."""
    ms, wdf = p["ms"], p["wdf"]
    share = np.stack([wdf, wdf, 1 - wdf, 1 - wdf], axis=-1) / 2.0
    return ms[:, None] * g * share + p["mu"] * g + p["aero"]


def _as_list(vehicles):
    from damperopt.models.vehicle import Vehicle
    return [vehicles] if isinstance(vehicles, Vehicle) else list(vehicles)


REFERENCE_DAMPING_RATIO = 0.85
"""Damping ratio (damper form) of the shared linear reference: near the tyre-load optimum
of a Formula Student corner (0.84 for the URE05e quarter car), where accuracy matters most."""


def full_car_from_vehicle(vehicles, speed: float, feedback: tuple = (0.0, 0.0), g: float = G_ACC,
                          purpose: str = "the full-car handling model", common_reference: bool = True) -> FullCar:
    """Build a batch of full cars from vehicles that share everything but (possibly) dampers.

    Parameters
    ----------
    vehicles : Vehicle or sequence of Vehicle
        One per batch member (any parameter may differ).
    speed : float
        Constant forward speed [m/s], > 0.
    feedback : (k_y, T_p)
        Path-holding steer gain [rad/m] and preview time [s] (0 = open loop).
    g : float
        [m/s^2]
    purpose : str
        Quoted in the message when a key is missing.
    common_reference : bool
        Hold one linear damper reference per wheel in the state matrix that depends on
        the corner alone, ``c0 = REFERENCE_DAMPING_RATIO * 2 sqrt(k m_s)`` at the
        damper, so that a batch that differs only in its dampers shares one linear part
        and steps with one matrix product (about 3x faster); each member's own law
        enters through the residual force, with a first-order error of order
        ``h |dF/dv - c0| / (2 MR^2 m_u)`` (:mod:`models.integrate`): about 0.2 % of
        fz_dlc within +-600 N s/m of c0 at 1 ms, 1 % at 3500 N s/m away. The
        reference never depends on the other members of the batch, so a member's
        result does not either (the optimiser memoises evaluations; tested). False:
        each member holds its own law's secant rate (exact for linear dampers).

    Returns
    -------
    FullCar

    Raises
    ------
    InputError
        A key the model needs is missing, a non-physical value (a static tyre load
        <= 0, a roll stiffness that cannot hold the body against gravity).
    """
    from damperopt.models.dampers import DamperBatch
    from damperopt.models.quarter_car import reference_damping
    from damperopt.models.vehicle import require_fields

    if not (np.isfinite(speed) and speed > 0):
        raise InputError(f"speed = {speed!r}: must be > 0 [m/s]", field="speed")
    vs = _as_list(vehicles)
    if not vs:
        raise InputError("vehicles: need at least one vehicle")
    for v in vs:
        require_fields(v, required_handling_keys(), purpose)
    nb = len(vs)

    def whole(fn):
        return np.array([fn(v) for v in vs], float)

    def corners(fn):
        return np.array([[fn(v.front), fn(v.front), fn(v.rear), fn(v.rear)] for v in vs], float)

    p = {}
    p["ms"], p["wb"], p["wdf"], p["h"] = whole(lambda v: v.sprung_mass), whole(lambda v: v.wheelbase), \
        whole(lambda v: v.weight_distribution_front), whole(lambda v: v.cg_height)
    p["Ix"], p["Iy"], p["Iz"] = (whole(lambda v, k=k: getattr(v.inertia, k)) for k in ("roll", "pitch", "yaw"))
    p["ratio"] = whole(lambda v: v.steering_ratio)
    p["a"] = (1 - p["wdf"]) * p["wb"]
    p["b"] = p["wdf"] * p["wb"]
    p["track"] = corners(lambda ax: ax.track)
    p["x"] = np.stack([p["a"], p["a"], -p["b"], -p["b"]], axis=-1)
    p["y"] = p["track"] * np.array([0.5, -0.5, 0.5, -0.5])
    p["mu"] = corners(lambda ax: ax.unsprung_mass)
    p["mr"] = corners(lambda ax: ax.motion_ratio)
    p["kw"] = corners(lambda ax: ax.spring_rate) / p["mr"] ** 2
    p["kt"] = corners(lambda ax: ax.tyre.vertical_rate)
    p["ct"] = corners(lambda ax: ax.tyre.vertical_damping)
    p["hrc"] = corners(lambda ax: ax.roll_centre_height)
    p["rw"] = corners(lambda ax: ax.tyre.radius)
    p["karb"] = corners(lambda ax: ax.anti_roll_stiffness)
    p["inertance"] = corners(lambda ax: ax.inertance)
    p["gap"] = corners(lambda ax: np.inf if ax.bump_stop is None else ax.bump_stop.gap)
    p["kbs"] = corners(lambda ax: 0.0 if ax.bump_stop is None else ax.bump_stop.rate)
    p["sigma"] = corners(lambda ax: ax.tyre.lateral.relaxation_length)
    p["roll_steer"] = corners(lambda ax: ax.roll_steer)
    p["bump_steer"] = corners(lambda ax: ax.bump_steer)
    p["hra"] = p["wdf"] * p["hrc"][:, 0] + (1 - p["wdf"]) * p["hrc"][:, 2]
    p["hp"] = p["h"] - p["hra"]
    aero = np.zeros((nb, 4))
    for i, v in enumerate(vs):
        if v.aero is not None:
            f = 0.5 * v.aero.air_density * speed**2 * v.aero.cl_a
            bf = v.aero.balance_front
            aero[i] = [f * bf / 2, f * bf / 2, f * (1 - bf) / 2, f * (1 - bf) / 2]
    p["aero"] = aero
    p["fz0"] = static_loads(p, g)
    p["g"] = g
    bad = np.argwhere(~(p["fz0"] > 0))
    if bad.size:
        b, w = bad[0]
        raise InputError(f"static tyre load {WHEELS[w]} = {p['fz0'][b, w]:.4g} N: must be > 0 (the car must rest "
                         f"on its tyres; check aero.cl_a and the masses)", field="aero.cl_a")
    kroll = 0.5 * p["kw"][:, 0] * p["track"][:, 0] ** 2 + p["karb"][:, 0] \
        + 0.5 * p["kw"][:, 2] * p["track"][:, 2] ** 2 + p["karb"][:, 2]
    if np.any(kroll <= p["ms"] * g * p["hp"]):
        raise InputError(f"roll stiffness = {kroll.min():.4g} N m/rad: must exceed m_s g h' = "
                         f"{(p['ms'] * g * p['hp']).max():.4g} N m/rad (springs and bars cannot hold the body "
                         f"upright)", field="front.anti_roll_stiffness")
    tyres = TyreLateral.from_specs([ax.tyre.lateral for v in vs for ax in (v.front, v.front, v.rear, v.rear)],
                                   sides=("left", "right") * (2 * nb))
    tyres = tyres.reshape((nb, 4))
    specs = [ax.damper for v in vs for ax in (v.front, v.front, v.rear, v.rear)]
    damper = DamperBatch.from_specs(specs)
    keys = [s.model_dump_json() for s in specs]
    first = {}
    for k, s in zip(keys, specs):
        first.setdefault(k, s)
    order = list(first)
    unique = DamperBatch.from_specs([first[k] for k in order])
    where = {k: i for i, k in enumerate(order)}
    p["damper_index"] = np.array([where[k] for k in keys], np.intp).reshape(nb, 4)
    p["damper_unique"] = unique
    if common_reference:
        # fixed by the corner alone, never by the other members of the batch
        from damperopt.models.vehicle import corner_sprung_mass

        msc = np.array([[corner_sprung_mass(v, a) for a in ("front", "front", "rear", "rear")] for v in vs])
        c0 = REFERENCE_DAMPING_RATIO * 2.0 * np.sqrt(p["kw"] * p["mr"] ** 2 * msc)
    else:
        c0 = reference_damping(damper, 4 * nb).reshape(nb, 4)
    p["cw0"] = c0 / p["mr"] ** 2
    A, B, E, C = _build(p, tyres, speed, feedback)
    return FullCar(float(speed), p, tyres, c0, damper, A, B, E, C, tuple(map(float, feedback)))


def _kinematic_steer(p: dict, i: int, xcol):
    """Roll steer and bump steer of wheel ``i`` [rad] as a linear form over the state.

    ``delta_i = -eps_axle phi + sign(y_i) beta_axle w_i``: roll steer ``eps``
    [rad/rad] turns the axle to the right (towards the outside of a left turn) when
    the body rolls to the right (``phi > 0``), i.e. towards the outside of the turn
    for outward roll; ``phi`` is the body roll angle about the ground (the tyres' roll
    compliance included). Bump steer ``beta`` [rad/m] toes the wheel out (left wheel
    to the left, right wheel to the right) by ``beta w_i`` for wheel travel ``w_i =
    -s_i`` [m], compression positive. Returns the list of nonzero terms (rows over
    ``[x, u, r]``): zero coefficients add nothing, so the matrices are bit-identical to
    a car without the keys.
    """
    eps, beta = p["roll_steer"][:, i], p["bump_steer"][:, i]
    terms = []
    if np.any(eps != 0):
        terms.append(-eps[:, None] * xcol(_PHI))
    if np.any(beta != 0):
        side = np.sign(p["y"][:, i])
        terms.append(-(side * beta)[:, None] * xcol(_S + i))  # sign(y) beta w_i, w_i = -s_i
    return terms


def _build(p: dict, tyres: TyreLateral, u: float, feedback):
    """Linear part and output map (see the module Notes for the equations)."""
    nb = p["ms"].shape[0]
    n, m, q = N_STATES, N_INPUTS, N_RESID
    K = n + m + q
    nv = 9
    x_, y_ = p["x"], p["y"]
    mu = p["mu"]
    ky, tp = feedback

    def e(i):
        v = np.zeros((nb, K))
        v[:, i] = 1.0
        return v

    def ev(i):
        v = np.zeros((nb, nv))
        v[:, i] = 1.0
        return v

    xcol = lambda i: e(i)  # noqa: E731
    ucol = lambda j: e(n + j)  # noqa: E731
    rcol = lambda l: e(n + m + l)  # noqa: E731
    C0 = tyres.stiffness(p["fz0"])  # (nb, 4) [N/rad]
    p["C0"] = C0

    # velocity-level forms over z (x part) and acceleration forms over V' (nv)
    G = np.stack([np.ones((nb, 4)), y_, -x_], axis=-1)  # (nb, 4, 3)
    sdot, sddot = [], []
    for i in range(4):
        f = sum(G[:, i, j][:, None] * xcol(_IZ + j) for j in range(3)) - xcol(_IZU + i)
        sdot.append(f)
        a = np.zeros((nb, nv))
        a[:, :3] = G[:, i, :]
        a[:, 3 + i] -= 1.0
        sddot.append(a)
    delta = xcol(_DEL) - ky * (xcol(_EY) + tp * (u * xcol(_EPSI) + xcol(_IV)))
    alpha_kin, alpha = [], []
    for i in range(4):
        ak = -(xcol(_IV) + x_[:, i][:, None] * xcol(_IR)) / u
        if i < 2:
            ak = ak + delta
        for term in _kinematic_steer(p, i, xcol):
            ak = ak + term
        alpha_kin.append(ak)
        relaxed = p["sigma"][:, i] > 0
        alpha.append(np.where(relaxed[:, None], xcol(_AL + i), ak))
    Fy = [C0[:, i][:, None] * alpha[i] + rcol(8 + i) for i in range(4)]
    ay_x = [u * xcol(_IR) for i in range(4)]          # non-acceleration part of a_y,i
    ay_a = [ev(7) + x_[:, i][:, None] * ev(8) for i in range(4)]  # over V'
    L_x = [Fy[i] - mu[:, i][:, None] * ay_x[i] for i in range(4)]
    L_a = [-mu[:, i][:, None] * ay_a[i] for i in range(4)]
    jf = -(p["hrc"] / y_)  # J = jf L
    J_x = [jf[:, i][:, None] * L_x[i] for i in range(4)]
    J_a = [jf[:, i][:, None] * L_a[i] for i in range(4)]
    Q_x, Q_a = [], []
    for i in range(4):
        j = _PAIR[i]
        c = (p["rw"][:, i] / (2 * y_[:, i]))[:, None]
        Q_x.append(c * (mu[:, i][:, None] * ay_x[i] + mu[:, j][:, None] * ay_x[j]))
        Q_a.append(c * (mu[:, i][:, None] * ay_a[i] + mu[:, j][:, None] * ay_a[j]))
    Fs_x, Fs_a = [], []
    for i in range(4):
        j = _PAIR[i]
        karb = (p["karb"][:, i] / p["track"][:, i] ** 2)[:, None]
        f = -p["kw"][:, i][:, None] * xcol(_S + i) - p["cw0"][:, i][:, None] * sdot[i] \
            - karb * (xcol(_S + i) - xcol(_S + j)) + rcol(i)
        Fs_x.append(f)
        Fs_a.append(-p["inertance"][:, i][:, None] * sddot[i])
    Ft = [-p["kt"][:, i][:, None] * xcol(_D + i) - p["ct"][:, i][:, None] * (xcol(_IZU + i) - ucol(_U_ZR + i))
          + rcol(4 + i) for i in range(4)]

    F = np.zeros((nb, nv, K))
    Fa = np.zeros((nb, nv, nv))
    hmr = p["h"][:, None] - p["hrc"]
    for i in range(4):
        F[:, 0] += Fs_x[i] + J_x[i]
        Fa[:, 0] += Fs_a[i] + J_a[i]
        F[:, 1] += y_[:, i][:, None] * Fs_x[i] + hmr[:, i][:, None] * L_x[i]
        Fa[:, 1] += y_[:, i][:, None] * Fs_a[i] + hmr[:, i][:, None] * L_a[i]
        F[:, 2] += -x_[:, i][:, None] * (Fs_x[i] + J_x[i])
        Fa[:, 2] += -x_[:, i][:, None] * (Fs_a[i] + J_a[i])
        F[:, 3 + i] = Ft[i] - Fs_x[i] - J_x[i] + Q_x[i]
        Fa[:, 3 + i] = -Fs_a[i] - J_a[i] + Q_a[i]
        F[:, 7] += Fy[i]
        F[:, 8] += x_[:, i][:, None] * Fy[i]
    F[:, 1] += (p["ms"] * p["g"] * p["hp"])[:, None] * xcol(_PHI)
    mtot = p["ms"] + mu.sum(-1)
    smx = (mu * x_).sum(-1)
    F[:, 7] -= (mtot * u)[:, None] * xcol(_IR)
    F[:, 8] -= (smx * u)[:, None] * xcol(_IR)
    M0 = np.zeros((nb, nv, nv))
    M0[:, 0, 0], M0[:, 1, 1], M0[:, 2, 2] = p["ms"], p["Ix"], p["Iy"]
    for i in range(4):
        M0[:, 3 + i, 3 + i] = mu[:, i]
    M0[:, 7, 7], M0[:, 7, 8], M0[:, 7, 1] = mtot, smx, -p["ms"] * p["hp"]
    M0[:, 8, 7], M0[:, 8, 8] = smx, p["Iz"] + (mu * x_**2).sum(-1)
    Vdot = np.linalg.solve(M0 - Fa, F)  # (nb, nv, K): V' over [x, u, r]

    Z = np.zeros((nb, n, K))  # state derivative over [x, u, r]
    for i in range(4):
        Z[:, _S + i] = sdot[i]
        Z[:, _D + i] = xcol(_IZU + i) - ucol(_U_ZR + i)
    Z[:, _V:_V + nv] = Vdot
    Z[:, _PHI] = xcol(_IPHI)
    Z[:, _DEL] = ucol(_U_DEL)
    Z[:, _EY] = xcol(_IV) + u * xcol(_EPSI)
    Z[:, _EPSI] = xcol(_IR) - ucol(_U_PATH)
    for i in range(4):
        relaxed = p["sigma"][:, i] > 0
        sig = np.where(relaxed, p["sigma"][:, i], 1.0)
        rate = np.where(relaxed, u / sig, 0.0)[:, None]
        Z[:, _AL + i] = rate * (alpha_kin[i] - xcol(_AL + i))
    A, B, E = Z[:, :, :n], Z[:, :, n:n + m], Z[:, :, n + m:]

    rows = {}
    for i, w in enumerate(WHEELS):
        rows[f"fz_{w}"] = Ft[i]  # + fz0 added by the caller
        rows[f"body_acc_{w}"] = np.einsum("bj,bjk->bk", G[:, i, :], Vdot[:, :3, :])
        rows[f"travel_{w}"] = -xcol(_S + i) / p["mr"][:, i][:, None]
        rows[f"damper_velocity_{w}"] = -sdot[i] / p["mr"][:, i][:, None]
        rows[f"fy_{w}"] = Fy[i]
        rows[f"slip_angle_{w}"] = alpha[i]
    rows["lateral_acceleration"] = Vdot[:, 7] + u * xcol(_IR)
    rows["yaw_rate"] = xcol(_IR)
    rows["roll_angle"] = xcol(_PHI)
    rows["roll_rate"] = xcol(_IPHI)
    rows["pitch_angle_rate"] = xcol(_ITH)
    rows["heave_rate"] = xcol(_IZ)
    rows["road_wheel_angle"] = delta
    rows["lateral_velocity"] = xcol(_IV)
    rows["path_offset"] = xcol(_EY)
    rows["heading_error"] = xcol(_EPSI)
    C = np.stack([rows[k] for k in OUTPUTS], axis=1)
    return A, B, E, C


def step_rule(car: FullCar) -> tuple[float, float]:
    """Recommended and largest step [s] (the corner rule of :func:`models.ride.step_rule`).

    ``omega_nl`` is the largest of the tyre lift-off rate ``sqrt(kt/mu)``, the bump
    stop ``sqrt(kbs/MR^2/mu)``, the damper law's departure from its reference
    ``|dF/dv - c0|/MR^2/mu`` and the tyre-law departure ``|C(Fz) - C0| / (m u)``
    (bounded by ``C0 / (m_u u)`` at lift-off, through the relaxation rate ``u/sigma``).
    """
    p = car.p
    mu, mr = p["mu"], p["mr"]
    w = np.sqrt(p["kt"] / mu)
    kbs = np.where(np.isfinite(p["gap"]), p["kbs"], 0.0)
    w = np.maximum(w, np.sqrt(kbs / mr**2 / mu))
    v = np.linspace(-2.0, 2.0, 401)
    unique, index = p["damper_unique"], p["damper_index"]
    F = np.asarray(unique.force(np.broadcast_to(v, (len(unique), v.size)).copy()), float)
    dF = (np.diff(F, axis=-1) / np.diff(v))[index]  # (batch, 4, 400)
    slope = np.abs(dF - car.c0[:, :, None]).max(axis=-1)
    w = np.maximum(w, slope / mr**2 / mu)
    relax = np.where(p["sigma"] > 0, car.speed / np.where(p["sigma"] > 0, p["sigma"], 1.0), 0.0)
    w = np.maximum(w, relax)
    wmax = float(np.max(w))
    return 0.2 / wmax, 2.0 / wmax


def _is_shared(car: FullCar) -> bool:
    """True when every batch member has the same linear part (only the laws differ)."""
    return all(np.array_equal(M, np.broadcast_to(M[:1], M.shape)) for M in (car.A, car.B, car.E, car.C))


def full_car_stepper(car: FullCar, step: float):
    """The full car as a :class:`models.core.Stepper`: exact discretisation of the linear
    part (one matrix when the batch shares it, :func:`_is_shared`), the four corners'
    residual forces and the lateral tyre law minus its linear reference ``C0``."""
    from damperopt.models.core import Corners, Stepper, Tyres, sparse_form

    p, nb = car.p, car.batch
    n = N_STATES
    shared = _is_shared(car)
    disc = discretise(car.A[:1], car.B[:1], car.E[:1], step) if shared else discretise(car.A, car.B, car.E, step)
    M = sparse_form(np.concatenate([disc.Phi, disc.Gu, disc.Gr], axis=-1))
    dv = [car.output_index(f"damper_velocity_{w}") for w in WHEELS]
    sa = [car.output_index(f"slip_angle_{w}") for w in WHEELS]
    T = lambda a: np.ascontiguousarray(np.asarray(a).T)  # noqa: E731  (nb, 4) -> (4, nb)
    unique = p["damper_unique"]
    table = DamperTable.build(unique, len(unique))
    ty = car.tyres
    tyres = Tyres(*(T(np.broadcast_to(getattr(ty, f), (nb, 4))) for f in
                    ("is_linear", "nominal_load", "peak_friction", "friction_load_sensitivity",
                     "cornering_stiffness", "cornering_stiffness_load_sensitivity", "shape_factor")),
                  reference=T(p["C0"]), slip=sparse_form(car.C[:, sa, :n]),
                  mf=np.ascontiguousarray(np.broadcast_to(ty.mf, (nb, 4, ty.mf.shape[-1])).transpose(1, 0, 2))
                  if np.any(ty.is_mf) else None)
    finite = np.isfinite(p["gap"])
    corners = Corners(
        s_index=np.arange(_S, _S + 4), d_index=np.arange(_D, _D + 4), zu_index=np.arange(_IZU, _IZU + 4),
        velocity=sparse_form(car.C[:, dv, :n]), inv_mr=T(1.0 / p["mr"]), c0=T(car.c0),
        offset=T(np.asarray(car.damper.force(np.zeros(4 * nb)), float).reshape(nb, 4)),
        gap=T(np.where(finite, p["gap"], 0.0)), kbs=T(np.where(finite, p["kbs"], 0.0)), fz0=T(p["fz0"]),
        kt=T(p["kt"]), ct=T(p["ct"]), table=table, law_index=T(p["damper_index"]), tyres=tyres,
        # a diverging run (a car that spun off a skidpad) must reach the divergence
        # check, not break the table look-up: non-finite velocities read the law at rest
        sanitise=True)
    return Stepper(float(step), M, n, N_INPUTS, corners)


@dataclass(frozen=True)
class FullCarRun:
    """Result of :func:`simulate_full_car`.

    Attributes
    ----------
    time : ndarray (T,)
        Sample times [s] of the kept outputs (every ``keep_every`` steps).
    outputs : dict
        Name -> (T, batch) arrays for the names asked for.
    final_state : ndarray (batch, n)
    step : float
        [s]
    """

    time: np.ndarray
    outputs: dict
    final_state: np.ndarray
    step: float


def simulate_full_car(car: FullCar, step: float, road_velocity=None, steer_rate=None, path_rate=None,
                      steps: int | None = None, keep=("lateral_acceleration", "yaw_rate"), keep_every: int = 1,
                      on_outputs=None, x0=None, limit: float = 1.0e4) -> FullCarRun:
    """Integrate a batch of full cars with fixed step.

    Parameters
    ----------
    car : FullCar
    step : float
        [s]; see :func:`step_rule`.
    road_velocity : ndarray (steps, 4) or (steps, batch, 4), optional
        Road height rates under FL, FR, RL, RR held over each step [m/s] (flat if None).
    steer_rate : ndarray (steps,), optional
        Rate of the feed-forward *road-wheel* angle [rad/s] held over each step.
    path_rate : ndarray (steps,), optional
        Yaw rate of the path ``u kappa`` [rad/s] (skidpad path following).
    steps : int, optional
        Number of steps when no input array fixes it.
    keep : sequence of str
        Outputs (:data:`OUTPUTS`) to keep as traces.
    keep_every : int
        Keep every n-th sample.
    on_outputs : callable, optional
        ``on_outputs(k0, Y)`` with ``Y`` dict name -> (T, batch) of *all* outputs for
        the chunk's steps ``k0 ..`` (for accumulating metrics without keeping traces).
        The arrays are views of the core's output buffer, valid during the call only
        (the next chunk overwrites them): copy what must be kept.
    x0 : ndarray (batch, n), optional
        Initial state (deviation from static straight running); zero by default.
    limit : float
        Divergence limit on any state.

    Returns
    -------
    FullCarRun

    Raises
    ------
    InputError
        A step above the stability limit, a diverging run, unknown output names.
    """
    lengths = [len(a) for a in (road_velocity, steer_rate, path_rate) if a is not None]
    if steps is None:
        if not lengths:
            raise InputError("steps: give the number of steps or an input array")
        steps = lengths[0]
    if any(L != steps for L in lengths):
        raise InputError(f"inputs: all input arrays must have {steps} steps, got {lengths}")
    unknown = [k for k in keep if k not in car.outputs]
    if unknown:
        raise InputError(f"keep: unknown outputs {unknown}; valid: {', '.join(car.outputs)}", field="keep")
    rec, largest = step_rule(car)
    if not (step > 0) or step > largest:
        raise InputError(f"step = {step!r}: must be > 0 and <= {largest:.3g} s for this vehicle; use step <= "
                         f"{rec:.3g} s", field="step")
    nb = car.batch
    rv = None if road_velocity is None else np.asarray(road_velocity, float)
    per_member = rv is not None and rv.ndim == 3
    U = np.zeros((steps, nb, N_INPUTS) if per_member else (steps, N_INPUTS))
    if rv is not None:
        U[..., :4] = rv
    if steer_rate is not None:
        U[..., _U_DEL] = np.asarray(steer_rate, float)[:, None] if per_member else steer_rate
    if path_rate is not None:
        U[..., _U_PATH] = np.asarray(path_rate, float)[:, None] if per_member else path_rate
    from damperopt.models.core import run, sparse_form

    stepper = full_car_stepper(car, step)
    rows = list(range(len(car.outputs))) if on_outputs is not None else [car.output_index(k) for k in keep]
    C = car.C[:, rows, :]
    O = np.concatenate([C, np.zeros(C.shape[:2] + (3 * 4,))], axis=-1)
    const = np.zeros((len(rows), nb))
    fz_names = {car.output_index(f"fz_{w}"): i for i, w in enumerate(WHEELS)}
    for j, r in enumerate(rows):
        if r in fz_names:
            const[j] = car.p["fz0"][:, fz_names[r]]
    kcol = [rows.index(car.output_index(k)) for k in keep]
    kept = {k: [] for k in keep}
    times = []

    def on_chunk(k0, Y):
        T = Y.shape[0]
        if on_outputs is not None:
            on_outputs(k0, {name: Y[:, j] for j, name in enumerate(car.outputs)})
        sel = np.arange((-k0) % keep_every, T, keep_every)
        if sel.size and kcol:
            for name, j in zip(keep, kcol):
                kept[name].append(Y[sel, j])  # a copy (fancy index): the buffer is reused
            times.append((k0 + sel) * step)

    x_init = np.zeros((nb, N_STATES)) if x0 is None else np.asarray(x0, float)
    xf = run(stepper, x_init, U, outputs=sparse_form(O), const=const, on_chunk=on_chunk if rows else None,
             limit=limit, recommended=rec)
    time = np.concatenate(times) if times else np.zeros(0)
    outs = {k: (np.concatenate(v, axis=0) if v else np.zeros((0, nb))) for k, v in kept.items()}
    return FullCarRun(time, outs, xf, step)
