"""Full-car scenarios: straight line, skidpad, step/ramp/pulse steer, sine sweep.

Each runner takes one vehicle or a batch of vehicles (typically differing in
their dampers) and a scenario spec (docs/scenarios.md), runs
:func:`models.full_car.simulate_full_car` and returns metrics per batch member:

- ride metrics per wheel ``FL, FR, RL, RR`` (:mod:`models.metrics`: fz_rms, fz_dlc,
  fz_mean, lift_off_fraction, body_acc_rms, travel_rms/peak, damper_velocity_rms,
  histogram, drift) over the analysis window;
- handling metrics over the window: ``fz_mean`` per wheel [N], ``roll_angle_mean``
  [rad] (positive rolling towards the right side, as in a left-hand turn),
  ``lateral_acceleration_mean`` [m/s^2], ``yaw_rate_mean`` [rad/s],
  ``steering_wheel_angle_mean`` [deg], ``speed`` [m/s];
- for step and ramp steer the ISO 7401 metrics (:mod:`models.iso7401`), for pulse
  steer the pulse metrics, for the sweep gain and phase against frequency.

Skidpad: the car enters the circle over ``transition`` seconds (steer and path
curvature ramped together), runs ``settle`` seconds more, and the metrics are
taken over the next ``duration`` seconds. It holds the radius with the computed
steady-state steer (:func:`steady_state_cornering`) plus a small path feedback
(:data:`SKIDPAD_FEEDBACK`). ``direction: both`` runs clockwise and
counterclockwise and reports both. A skidpad the tyres cannot hold is not an
error: the result has ``slid: true`` and says why. A run that diverges (the core
raises :class:`~damperopt.errors.SimulationDiverged`) left the circle: the batch's
members are then run one by one, and each member that diverges alone slid, with NaN
metrics; the others keep their own results.

The specs are registered, with their runners, in :mod:`models.scenario_registry`.
"""

from __future__ import annotations

from typing import Any, Literal

import numpy as np
from pydantic import Field

from damperopt.errors import InputError, SimulationDiverged
from damperopt.jsonio import finite
from damperopt.models.full_car import WHEELS, full_car_from_vehicle, simulate_full_car
from damperopt.models.ride import G_ACC
from damperopt.models.scenarios import StraightLine
from damperopt.models.tyres import TyreLateral
from damperopt.spec import Spec

__all__ = ["Skidpad", "StepSteer", "RampSteer", "PulseSteer", "SineSweep", "parse_handling_scenario", "run_full_car_scenario", "steady_state_cornering",
           "SKIDPAD_FEEDBACK", "skidpad", "step_steer", "straight_line", "steer_input"]

#: Path-holding feedback of the skidpad: closed-loop natural frequency [rad/s] and damping ratio [-]
#: of the lateral offset; gain ``k_y = omega^2 L / u^2`` [rad/m], preview ``T_p = 2 zeta / omega`` [s].
SKIDPAD_FEEDBACK = {"omega": 1.5, "zeta": 0.7}

Pos = Field(gt=0, allow_inf_nan=False)


class _Handling(Spec):
    step: float = Field(0.001, gt=0, le=0.01, description="[s] fixed time step")
    road: dict | None = None


# The straight line is the ride models' spec (models.scenarios.StraightLine); on the full car
# the rear track is delayed by wheelbase / speed and the step is at most 0.01 s (the registry's limit).


class Skidpad(_Handling):
    """Steady cornering on a circle (give two of radius, speed, lateral_acceleration)."""

    kind: Literal["skidpad"]
    radius: float | None = Field(None, gt=0, allow_inf_nan=False)
    speed: float | None = Field(None, gt=0, allow_inf_nan=False)
    lateral_acceleration: float | None = Field(None, gt=0, allow_inf_nan=False)
    direction: Literal["clockwise", "counterclockwise", "both"] = "clockwise"
    duration: float = Field(40.0, gt=0)
    settle: float = Field(3.0, ge=0)
    transition: float = Field(1.0, gt=0)


class _Steer(_Handling):
    speed: float = Pos
    steering_wheel_angle: float = Field(allow_inf_nan=False, description="[deg]")
    delay: float = Field(0.5, ge=0, description="[s] straight running before the input")


class StepSteer(_Steer):
    """ISO 7401 step steer (J-turn)."""

    kind: Literal["step_steer"]
    ramp_time: float = Field(0.1, gt=0, le=0.5)
    duration: float = Field(3.0, gt=0)
    limits: dict | None = None
    spin_sideslip: float = Field(15.0, gt=0, le=90, allow_inf_nan=False,
                                 description="body sideslip beyond which the car counts as spun [deg]")


class RampSteer(_Steer):
    kind: Literal["ramp_steer"]
    steering_wheel_rate: float = Field(gt=0, allow_inf_nan=False, description="[deg/s]")
    duration: float = Field(4.0, gt=0)
    limits: dict | None = None
    spin_sideslip: float = Field(15.0, gt=0, le=90, allow_inf_nan=False,
                                 description="body sideslip beyond which the car counts as spun [deg]")


class PulseSteer(_Steer):
    kind: Literal["pulse_steer"]
    period: float = Field(0.4, gt=0, le=5.0)
    duration: float = Field(3.0, gt=0)


class SineSweep(_Steer):
    kind: Literal["sine_sweep"]
    f_start: float = Field(0.2, gt=0)
    f_end: float = Field(2.0, gt=0)
    duration: float = Field(20.0, gt=0)


def parse_handling_scenario(data: Any, where: str = "scenario"):
    """Validate a full-car scenario mapping; unknown kinds list the valid ones."""
    from damperopt.models.scenario_registry import parse_for

    return parse_for(data, "full", where)


def _vehicles(vehicles):
    from damperopt.models.vehicle import Vehicle
    return [vehicles] if isinstance(vehicles, Vehicle) else list(vehicles)


# --- steady state ----------------------------------------------------------------------------

def steady_state_cornering(car, lateral_acceleration: float, curvature: float, g: float = G_ACC) -> dict:
    """Closed-form steady cornering of a :class:`~models.full_car.FullCar` (member 0).

    Parameters
    ----------
    car : FullCar
    lateral_acceleration : float
        a_y = u^2 kappa, signed (left positive) [m/s^2].
    curvature : float
        Path curvature kappa, left positive [1/m].

    Returns
    -------
    dict
        ``roll_angle`` [rad], ``load_transfer`` (front, rear) [N] (``(Fz_right -
        Fz_left)/2``, positive in a left turn), ``geometric``, ``elastic``,
        ``unsprung`` parts [N], ``fz`` per wheel [N], ``axle_force`` (front, rear)
        [N], ``slip_angle`` (front, rear) [rad], ``road_wheel_angle`` [rad],
        ``holds`` (bool: the tyres can give the axle forces).

    Notes
    -----
    Per axle a (front f, rear r) with track t, suspension roll stiffness
    ``K_s = k_w t^2 / 2 + K_arb``, tyre roll stiffness ``K_t = k_t t^2 / 2``, lateral
    force through the roll centre ``L_a`` (``L_f = m_s a_y wdf``, ``L_r = m_s a_y (1 - wdf)``)
    and direct moment ``G_a = L_a h_rc + 2 m_u a_y r_w``:

    .. math::
        \\phi = \\frac{m_s a_y h' + \\sum_a K_{s,a} G_a / (K_{s,a} + K_{t,a})}
                     {\\sum_a K_{s,a} K_{t,a} / (K_{s,a} + K_{t,a}) - m_s g h'}

        \\Delta F_{z,a} = [K_{s,a}(\\phi - \\psi_a) + G_a] / t_a,\\quad
        \\psi_a = (K_{s,a}\\phi + G_a) / (K_{s,a} + K_{t,a})

    The axle forces follow from lateral and yaw balance, the slip angles from the
    tyre law at the two wheels' loads, and the steer from
    ``delta = L kappa + alpha_f - alpha_r``.
    """
    p = {k: (v[0] if isinstance(v, np.ndarray) and v.ndim >= 1 and v.shape[0] == car.batch else v)
         for k, v in car.p.items()}
    ay = float(lateral_acceleration)
    ms, wdf, hp = p["ms"], p["wdf"], p["hp"]
    out = {"geometric": [], "elastic": [], "unsprung": []}
    Ks, Kt, Gm, tr = [], [], [], []
    for a, i in (("front", 0), ("rear", 2)):
        t = p["track"][i]
        Ks.append(0.5 * p["kw"][i] * t**2 + p["karb"][i])
        Kt.append(0.5 * p["kt"][i] * t**2)
        La = ms * ay * (wdf if a == "front" else 1 - wdf)
        Gm.append(La * p["hrc"][i] + 2 * p["mu"][i] * ay * p["rw"][i])
        tr.append(t)
        out["geometric"].append(La * p["hrc"][i] / t)
        out["unsprung"].append(2 * p["mu"][i] * ay * p["rw"][i] / t)
    Ks, Kt, Gm, tr = map(np.array, (Ks, Kt, Gm, tr))
    num = ms * ay * hp + np.sum(Ks * Gm / (Ks + Kt))
    den = np.sum(Ks * Kt / (Ks + Kt)) - ms * g * hp
    phi = num / den
    psi = (Ks * phi + Gm) / (Ks + Kt)
    dfz = (Ks * (phi - psi) + Gm) / tr
    out["elastic"] = list(Ks * (phi - psi) / tr)
    fz = p["fz0"].copy().astype(float)
    # left wheels (FL, RL) lose, right wheels gain in a left turn (a_y > 0)
    fz[0] -= dfz[0]
    fz[1] += dfz[0]
    fz[2] -= dfz[1]
    fz[3] += dfz[1]
    mu, x = p["mu"], p["x"]
    mtot = ms + mu.sum()
    a_, b_ = p["a"], p["b"]
    smx = float((mu * x).sum())
    # Fy_f + Fy_r = m_tot a_y;  a Fy_f - b Fy_r = smx a_y
    Fyf = ay * (mtot * b_ + smx) / (a_ + b_)
    Fyr = mtot * ay - Fyf
    ty = TyreLateral(*(np.asarray(getattr(car.tyres, f))[0] for f in car.tyres.__dataclass_fields__))
    alphas, holds = [], True
    for (i, j), F in (((0, 1), Fyf), ((2, 3), Fyr)):
        sub = TyreLateral(*(np.asarray(getattr(ty, f))[[i, j]] for f in ty.__dataclass_fields__))
        fzp = fz[[i, j]]
        cap = sub.peak_force(fzp)
        from damperopt.models.tyres import peak_slip_angle
        amax = peak_slip_angle(sub, np.maximum(fzp, 1.0))
        amax = float(np.min(np.where(np.isfinite(amax), amax, 0.5)))
        amax = min(amax, 0.5)
        total = lambda al: float(np.sum(sub.force(al, fzp)))  # noqa: E731
        target = abs(F)
        if total(amax) < target or np.any(fzp <= 0):
            holds = False
            alphas.append(np.sign(F) * amax)
            continue
        lo, hi = 0.0, amax
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            if total(mid) < target:
                lo = mid
            else:
                hi = mid
        alphas.append(np.sign(F) * 0.5 * (lo + hi))
        del cap
    delta = (a_ + b_) * curvature + alphas[0] - alphas[1]
    out.update({"roll_angle": float(phi), "load_transfer": [float(d) for d in dfz], "fz": fz.tolist(),
                "axle_force": [float(Fyf), float(Fyr)], "slip_angle": [float(a) for a in alphas],
                "road_wheel_angle": float(delta), "holds": bool(holds)})
    out["geometric"] = [float(v) for v in out["geometric"]]
    out["elastic"] = [float(v) for v in out["elastic"]]
    out["unsprung"] = [float(v) for v in out["unsprung"]]
    return out


# --- metrics ---------------------------------------------------------------------------------

_KEEP_MEANS = ("roll_angle", "lateral_acceleration", "yaw_rate", "road_wheel_angle")


class _Window:
    """Accumulates ride metrics (via :class:`models.metrics.RideAccumulator`) and means."""

    def __init__(self, car, k_start: int, k_end: int | None = None):
        from damperopt.models.metrics import RideAccumulator
        self.car, self.k_start, self.k_end = car, k_start, k_end
        self.ride = RideAccumulator(car.batch, WHEELS, car.p["fz0"])
        self.sums = {k: np.zeros(car.batch) for k in _KEEP_MEANS}
        self.ey_max = np.zeros(car.batch)
        self.n = 0

    def __call__(self, k0, Y):
        T = next(iter(Y.values())).shape[0]
        j0 = max(self.k_start - k0, 0)
        j1 = T if self.k_end is None else min(max(self.k_end - k0, 0), T)
        if j0 >= j1:
            return
        sl = slice(j0, j1)
        # (T, n_wheels, batch): the accumulator's batch-last layout
        stack = lambda key: np.stack([Y[f"{key}_{w}"][sl] for w in WHEELS], axis=1)  # noqa: E731
        self.ride.add(stack("fz"), stack("body_acc"), stack("travel"), stack("damper_velocity"))
        for k in _KEEP_MEANS:
            self.sums[k] += Y[k][sl].sum(axis=0)
        self.ey_max = np.maximum(self.ey_max, np.abs(Y["path_offset"][sl]).max(axis=0))
        self.n += j1 - j0

    def metrics(self, member: int) -> dict:
        from damperopt.models.metrics import ride_metrics
        res = self.ride.result()
        res["wheels"] = WHEELS
        out = ride_metrics(res, member)
        n = max(self.n, 1)
        mean = {k: float(v[member] / n) for k, v in self.sums.items()}
        ratio = float(self.car.p["ratio"][member])
        out["handling"] = {
            "fz_mean": {w: out[w]["fz_mean"] for w in WHEELS},
            "roll_angle_mean": mean["roll_angle"],
            "lateral_acceleration_mean": mean["lateral_acceleration"],
            "yaw_rate_mean": mean["yaw_rate"],
            "steering_wheel_angle_mean": float(np.degrees(mean["road_wheel_angle"] * ratio)),
            "speed": self.car.speed,
        }
        return out


def _road_velocity(spec_road, speed, t, wheelbase, path=None, tracks=(None, None)):
    if spec_road is None:
        return None
    from damperopt.roads.profile import generate, parse_road
    from damperopt.roads.wheel_input import wheel_inputs
    road = generate(parse_road(spec_road, "scenario.road"))
    w = wheel_inputs(road, speed, t, wheelbase=wheelbase, start=float(road.x[0]), path=path,
                     track_front=tracks[0], track_rear=tracks[1])
    return np.diff(w.z, axis=1).T / (t[1] - t[0])  # (steps, 4)


# --- runners ---------------------------------------------------------------------------------

def straight_line(vehicles, spec: StraightLine) -> list:
    """Ride metrics of the full car on a straight two-track road (rear delayed)."""
    vs = _vehicles(vehicles)
    from damperopt.roads.profile import generate, parse_road
    road = generate(parse_road(spec.road, "scenario.road"))
    wb = float(vs[0].wheelbase) if vs[0].wheelbase else 0.0
    reach = float(road.x[-1] - road.x[0]) - wb
    duration = spec.duration if spec.duration is not None else 0.999 * reach / spec.speed
    steps = int(round(duration / spec.step))
    if steps * spec.step <= spec.settle:
        raise InputError(f"scenario.settle = {spec.settle!r}: must be shorter than the run ({duration:.3g} s)",
                         field="scenario.settle")
    car = full_car_from_vehicle(vs, spec.speed)
    t = np.arange(steps + 1) * spec.step
    rv = _road_velocity(spec.road, spec.speed, t, wb)
    win = _Window(car, int(round(spec.settle / spec.step)))
    simulate_full_car(car, spec.step, road_velocity=rv, keep=(), on_outputs=win)
    return [win.metrics(b) for b in range(car.batch)]


def _skidpad_one(vs, spec: Skidpad, direction: str, radius: float, speed: float) -> list:
    from damperopt.roads.skidpad import SkidpadPath
    ay = speed**2 / radius
    sgn = 1.0 if direction == "counterclockwise" else -1.0
    kappa = sgn / radius
    L = float(vs[0].wheelbase)
    w, z = SKIDPAD_FEEDBACK["omega"], SKIDPAD_FEEDBACK["zeta"]
    fb = (w**2 * L / speed**2, 2 * z / w)
    car = full_car_from_vehicle(vs, speed, feedback=fb)
    ss = steady_state_cornering(car, sgn * ay, kappa)
    h = spec.step
    n_tr = int(round(spec.transition / h))
    k_start = n_tr + int(round(spec.settle / h))
    steps = k_start + int(round(spec.duration / h))
    steer_rate = np.zeros(steps)
    steer_rate[:n_tr] = ss["road_wheel_angle"] / (n_tr * h)
    path_rate = np.full(steps, speed * kappa)
    path_rate[:n_tr] = speed * kappa * (np.arange(n_tr) + 0.5) / n_tr
    rv = None
    if spec.road is not None:
        t = np.arange(steps + 1) * h
        rv = _road_velocity(spec.road, speed, t, L, SkidpadPath(radius, direction),
                            (float(vs[0].front.track), float(vs[0].rear.track)))
    win = _Window(car, k_start)
    slid_msg = None
    try:
        simulate_full_car(car, h, road_velocity=rv, steer_rate=steer_rate, path_rate=path_rate, steps=steps,
                          keep=(), on_outputs=win, limit=1.0e6)
    except SimulationDiverged as exc:
        if len(vs) > 1:  # which members left the circle: each alone (a member's run does not depend on its batch)
            return [_skidpad_one([v], spec, direction, radius, speed)[0] for v in vs]
        slid_msg = f"the simulation left the circle and diverged ({exc})"
    out = []
    for b in range(car.batch):
        m = win.metrics(b) if slid_msg is None else _not_a_number(win.metrics(b))
        hd = m["handling"]
        reasons = []
        if slid_msg:
            reasons.append(slid_msg)
        else:
            if not ss["holds"]:
                reasons.append(f"the tyres cannot give the axle forces for a_y = {ay:.3g} m/s^2 at the "
                               "steady-state loads")
            if win.ey_max[b] > max(0.5, 0.1 * radius):
                reasons.append(f"the car left the path by up to {win.ey_max[b]:.3g} m")
            if abs(hd["yaw_rate_mean"] - speed * kappa) > 0.05 * abs(speed * kappa):
                reasons.append(f"mean yaw rate {hd['yaw_rate_mean']:.3g} rad/s instead of {speed * kappa:.3g}")
        m["slid"] = bool(reasons)
        m["slid_reason"] = "; ".join(reasons) if reasons else None
        m["direction"] = direction
        m["radius"] = radius
        m["steady_state"] = {k: ss[k] for k in ("roll_angle", "load_transfer", "road_wheel_angle", "holds")}
        out.append(m)
    return out


def _not_a_number(obj):
    """``obj`` with every number NaN (the metrics of a run that diverged)."""
    if isinstance(obj, dict):
        return {k: _not_a_number(v) for k, v in obj.items()}
    if isinstance(obj, list):
        return [_not_a_number(v) for v in obj]
    if isinstance(obj, (float, int)) and not isinstance(obj, bool):
        return float("nan")
    return obj


def skidpad(vehicles, spec: Skidpad) -> dict:
    """Skidpad runs, keyed by direction; each a list of per-member metrics.

    Raises
    ------
    InputError
        A vehicle without handling keys, a radius not larger than the track, a speed
        too low for the requested lateral acceleration, not exactly two of radius,
        speed and lateral acceleration.
    """
    vs = _vehicles(vehicles)
    from damperopt.models.full_car import required_handling_keys
    from damperopt.models.vehicle import require_fields
    for v in vs:
        require_fields(v, required_handling_keys(), "the skidpad scenario")
    given = [k for k in ("radius", "speed", "lateral_acceleration") if getattr(spec, k) is not None]
    if len(given) != 2:
        raise InputError(f"scenario: give exactly two of radius, speed and lateral_acceleration (got "
                         f"{', '.join(given) or 'none'})", field="scenario.radius")
    track = max(float(vs[0].front.track), float(vs[0].rear.track))
    if spec.radius is None:
        vmin = float(np.sqrt(spec.lateral_acceleration * track))
        radius = spec.speed**2 / spec.lateral_acceleration
        if radius <= track:
            raise InputError(f"scenario.speed = {spec.speed!r}: too low for lateral_acceleration = "
                             f"{spec.lateral_acceleration!r} m/s^2 (the radius u^2/a_y = {radius:.3g} m would be "
                             f"inside the track {track:g} m); must be > {vmin:.3g} m/s", field="scenario.speed")
        speed = spec.speed
    else:
        radius = spec.radius
        if radius <= track:
            raise InputError(f"scenario.radius = {radius!r}: must be larger than the track ({track:g} m)",
                             field="scenario.radius")
        speed = spec.speed if spec.speed is not None else float(np.sqrt(spec.lateral_acceleration * radius))
    if speed < 1.0:
        raise InputError(f"scenario.speed = {speed!r}: must be >= 1 m/s (the slip angles divide by the speed)",
                         field="scenario.speed")
    dirs = ("clockwise", "counterclockwise") if spec.direction == "both" else (spec.direction,)
    return {d: _skidpad_one(vs, spec, d, radius, speed) for d in dirs}


def steer_input(spec, step: float) -> np.ndarray:
    """Steering-wheel angle [deg] at ``t = k step`` for a steer scenario (``steps + 1`` samples)."""
    steps = int(round(spec.duration / step))
    t = np.arange(steps + 1) * step
    tt = t - spec.delay
    A = spec.steering_wheel_angle
    if spec.kind == "step_steer":
        swa = A * np.clip(tt / spec.ramp_time, 0.0, 1.0)
    elif spec.kind == "ramp_steer":
        swa = np.sign(A) * np.clip(tt * spec.steering_wheel_rate, 0.0, abs(A))
    elif spec.kind == "pulse_steer":
        swa = np.where((tt >= 0) & (tt <= spec.period), A * np.sin(2 * np.pi * tt / spec.period), 0.0)
    elif spec.kind == "sine_sweep":
        D = spec.duration - spec.delay
        ph = 2 * np.pi * (spec.f_start * tt + (spec.f_end - spec.f_start) * tt**2 / (2 * D))
        swa = np.where(tt >= 0, A * np.sin(ph), 0.0)
    else:
        raise InputError(f"scenario.kind = {spec.kind!r}: not a steer input")
    return swa


def step_steer(vehicles, spec, keep_traces: bool = False) -> list:
    """Step, ramp, pulse steer or sine sweep on a flat (or given) road; metrics per member."""
    from damperopt.models import iso7401
    from damperopt.models.full_car import required_handling_keys
    from damperopt.models.vehicle import require_fields
    vs = _vehicles(vehicles)
    for v in vs:
        require_fields(v, required_handling_keys(), f"the {spec.kind} scenario")
    if spec.speed < 1.0:
        raise InputError(f"scenario.speed = {spec.speed!r}: must be >= 1 m/s", field="scenario.speed")
    car = full_car_from_vehicle(vs, spec.speed)
    h = spec.step
    swa = steer_input(spec, h)
    steps = swa.size - 1
    ratio = car.p["ratio"]
    if np.any(ratio != ratio[0]):
        raise InputError("steering_ratio: a batch must share one steering ratio")
    steer_rate = np.radians(np.diff(swa)) / h / ratio[0]
    t = np.arange(steps + 1) * h
    rv = _road_velocity(spec.road, spec.speed, t, float(vs[0].wheelbase)) if spec.road else None
    keep = ("lateral_acceleration", "yaw_rate", "roll_angle", "roll_rate", "road_wheel_angle", "lateral_velocity") \
        + tuple(f"fz_{w}" for w in WHEELS) + tuple(f"damper_velocity_{w}" for w in WHEELS)
    k_start = int(round(max(spec.duration - 0.5, spec.delay) / h)) if spec.kind in ("step_steer", "ramp_steer") \
        else int(round(spec.delay / h))
    win = _Window(car, k_start)
    run = simulate_full_car(car, h, road_velocity=rv, steer_rate=steer_rate, steps=steps, keep=keep,
                            on_outputs=win)
    tt = run.time
    sw_deg = np.degrees(run.outputs["road_wheel_angle"] * ratio[None, :])
    out = []
    for b in range(car.batch):
        m = win.metrics(b)
        resp = {"yaw_rate": run.outputs["yaw_rate"][:, b],
                "lateral_acceleration": run.outputs["lateral_acceleration"][:, b]}
        if spec.kind in ("step_steer", "ramp_steer"):
            t0 = iso7401.time_origin(tt, sw_deg[:, b])
            state = iso7401.limit_state(tt, t0, spec.speed, resp["yaw_rate"], resp["lateral_acceleration"],
                                        run.outputs["lateral_velocity"][:, b],
                                        spin_sideslip=float(np.radians(spec.spin_sideslip)))
            iso = iso7401.step_steer_metrics(tt, sw_deg[:, b], resp, spec.limits, state=state)
            iso["roll_angle"] = (iso7401.step_response_metrics(tt, run.outputs["roll_angle"][:, b], iso["t0"])
                                 if state["steady"] else dict(iso7401.NO_STEADY_STATE))
            iso["roll_rate_peak"] = float(np.max(np.abs(run.outputs["roll_rate"][:, b])))
            iso["passes"] = bool(iso["yaw_rate"]["passes"] and iso["lateral_acceleration"]["passes"])
            m["iso7401"] = iso
        elif spec.kind == "pulse_steer":
            m["pulse"] = {k: iso7401.pulse_response_metrics(tt, sw_deg[:, b], y) for k, y in resp.items()}
        else:
            k0 = int(round(spec.delay / h))
            m["sweep"] = {k: iso7401.sweep_response(tt[k0:], sw_deg[k0:, b], y[k0:], spec.f_start, spec.f_end)
                          for k, y in resp.items()}
        m["damper_velocity_peak"] = {w: float(np.max(np.abs(run.outputs[f"damper_velocity_{w}"][:, b])))
                                     for w in WHEELS}
        if keep_traces:
            m["traces"] = {"t": tt, "steering_wheel_angle_deg": sw_deg[:, b],
                           **{k: v[:, b] for k, v in run.outputs.items()}}
        out.append(m)
    return out


def run_full_car_scenario(vehicles, scenario, keep_traces: bool = False) -> dict:
    """Run any full-car scenario; ``{"model": "full", "scenario": kind, "results": ...}``.

    ``results`` is a list of per-member metric dicts, or for a skidpad a dict keyed by
    direction of such lists.
    """
    from damperopt.models.scenario_registry import entry

    spec = parse_handling_scenario(scenario)
    return {"model": "full", "scenario": spec.kind, "results": entry(spec.kind, "full").simulate(
        vehicles, spec, keep_traces)}


def _without_traces(obj):
    """``obj`` without its ``traces`` blocks (time histories are not part of the metrics document)."""
    if isinstance(obj, dict):
        return {k: _without_traces(v) for k, v in obj.items() if k != "traces"}
    return obj


def simulate_metrics(vehicle, scenario, keep_traces: bool = False) -> dict:
    """The ``damperopt simulate --model full`` document for one vehicle.

    Returns
    -------
    dict
        ``{"model": "full", "scenario": kind, "metrics": {...}}``: per-wheel ride
        metrics under ``FL, FR, RL, RR``, ``handling`` (docs/scenarios.md keys) and the
        scenario's own block (``iso7401``, ``pulse``, ``sweep``; ``slid`` on a skidpad);
        a skidpad with ``direction: both`` has one such block per direction. With
        ``keep_traces`` the steer scenarios also return ``traces`` (not JSON).
    """
    out = run_full_car_scenario(vehicle, scenario, keep_traces=keep_traces)
    res = out.pop("results")
    if isinstance(res, dict):
        metrics = {d: r[0] for d, r in res.items()}
    else:
        metrics = res[0]
    traces = metrics.get("traces") if isinstance(metrics, dict) else None
    doc = {"model": "full", "scenario": out["scenario"], "metrics": finite(_without_traces(metrics))}
    if traces is not None:
        doc["traces"] = traces
    return doc
