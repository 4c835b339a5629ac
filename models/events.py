"""Event scenarios: a kerb strike, braking and acceleration, on the quarter, half and full car.

Kinds (registered in :mod:`models.scenario_registry` for the ride family and the full car):

- ``kerb``: the car at constant speed over a kerb (:class:`roads.events.KerbShape`:
  ``half_sine | step | ramp``, ``height``, ``length``, ``tracks``) on a flat road or on
  the scenario's own road. The front wheels reach the kerb ``before`` seconds into the
  run, the rear wheels ``wheelbase / speed`` later. Quarter car: the corner runs on the
  kerb's track (the right one for ``tracks: right``, otherwise the left); half car: the
  side that meets the kerb (both its wheels, with the wheelbase delay); full car: each
  wheel on its own track, so a one-sided kerb is a roll input.
- ``braking`` and ``acceleration``: a longitudinal acceleration profile ``a_x(t)``
  [m/s^2] (zero until ``start``, a linear ramp-in over ``ramp``, ``hold``, a linear
  release over ``release``; negative for braking), applied as longitudinal load
  transfer at the sprung CG height, at constant forward speed (the speed change of a
  short event is not modelled: the road passes at ``speed`` throughout).

Longitudinal load transfer and anti geometry
---------------------------------------------
The inertial force ``-m a_x`` of the sprung mass at the CG height ``h`` gives the pitch
moment ``-m a_x h`` (nose down under braking) and moves the load
``dW = -m a_x h / L`` from the rear tyres to the front (``m`` the sprung mass of the
model: the whole car's for the full car, one side's for the half car, the corner's
share for the quarter car; the unsprung masses' own transfer at the wheel-centre height
goes straight to the tyres and is not modelled). Following Milliken & Milliken, *Race
Car Vehicle Dynamics* (SAE 1995), ch. 17 (anti-dive, anti-squat and anti-lift as
percentages), the anti fraction ``A`` of an axle is the share of that axle's load
transfer carried by the suspension links instead of the springs: under braking the
axle's ``anti_dive`` (front: anti-dive; rear: anti-lift), under acceleration its
``anti_squat`` (rear: anti-squat; front: anti-lift), each in [0, 1]. In the model the
event is a vertical force pair at each axle (per wheel, the axle's half on the full car):

- on the body at the front wheel ``-(1 - A_f) dW``, on the front wheel ``-A_f dW``;
- on the body at the rear wheel ``+(1 - A_r) dW``, on the rear wheel ``+A_r dW``.

The body forces are the pitch moment ``dW L`` (as ``-dW`` at the front and ``+dW`` at
the rear) plus the link reactions ``+A_f dW`` and ``-A_r dW``; the wheel forces are the
link reactions' opposites. In equilibrium the front springs take ``(1 - A_f) dW`` more
load, the rear ``(1 - A_r) dW`` less, and each tyre the full ``dW``, so the pitch angle
(positive nose down) is

.. math::
    \\theta = \\frac{dW}{L}\\left(\\frac{1 - A_f}{k_{w,f}} + \\frac{1}{k_{t,f}}
              + \\frac{1 - A_r}{k_{w,r}} + \\frac{1}{k_{t,r}}\\right)

with the axle's wheel rate ``k_w`` and tyre rate ``k_t`` (two wheels on the full
car's axle: twice the per-wheel rates; the anti-roll bars do not act in pitch). With
``A = 0`` this is ``m a_x h / L`` over the pitch stiffness ``L^2 / (1/k_f + 1/k_r)`` of
the ride rates (springs in series with tyres). The force pair enters the model through
its existing linear input matrices: one more input column, ``a_x``, built from the
columns of the residual forces (on the body at the wheel, on the wheel), so the
compiled loop is unchanged. A profile beyond what the tyres can transmit,
``|a_x| > mu g``, is refused (``mu``: the smallest ``tyre.lateral.peak_friction`` of
the vehicle, or :data:`DEFAULT_FRICTION` when the tyre data has none).

Metrics
-------
Over the event window (from the input's start: the front wheels reaching the kerb, or
the start of the ramp-in, to the end of the run), reduced chunk by chunk from the
core's outputs; per wheel ``[N], [m/s^2], [m], [m/s], [s]``, and for the body:

- the ride metrics (``fz_dlc``, ``fz_rms``, ``travel_peak``, ...; models.metrics);
- ``fz_min``, ``fz_peak`` [N]: smallest and largest tyre load; ``lift_off_time`` [s]:
  time with the tyre off the ground (Fz = 0); ``body_acc_peak`` [m/s^2]: largest
  |vertical body acceleration| at the wheel; ``damper_velocity_peak`` [m/s]: largest
  |damper velocity|;
- body: ``pitch_peak`` [rad] (largest |pitch|), ``pitch_rate_peak`` [rad/s],
  ``roll_rate_peak`` [rad/s] (0 where the model has no such motion), and
  ``settling_time`` [s] (:func:`models.bump.response_metrics`): from the input's start
  (kerb) or the end of the release (braking, acceleration) until the body coordinate
  (heave at the CG for a kerb, pitch for braking and acceleration; heave on the
  quarter car) stays within ``+- tolerance`` (default :data:`SETTLING_BAND` = 5 %) of
  the largest excursion from its final value (the mean of the last 5 % of the run);
  ``inf`` if it never settles within the run. Only that one coordinate's trace is kept
  for it (one value per step and member); everything else is reduced as it comes.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from types import SimpleNamespace
from typing import Any, Literal, Sequence

import numpy as np
from pydantic import Field

from damperopt.errors import InputError
from damperopt.roads.events import KerbShape
from damperopt.spec import Spec

__all__ = ["KerbScenario", "BrakingScenario", "AccelerationScenario", "EVENT_KINDS", "EVENT_WHEEL_METRICS",
           "EVENT_BODY_METRICS", "EVENT_METRICS", "SETTLING_BAND", "DEFAULT_FRICTION", "DEFAULT_DX",
           "EventRun", "simulate_event", "ax_profile", "check_event", "friction_limit", "pitch_equilibrium",
           "simulate_document", "simulate_members", "registry_runner"]

EVENT_KINDS = ("kerb", "braking", "acceleration")
#: Per-wheel event metrics (beside the ride metrics).
EVENT_WHEEL_METRICS = ("fz_min", "fz_peak", "lift_off_time", "body_acc_peak", "damper_velocity_peak")
#: Body event metrics (one value per member; in a ScenarioRun the same in every wheel column).
EVENT_BODY_METRICS = ("settling_time", "pitch_peak", "pitch_rate_peak", "roll_rate_peak")
EVENT_METRICS = EVENT_WHEEL_METRICS + EVENT_BODY_METRICS
#: Units of the event metrics.
UNITS = {"fz_min": "N", "fz_peak": "N", "lift_off_time": "s", "body_acc_peak": "m/s^2",
         "damper_velocity_peak": "m/s", "settling_time": "s", "pitch_peak": "rad", "pitch_rate_peak": "rad/s",
         "roll_rate_peak": "rad/s"}
SETTLING_BAND = 0.05
"""Default settling band: +-5 % of the body's largest excursion from its final value [-]."""
DEFAULT_FRICTION = 1.5
"""Tyre friction coefficient assumed when the tyre data gives none [-] (a Formula Student
slick's peak friction is 1.4-1.7)."""
DEFAULT_DX = 0.005
"""Sample spacing of the flat road laid under a kerb when the scenario gives no road [m]."""


class _Event(Spec):
    speed: float = Field(gt=0, allow_inf_nan=False, description="[m/s]")
    road: dict | None = None
    step: float = Field(0.001, gt=0, le=0.02, description="[s] fixed time step")
    tolerance: float = Field(SETTLING_BAND, gt=0, lt=1, description="[-] settling band")


class KerbScenario(_Event):
    """A kerb strike at constant speed (flat road unless ``road`` is given)."""

    kind: Literal["kerb"]
    kerb: KerbShape
    before: float = Field(0.2, ge=0, description="[s] run time before the front wheels reach the kerb")
    duration: float = Field(2.0, gt=0, description="[s] the whole run")


class _Longitudinal(_Event):
    a_x: float = Field(gt=0, allow_inf_nan=False, description="[m/s^2] magnitude of the longitudinal acceleration")
    start: float = Field(0.2, ge=0, description="[s] start of the ramp-in")
    ramp: float = Field(0.2, ge=0, description="[s] ramp-in time")
    hold: float = Field(1.0, ge=0, description="[s]")
    release: float = Field(0.2, ge=0, description="[s] ramp-out time")
    duration: float | None = Field(None, gt=0, description="[s] the whole run; default: 1.5 s after the release")


class BrakingScenario(_Longitudinal):
    """Braking: a_x = -``a_x`` during the hold (anti_dive fractions)."""

    kind: Literal["braking"]


class AccelerationScenario(_Longitudinal):
    """Acceleration: a_x = +``a_x`` during the hold (anti_squat fractions)."""

    kind: Literal["acceleration"]


def _end_of_release(spec) -> float:
    return spec.start + spec.ramp + spec.hold + spec.release


def _duration(spec) -> float:
    if spec.kind == "kerb":
        return spec.duration
    return spec.duration if spec.duration is not None else _end_of_release(spec) + 1.5


def check_event(spec, where: str = "scenario", vehicle=None) -> None:
    """Checks of an event spec that go beyond its fields (the registry calls it at parse time;
    a job passes its vehicle, so an a_x beyond the tyres is refused before anything runs).

    Raises
    ------
    InputError
        A kerb shorter than two road samples, a run too short for its profile, an ``a_x``
        beyond ``mu g`` of ``vehicle``'s tyres.
    """
    dx = DEFAULT_DX
    if spec.road is not None:
        from damperopt.roads.profile import parse_road

        dx = float(getattr(parse_road(spec.road, f"{where}.road"), "dx", DEFAULT_DX) or DEFAULT_DX)
    if spec.kind == "kerb":
        if spec.kerb.length < 2 * dx:
            raise InputError(f"{where}.kerb.length = {spec.kerb.length!r}: must be >= 2 road samples "
                             f"(2 dx = {2 * dx:.4g} m) [m]", field=f"{where}.kerb.length")
        if spec.duration <= spec.before:
            raise InputError(f"{where}.duration = {spec.duration!r}: must be > before = {spec.before} [s]",
                             field=f"{where}.duration")
        return
    end = _end_of_release(spec)
    if _duration(spec) <= end:
        raise InputError(f"{where}.duration = {spec.duration!r}: must be > start + ramp + hold + release = "
                         f"{end:.4g} [s]", field=f"{where}.duration")
    if vehicle is not None:
        from damperopt.models.ride import G_ACC
        _check_friction([vehicle], spec, G_ACC, where)


def ax_profile(spec, t) -> np.ndarray:
    """The longitudinal acceleration a_x(t) [m/s^2] of a braking or acceleration spec
    (negative for braking): 0, linear ramp-in, hold, linear release, 0."""
    t = np.asarray(t, float)
    sign = -1.0 if spec.kind == "braking" else 1.0
    t1, t2 = spec.start + spec.ramp, spec.start + spec.ramp + spec.hold
    t3 = t2 + spec.release
    up = np.clip((t - spec.start) / spec.ramp, 0.0, 1.0) if spec.ramp > 0 else (t >= spec.start).astype(float)
    down = np.clip((t3 - t) / spec.release, 0.0, 1.0) if spec.release > 0 else (t < t2).astype(float)
    shape = np.where(t < t1, up, np.where(t <= t2, 1.0, down))
    return sign * spec.a_x * shape


def friction_limit(vehicles) -> tuple[float, str]:
    """The smallest tyre friction coefficient of the vehicles and where it comes from."""
    mus = []
    for v in vehicles:
        for axle in ("front", "rear"):
            ax = getattr(v, axle)
            lat = None if ax.tyre is None else ax.tyre.lateral
            mu = None if lat is None else getattr(lat, "peak_friction", None)
            if mu is not None:
                mus.append(float(mu))
    if mus:
        return min(mus), "the tyres' peak_friction"
    return DEFAULT_FRICTION, f"the default tyre friction {DEFAULT_FRICTION} (the tyre data gives none)"


def _check_friction(vehicles, spec, g: float, where: str = "scenario") -> None:
    mu, source = friction_limit(vehicles)
    if spec.a_x > mu * g:
        raise InputError(f"{where}.a_x = {spec.a_x!r}: must be <= mu g = {mu * g:.4g} m/s^2 (mu = {mu:.3g} from "
                         f"{source}): the tyres cannot transmit more", field=f"{where}.a_x")


def _anti(vehicles, spec) -> np.ndarray:
    """(batch, 2) anti fractions of the front and rear axle for the spec's direction."""
    key = "anti_dive" if spec.kind == "braking" else "anti_squat"
    return np.array([[getattr(v.front, key), getattr(v.rear, key)] for v in vehicles], float)


def pitch_equilibrium(vehicle, a_x: float, model: str = "half") -> float:
    """Closed-form pitch angle [rad] (positive nose down) under a steady ``a_x`` [m/s^2]
    (negative braking): the module's formula, anti fractions of ``a_x``'s direction."""
    from damperopt.models.quarter_car import corner_parameters

    pf, pr = corner_parameters(vehicle, "front"), corner_parameters(vehicle, "rear")
    key = "anti_dive" if a_x < 0 else "anti_squat"
    af, ar = getattr(vehicle.front, key), getattr(vehicle.rear, key)
    L, h = float(vehicle.wheelbase), float(vehicle.cg_height)
    if model == "full":  # the whole car: two wheels per axle
        n, m = 2.0, float(vehicle.sprung_mass)
    else:  # one side: its two corners' sprung masses
        n, m = 1.0, float(pf["sprung_mass"][0] + pr["sprung_mass"][0])
    dW = -m * a_x * h / L
    kwf, kwr = (float(p["spring_rate"][0] / p["motion_ratio"][0] ** 2) * n for p in (pf, pr))
    ktf, ktr = (float(p["tyre_rate"][0]) * n for p in (pf, pr))
    return dW / L * ((1 - af) / kwf + 1 / ktf + (1 - ar) / kwr + 1 / ktr)


# --- road inputs ------------------------------------------------------------------------------

def _heights(spec, wheelbase: float, t: np.ndarray, base_dir=None) -> np.ndarray:
    """Road heights (4, n) under FL, FR, RL, RR at ``t`` (the kerb added; zeros on a flat run)."""
    from damperopt.roads.events import KerbEvent, apply_events
    from damperopt.roads.profile import Road, generate, parse_road
    from damperopt.roads.wheel_input import wheel_inputs

    kerb = spec.kind == "kerb"
    if spec.road is None and not kerb:
        return np.zeros((4, t.size))
    need = wheelbase + spec.speed * float(t[-1]) + 1.0
    if spec.road is None:
        road = generate({"kind": "flat", "length": need, "dx": DEFAULT_DX})
    else:
        road = generate(parse_road(spec.road, "scenario.road"), base_dir=base_dir)
    if kerb:
        at = float(road.x[0]) + wheelbase + spec.speed * spec.before
        ev = KerbEvent(kind="kerb", at=at, **spec.kerb.model_dump())
        zl, zr = apply_events(road.x, road.z_left, road.z_right, [ev])
        road = Road(road.x, zl, zr, road.dx)
    reach = float(road.x[-1] - road.x[0]) - wheelbase
    if spec.speed * float(t[-1]) > reach:
        raise InputError(f"scenario.duration = {float(t[-1])!r}: the road ({reach + wheelbase:.4g} m) ends before "
                         f"the run does at {spec.speed} m/s; must be <= {reach / spec.speed:.4g} s",
                         field="scenario.duration")
    return wheel_inputs(road, spec.speed, t, wheelbase=wheelbase, start=float(road.x[0])).z


def _side(spec) -> int:
    """0 (left) or 1 (right): the track a quarter or half car runs on."""
    return 1 if spec.kind == "kerb" and spec.kerb.tracks == "right" else 0


# --- the event accumulator --------------------------------------------------------------------

class _Peaks:
    """Per-wheel and body peaks reduced chunk by chunk (arrays (batch, nw) / (batch,))."""

    def __init__(self, batch: int, nw: int, step: float, static):
        # off the ground: the lift-off clamp leaves the load at 0 to round-off
        self.off = 1e-9 * np.asarray(static, float)
        self.fz_min = np.full((batch, nw), np.inf)
        self.fz_peak = np.full((batch, nw), -np.inf)
        self.lift = np.zeros((batch, nw))
        self.acc = np.zeros((batch, nw))
        self.vel = np.zeros((batch, nw))
        self.pitch = np.zeros(batch)
        self.pitch_rate = np.zeros(batch)
        self.roll_rate = np.zeros(batch)
        self.step = step

    def add(self, fz, acc, vel, pitch, pitch_rate, roll_rate):
        """Arrays (T, batch, nw) and (T, batch)."""
        self.fz_min = np.minimum(self.fz_min, np.maximum(fz.min(axis=0), 0.0))
        self.fz_peak = np.maximum(self.fz_peak, fz.max(axis=0))
        self.lift += (fz <= self.off).sum(axis=0) * self.step
        self.acc = np.maximum(self.acc, np.abs(acc).max(axis=0))
        self.vel = np.maximum(self.vel, np.abs(vel).max(axis=0))
        if pitch is not None:
            self.pitch = np.maximum(self.pitch, np.abs(pitch).max(axis=0))
            self.pitch_rate = np.maximum(self.pitch_rate, np.abs(pitch_rate).max(axis=0))
        if roll_rate is not None:
            self.roll_rate = np.maximum(self.roll_rate, np.abs(roll_rate).max(axis=0))


@dataclass(frozen=True)
class EventRun:
    """One event for a batch: per-wheel metrics (batch, nw) and body metrics (batch,).

    Attributes
    ----------
    wheels : tuple of str
    metrics : dict
        Ride metrics (models.metrics.RideAccumulator.result) and :data:`EVENT_WHEEL_METRICS`.
    body : dict
        :data:`EVENT_BODY_METRICS`, (batch,).
    settle_coordinate : str
        ``z`` (heave) or ``theta`` (pitch).
    traces : dict or None
        ``t`` (n,) and body coordinates (n, batch) when asked for.
    """

    wheels: tuple
    metrics: dict
    body: dict
    settle_coordinate: str
    traces: dict | None = None


def _window(spec, wheelbase: float) -> tuple[float, float]:
    """(start of the metric window, start of the settling measurement) [s]."""
    if spec.kind == "kerb":
        return spec.before, spec.before
    return spec.start, _end_of_release(spec)


def _finish(t, peaks, acc, settle, spec, wheelbase, model, traces):
    from damperopt.models.bump import response_metrics

    _, t_settle = _window(spec, wheelbase)
    x = np.concatenate(settle, axis=0)
    sm = response_metrics(t, x, target=0.0, initial=0.0, t_start=t_settle, tolerance=spec.tolerance)
    metrics = acc.result()
    metrics.update(fz_min=peaks.fz_min, fz_peak=peaks.fz_peak, lift_off_time=peaks.lift, body_acc_peak=peaks.acc,
                   damper_velocity_peak=peaks.vel)
    body = {"settling_time": sm["settling_time"], "pitch_peak": peaks.pitch, "pitch_rate_peak": peaks.pitch_rate,
            "roll_rate_peak": peaks.roll_rate}
    coord = "theta" if (spec.kind != "kerb" and model != "quarter") else "z"
    tr = {"t": t, coord: x} if traces else None
    return body, metrics, coord, tr


# --- ride models (quarter, half) --------------------------------------------------------------

def _simulate_ride(vehicles, spec, model: str, corner: str, traces: bool, base_dir=None) -> EventRun:
    from damperopt.models.core import run, sparse_form
    from damperopt.models.half_car import half_car_from_vehicle
    from damperopt.models.metrics import RideAccumulator
    from damperopt.models.quarter_car import corner_parameters, quarter_car_from_vehicle
    from damperopt.models.ride import DamperTable, ride_stepper, state_space, step_rule
    from damperopt.models.vehicle import require_fields

    longitudinal = spec.kind != "kerb"
    if longitudinal:
        for v in vehicles:
            require_fields(v, ["wheelbase", "cg_height", "front.corner_sprung_mass", "rear.corner_sprung_mass"],
                           f"the {spec.kind} scenario")
    if model == "quarter":
        rm = quarter_car_from_vehicle(vehicles, corner)
        wb = 0.0
    else:
        rm = half_car_from_vehicle(vehicles, speed=spec.speed)
        wbs = {float(v.wheelbase) for v in vehicles}
        if len(wbs) != 1:
            raise InputError(f"wheelbase = {sorted(wbs)}: a batch of vehicles on one road must share one wheelbase",
                             field="wheelbase")
        wb = wbs.pop()
    h = spec.step
    steps = int(round(_duration(spec) / h))
    t = np.arange(steps + 1) * h
    z = _heights(spec, wb, t, base_dir)
    side = _side(spec)
    zr = (z[side][:, None] if model == "quarter" else np.stack([z[side], z[2 + side]], axis=-1))  # (n+1, nc)
    nc, nb, B = rm.n_corners, rm.n_body, rm.batch
    lin, extra = state_space(rm)
    n = lin.A.shape[-1]
    # the a_x input: the load-transfer force pair through the residual-force columns
    col = np.zeros((B, n))
    if longitudinal:
        anti = _anti(vehicles, spec)
        pf, pr = corner_parameters(vehicles, "front"), corner_parameters(vehicles, "rear")
        m = pf["sprung_mass"] + pr["sprung_mass"]  # one side (half car), the corner's share (quarter)
        dW = -m * np.array([float(v.cg_height) for v in vehicles]) / np.array([float(v.wheelbase) for v in vehicles])
        axles = ("front", "rear") if model == "half" else (corner,)
        for i, axle in enumerate(axles):
            a = anti[:, ("front", "rear").index(axle)]
            s = -1.0 if axle == "front" else 1.0
            fb, fw = s * (1 - a) * dW, s * a * dW
            col += fb[:, None] * extra["E"][:, :, i] + (fb + fw)[:, None] * extra["E"][:, :, nc + i]
    Baug = np.concatenate([lin.B, col[:, :, None]], axis=-1)
    table = DamperTable.build(rm.damper, B * nc) if rm.damper is not None else None
    rec, largest = step_rule(rm, table)
    if h > largest:
        raise InputError(f"scenario.step = {h!r}: must be <= {largest:.3g} s for this vehicle; use step <= "
                         f"{rec:.3g} s", field="scenario.step")
    stepper = ride_stepper(rm, h, table, SimpleNamespace(A=lin.A, B=Baug), extra)
    stepper = replace(stepper, n_inputs=nc + 1)
    W = stepper.width
    u = np.zeros((steps, nc + 1))
    u[:, :nc] = np.diff(zr, axis=0) / h
    if longitudinal:
        u[:, nc] = ax_profile(spec, t[:-1] + 0.5 * h)
    from damperopt.models.ride import OUTPUT_KINDS
    no = len(OUTPUT_KINDS)
    CDF = np.concatenate([lin.C, lin.D, np.zeros((B, lin.C.shape[1], 1)), extra["F"]], axis=-1)
    G = rm.geometry
    Gp = np.linalg.pinv(G)  # (B, nb, nc)
    rows = 4 * nc + 2 * nb
    O = np.zeros((B, rows, W + 3 * nc))
    for i in range(nc):
        O[:, i, stepper.aux("fz", i)] = 1.0
        O[:, nc + i, :W] = CDF[:, no * i + 3, :]
        O[:, nc + i, n + nc] = np.einsum("bj,bj->b", G[:, i, :], col[:, 2 * nc:2 * nc + nb])
        O[:, 2 * nc + i, i] = -1.0 / rm.motion_ratio[:, i]
        O[:, 3 * nc + i, stepper.aux("velocity", i)] = 1.0
    for j in range(nb):
        O[:, 4 * nc + j, :nc] = Gp[:, j, :]
        O[:, 4 * nc + j, nc:2 * nc] = Gp[:, j, :]
        O[:, 4 * nc + nb + j, 2 * nc + j] = 1.0
    acc = RideAccumulator(B, rm.corner_names, rm.static_tyre_load)
    k0_win = int(round(_window(spec, wb)[0] / h))
    peaks = _Peaks(B, nc, h, rm.static_tyre_load)
    jz = 0 if not (longitudinal and model == "half") else 1
    settle = []

    def on_chunk(k0, Y):
        T = Y.shape[0]
        Ys = np.swapaxes(Y, 1, 2)  # (T, B, rows)
        qb = Ys[..., 4 * nc:4 * nc + nb] + np.einsum("bjc,tc->tbj", Gp, zr[k0:k0 + T])
        settle.append(np.array(qb[..., jz]))
        j0 = max(k0_win - k0, 0)
        if j0 >= T:
            return
        rate = Ys[j0:, :, 4 * nc + nb:]
        peaks.add(Ys[j0:, :, :nc], Ys[j0:, :, nc:2 * nc], Ys[j0:, :, 3 * nc:4 * nc],
                  qb[j0:, :, 1] if nb > 1 else None, rate[..., 1] if nb > 1 else None, None)

    run(stepper, np.zeros((B, n)), u, outputs=sparse_form(O), on_chunk=on_chunk, sums=acc,
        sum_cols=np.arange(4 * nc).reshape(4, nc), sum_from=k0_win, recommended=rec)
    body, metrics, coord, tr = _finish(t[:-1], peaks, acc, settle, spec, wb, model, traces)
    return EventRun(tuple(rm.corner_names), metrics, body, coord, tr)


# --- full car ---------------------------------------------------------------------------------

def _simulate_full(vehicles, spec, traces: bool, base_dir=None) -> EventRun:
    from damperopt.models import full_car as FC
    from damperopt.models.core import run, sparse_form
    from damperopt.models.metrics import RideAccumulator

    longitudinal = spec.kind != "kerb"
    car = FC.full_car_from_vehicle(vehicles, spec.speed, purpose=f"the full car's {spec.kind} scenario")
    wbs = {float(v.wheelbase) for v in vehicles}
    if len(wbs) != 1:
        raise InputError(f"wheelbase = {sorted(wbs)}: a batch of vehicles on one road must share one wheelbase",
                         field="wheelbase")
    wb = wbs.pop()
    h = spec.step
    rec, largest = FC.step_rule(car)
    if h > largest:
        raise InputError(f"scenario.step = {h!r}: must be <= {largest:.3g} s for this vehicle; use step <= "
                         f"{rec:.3g} s", field="scenario.step")
    steps = int(round(_duration(spec) / h))
    t = np.arange(steps + 1) * h
    z = _heights(spec, wb, t, base_dir).T  # (n+1, 4)
    p, B = car.p, car.batch
    n, m_in = FC.N_STATES, FC.N_INPUTS
    col = np.zeros((B, n))
    if longitudinal:
        anti = _anti(vehicles, spec)
        dW = -p["ms"] * p["h"] / p["wb"]  # per unit a_x, whole car
        for i in range(4):
            axle = FC._AXLE[i]
            a = anti[:, axle]
            s = -1.0 if axle == 0 else 1.0
            fb, fw = s * (1 - a) * dW / 2, s * a * dW / 2
            col += fb[:, None] * car.E[:, :, i] + (fb + fw)[:, None] * car.E[:, :, 4 + i]
    car2 = replace(car, B=np.concatenate([car.B, col[:, :, None]], axis=-1))
    stepper = replace(FC.full_car_stepper(car2, h), n_inputs=m_in + 1)
    Gw = np.stack([np.ones((B, 4)), p["y"], -p["x"]], axis=-1)  # (B, 4, 3): z, phi, theta at each wheel
    Gp = np.linalg.pinv(Gw)  # (B, 3, 4)
    names = [f"{k}_{w}" for k in ("fz", "body_acc", "travel", "damper_velocity") for w in FC.WHEELS] \
        + ["pitch_angle_rate", "roll_rate"]
    C = car.C[:, [car.output_index(k) for k in names], :]
    ax_out = np.zeros((B, len(names), 1))
    for i in range(4):
        ax_out[:, 4 + i, 0] = np.einsum("bj,bj->b", Gw[:, i, :], col[:, FC._IZ:FC._IZ + 3])
    C = np.concatenate([C[:, :, :n + m_in], ax_out, C[:, :, n + m_in:]], axis=-1)
    body = np.zeros((B, 3, C.shape[-1]))
    body[:, :, FC._S:FC._S + 4] = Gp
    body[:, :, FC._D:FC._D + 4] = Gp
    C = np.concatenate([C, body], axis=1)
    O = np.concatenate([C, np.zeros(C.shape[:2] + (12,))], axis=-1)
    const = np.zeros((O.shape[1], B))
    const[:4] = p["fz0"].T
    U = np.zeros((steps, m_in + 1))
    U[:, :4] = np.diff(z, axis=0) / h
    if longitudinal:
        U[:, m_in] = ax_profile(spec, t[:-1] + 0.5 * h)
    acc = RideAccumulator(B, FC.WHEELS, p["fz0"])
    k0_win = int(round(_window(spec, wb)[0] / h))
    peaks = _Peaks(B, 4, h, p["fz0"])
    jz = 2 if longitudinal else 0
    settle = []

    def on_chunk(k0, Y):
        T = Y.shape[0]
        Ys = np.swapaxes(Y, 1, 2)  # (T, B, rows)
        qb = Ys[..., 18:21] + np.einsum("bjc,tc->tbj", Gp, z[k0:k0 + T])
        settle.append(np.array(qb[..., jz]))
        j0 = max(k0_win - k0, 0)
        if j0 >= T:
            return
        peaks.add(Ys[j0:, :, 0:4], Ys[j0:, :, 4:8], Ys[j0:, :, 12:16], qb[j0:, :, 2], Ys[j0:, :, 16], Ys[j0:, :, 17])

    run(stepper, np.zeros((B, n)), U, outputs=sparse_form(O), const=const, on_chunk=on_chunk, sums=acc,
        sum_cols=np.arange(16).reshape(4, 4), sum_from=k0_win, recommended=rec, limit=1.0e4)
    bm, metrics, coord, tr = _finish(t[:-1], peaks, acc, settle, spec, wb, "full", traces)
    return EventRun(FC.WHEELS, metrics, bm, coord, tr)


def simulate_event(vehicles, spec, model: str, corner: str = "front", traces: bool = False,
                   base_dir=None) -> EventRun:
    """Run one event scenario for a batch of vehicles.

    Parameters
    ----------
    vehicles : Vehicle or sequence of Vehicle
    spec : KerbScenario, BrakingScenario or AccelerationScenario
    model : {"quarter", "half", "full"}
    corner : {"front", "rear"}
        The quarter car's corner.

    Raises
    ------
    InputError
        An a_x beyond the tyres (``scenario.a_x``), a missing vehicle key, a step beyond the
        model's limit, a road too short.
    """
    from damperopt.models.vehicle import Vehicle

    vs = [vehicles] if isinstance(vehicles, Vehicle) else list(vehicles)
    check_event(spec)
    if spec.kind != "kerb":
        from damperopt.models.ride import G_ACC
        _check_friction(vs, spec, G_ACC)
    if model == "full":
        return _simulate_full(vs, spec, traces, base_dir)
    if model not in ("quarter", "half"):
        raise InputError(f"model = {model!r}: must be one of quarter, half, full", field="model")
    return _simulate_ride(vs, spec, model, corner, traces, base_dir)


# --- registry runner and the simulate document ------------------------------------------------

def _wheel_columns(run_: EventRun, names: Sequence[str], axles_or_wheels: Sequence[str]) -> dict:
    cols = [run_.wheels.index(w) for w in axles_or_wheels]
    out = {k: np.asarray(run_.metrics[k])[:, cols] for k in names}
    for k, v in run_.body.items():
        out[k] = np.repeat(np.asarray(v, float)[:, None], len(cols), axis=1)
    return out


def registry_runner(vehicles, spec, model: str, axles: Sequence[str], traces: bool):
    """``runner(vehicles, spec, model, axles, traces) -> ScenarioRun`` for the registry: the ride
    and event metrics per column (body metrics repeated in every column)."""
    from damperopt.models.scenario_registry import HISTOGRAM, RIDE_METRICS, ScenarioRun

    names = RIDE_METRICS + (HISTOGRAM,) + EVENT_WHEEL_METRICS
    if model == "quarter":
        parts = [_wheel_columns(simulate_event(vehicles, spec, "quarter", corner=a), names, (a,)) for a in axles]
        metrics = {k: np.concatenate([p[k] for p in parts], axis=1) for k in parts[0]}
        return ScenarioRun(spec.kind, tuple(axles), metrics)
    r = simulate_event(vehicles, spec, model)
    wheels = tuple(axles) if model == "half" else \
        tuple(w for a in axles for w in (("FL", "FR") if a == "front" else ("RL", "RR")))
    return ScenarioRun(spec.kind, wheels, _wheel_columns(r, names, wheels))


def _member_doc(r: EventRun, member: int, model: str) -> dict:
    """Member ``member``'s metrics document: per wheel (ride and event metrics) and ``body``."""
    from damperopt.models.metrics import ride_metrics

    doc = ride_metrics(dict(r.metrics, wheels=r.wheels), member=member)
    for w, block in doc.items():
        if isinstance(block, dict) and w in r.wheels:
            i = r.wheels.index(w)
            block.update({k: float(r.metrics[k][member, i]) for k in EVENT_WHEEL_METRICS})
    body = {k: float(np.asarray(v)[member]) for k, v in r.body.items()}
    for k in {"quarter": ("pitch_peak", "pitch_rate_peak", "roll_rate_peak"), "half": ("roll_rate_peak",)}.get(
            model, ()):
        body.pop(k)
    doc["body"] = body
    return doc


def simulate_members(vehicles, spec, keep_traces: bool = False) -> list:
    """The full car's per-member metric documents (the registry's ``simulate`` of an event kind)."""
    r = simulate_event(vehicles, spec, "full")
    return [_member_doc(r, i, "full") for i in range(next(iter(r.body.values())).shape[0])]


def simulate_document(vehicle, doc: Any, model: str, corner: str = "front", base_dir=None) -> dict:
    """``damperopt simulate`` of an event scenario: ``model``, ``scenario``, ``metrics`` keyed by
    wheel (ride and event metrics) and ``body``."""
    from damperopt.models.scenario_registry import parse_for

    spec = parse_for(doc, model)
    r = simulate_event(vehicle, spec, model, corner=corner, base_dir=base_dir)
    return {"model": model, "scenario": spec.kind, "metrics": _member_doc(r, 0, model)}
