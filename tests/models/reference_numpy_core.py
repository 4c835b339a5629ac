"""The NumPy stepping core as it was before the compiled core (models.core), kept only as
the reference the compiled core is tested against (tests/models/test_core_agreement.py).

Copied verbatim from models/integrate.py (integrate), models/ride.py (residual_function,
simulate), models/full_car.py (_residual_function, _march_shared, simulate_full_car) and
models/metrics.py (RideAccumulator) at commit 6cf1e80; only the imports are adapted and the
divergence raises InputError as it did then. The model building (state space, damper
tables, step rules, discretisation) is the package's own, unchanged.
"""

from __future__ import annotations

import numpy as np

from damperopt.errors import InputError
from damperopt.models.full_car import (N_INPUTS, N_RESID, N_STATES, WHEELS, _D, _IZU, _U_DEL, _U_PATH, FullCarRun,
                                       _is_shared)
from damperopt.models.full_car import step_rule as full_step_rule
from damperopt.models.integrate import discretise
from damperopt.models.metrics import VELOCITY_BIN_EDGES
from damperopt.models.ride import (OUTPUT_KINDS, DamperTable, RideModel, RideResult, _blocks, check_physical,
                                  state_space, step_rule)
from damperopt.models.tyres import TyreLateral

class RideAccumulator:
    """Running sums for the ride metrics of ``nw`` wheels of a batch.

    Parameters
    ----------
    batch : int
    wheels : sequence of str
    static_load : ndarray (batch, nw)
        Static tyre load [N].
    edges : ndarray, optional
        Velocity histogram edges [m/s].
    """

    def __init__(self, batch: int, wheels, static_load, edges=VELOCITY_BIN_EDGES):
        self.wheels = tuple(wheels)
        nw = len(self.wheels)
        self.batch = batch
        # internal layout: (wheel, batch), batch last like the integrator
        self.static = np.ascontiguousarray(np.broadcast_to(np.asarray(static_load, float), (batch, nw)).T)
        self.edges = np.asarray(edges, float)
        self.n = 0
        z = lambda: np.zeros((nw, batch))  # noqa: E731
        self.s = {k: z() for k in ("fz", "acc", "travel", "vel")}
        self.ss = {k: z() for k in ("fz", "acc", "travel", "vel")}
        self.lift = z()
        self.peak = z()
        self.hist = np.zeros(nw * batch * (self.edges.size + 1))

    def add(self, fz, acc, travel, vel):
        """Add samples, each (T, n_wheels, batch): total tyre load [N], body acceleration
        [m/s^2], damper travel from static [m], damper velocity [m/s]."""
        T = fz.shape[0]
        if T == 0:
            return
        self.n += T
        fzd = fz - self.static  # sums about the static load keep precision
        for key, a in (("fz", fzd), ("acc", acc), ("travel", travel), ("vel", vel)):
            self.s[key] += a.sum(axis=0)
            self.ss[key] += np.einsum("twb,twb->wb", a, a)
        self.lift += (fz <= 0.0).sum(axis=0)
        np.maximum(self.peak, np.abs(travel).max(axis=0), out=self.peak)
        nbin = self.edges.size + 1
        idx = np.searchsorted(self.edges, vel, side="right")  # 0..len(edges)
        idx += nbin * np.arange(self.static.size).reshape(1, *self.static.shape)
        self.hist += np.bincount(idx.ravel(), minlength=self.hist.size)

    def result(self) -> dict:
        """Arrays of metrics, each (batch, nw); histogram (batch, nw, bins)."""
        n = max(self.n, 1)
        mean = {k: v / n for k, v in self.s.items()}
        std = {k: np.sqrt(np.clip(self.ss[k] / n - mean[k] ** 2, 0, None)) for k in self.s}
        T = lambda a: np.ascontiguousarray(a.T)  # noqa: E731
        nw = len(self.wheels)
        return {
            "fz_rms": T(std["fz"]),
            "fz_dlc": T(std["fz"] / self.static),
            "fz_mean": T(self.static + mean["fz"]),
            "lift_off_fraction": T(self.lift / n),
            "body_acc_rms": T(std["acc"]),
            "travel_rms": T(std["travel"]),
            "travel_peak": T(self.peak),
            "damper_velocity_rms": T(np.sqrt(self.ss["vel"] / n)),
            "drift": T(mean["travel"]),
            "damper_velocity_histogram": np.ascontiguousarray(
                self.hist.reshape(nw, self.batch, -1).transpose(1, 0, 2) / n),
            "samples": self.n,
        }


def integrate(disc: Discrete, x0, road_velocity, residual, on_chunk, chunk: int = 500,
              limit: float = 1.0e3, suggest_step: float | None = None):
    """Integrate a batch over a common (or per-member) road input.

    Internally the batch is the *last* axis (structure of arrays), so every state
    is a contiguous row and one step costs a handful of vector operations.

    Parameters
    ----------
    disc : Discrete
    x0 : ndarray (batch, n)
        Initial state.
    road_velocity : ndarray (steps, m) or (steps, batch, m)
        Input held over each step [m/s].
    residual : callable
        ``residual(x, u) -> (r, aux)`` with ``x`` (n, batch), ``u`` (m, batch or 1):
        the residual forces ``r`` (q, batch) at the start of a step and any
        auxiliary outputs ``aux`` (a, batch) worth keeping (damper velocity, tyre load).
    on_chunk : callable
        ``on_chunk(k0, Z, AUX)`` with ``Z`` (T, n+m+q, batch) = states, inputs and
        residual forces at the start of steps ``k0 .. k0+T-1`` and ``AUX`` (T, a, batch).
    chunk : int
        Steps per chunk.
    limit : float
        A state beyond this magnitude counts as divergence.
    suggest_step : float, optional
        Step [s] suggested in the divergence message.

    Returns
    -------
    ndarray (batch, n)
        The final state.

    Raises
    ------
    InputError
        If the run diverges or turns non-finite (step too large).
    """
    x = np.ascontiguousarray(np.asarray(x0, float).T)  # (n, B)
    n, nb = x.shape
    u_all = np.asarray(road_velocity, float)
    steps = u_all.shape[0]
    u_all = u_all[:, :, None] if u_all.ndim == 2 else np.swapaxes(u_all, 1, 2)  # (steps, m, B or 1)
    m = u_all.shape[1]
    q = disc.Gr.shape[-1]
    K = n + m + q
    Mt = np.ascontiguousarray(np.concatenate([disc.Phi, disc.Gu, disc.Gr], axis=-1).transpose(1, 2, 0))
    prod = np.empty((n, K, nb))
    Z = np.empty((chunk, K, nb))
    AUX = None
    with np.errstate(over="ignore", invalid="ignore"):
        for k0 in range(0, steps, chunk):
            T = min(chunk, steps - k0)
            for j in range(T):
                z = Z[j]
                z[:n] = x
                z[n:n + m] = u_all[k0 + j]
                r, aux = residual(x, z[n:n + m])
                z[n + m:] = r
                if AUX is None:
                    AUX = np.empty((chunk, aux.shape[0], nb))
                AUX[j] = aux
                np.multiply(Mt, z[None], out=prod)
                x = prod.sum(axis=1)
            if not np.all(np.isfinite(x)) or np.max(np.abs(x)) > limit or not np.all(np.isfinite(Z[:T])):
                t = (k0 + T) * disc.step
                hint = f"; use step <= {suggest_step:.3g} s" if suggest_step else "; use a smaller step"
                raise InputError(
                    f"simulation diverged (non-finite or unbounded state) before t = {t:.3g} s with "
                    f"step = {disc.step:.3g} s: the step is too large for the stiffest mode{hint}",
                    field="step",
                )
            on_chunk(k0, Z[:T], AUX[:T])
    return np.ascontiguousarray(x.T)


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


def simulate(model: RideModel, road_height, step: float, settle: float = 0.0,
             keep_traces: bool = False, trace_every: int = 1, chunk: int = 500,
             tabulate: bool = True) -> RideResult:
    """Time-domain simulation of a batch of ride models over a road input.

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
        for its error) or call the law every step.

    Returns
    -------
    RideResult

    Raises
    ------
    InputError
        Step larger than the stability limit, settle not shorter than the run, or a
        diverging run.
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
    lin, extra = state_space(model)
    disc = discretise(lin.A, lin.B, extra["E"], step)
    residual = residual_function(model, tabulate=tabulate, table=table)
    u = np.diff(zr, axis=0) / step
    if u.shape[1] == 1:
        u = u[:, 0, :]
    no = len(OUTPUT_KINDS)
    n = lin.A.shape[-1]
    # body acceleration at each corner: sparse rows of [C D F] over Z = [x, u, r]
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
    metrics = acc.result()
    metrics["wheels"] = model.corner_names
    time = None
    if keep_traces:
        time = np.concatenate(tr_idx) * step
        traces = {k: np.concatenate(v, axis=0) for k, v in traces.items()}
    return RideResult(model.corner_names, metrics, step, settle, steps * step, time, traces)


def _residual_function(car: FullCar, shared: bool):
    """``r(x, u) -> (r, aux)`` in the layout of :func:`models.integrate.integrate` (batch last).

    ``aux`` rows: tyre loads Fz >= 0 (4) [N], slip angles (4) [rad].
    """
    p, nb = car.p, car.batch
    n = N_STATES
    idx = [car.output_index(f"damper_velocity_{w}") for w in WHEELS] + \
        [car.output_index(f"slip_angle_{w}") for w in WHEELS]
    W = car.C[:, idx, :n]  # (nb, 8, n): damper velocities and slip angles from the state
    if shared:
        W0 = np.ascontiguousarray(W[0])
        rows = lambda x: W0 @ x  # noqa: E731
    else:
        Wt = np.ascontiguousarray(W.transpose(1, 2, 0))  # (8, n, nb)
        rows = lambda x: np.einsum("knb,nb->kb", Wt, x)  # noqa: E731
    fz0 = p["fz0"].T.copy()
    kt, ct = p["kt"].T.copy(), p["ct"].T.copy()
    has_ct = bool(np.any(ct != 0))
    inv_mr = (1.0 / p["mr"]).T.copy()
    c0 = car.c0.T.copy()
    gap = np.where(np.isfinite(p["gap"]), p["gap"], 0.0).T.copy()
    kbs = np.where(np.isfinite(p["gap"]), p["kbs"], 0.0).T.copy()
    has_bs = bool(np.any(kbs > 0))
    unique = p["damper_unique"]
    table = DamperTable.build(unique, len(unique))
    law = table.evaluator(p["damper_index"].T.copy())
    offset = np.asarray(car.damper.force(np.zeros(4 * nb)), float).reshape(nb, 4).T.copy()
    ty = car.tyres
    tyre_T = TyreLateral(*(np.ascontiguousarray(np.asarray(getattr(ty, f)).T) for f in ty.__dataclass_fields__))
    C0 = p["C0"].T.copy()
    iD, iU = slice(_D, _D + 4), slice(_IZU, _IZU + 4)

    def residual(x, u):
        r = np.empty((N_RESID, nb))
        aux = np.empty((8, nb))
        va = rows(x)
        v = va[:4]
        # a diverging run (a car that spun off a skidpad) must reach the integrator's
        # divergence check, not break the table look-up: non-finite velocities read as 0
        vt = v if np.isfinite(v).all() else np.nan_to_num(v, nan=0.0, posinf=0.0, neginf=0.0)
        f = law(vt) - offset - c0 * v
        if has_bs:
            f += kbs * np.maximum(-x[:4] * inv_mr - gap, 0.0)
        r[:4] = f * inv_mr
        fz = fz0 - kt * x[iD]
        if has_ct:
            fz -= ct * (x[iU] - u[:4])
        np.maximum(-fz, 0.0, out=r[4:8])
        np.maximum(fz, 0.0, out=aux[:4])
        aux[4:] = va[4:]
        r[8:] = tyre_T.force(aux[4:], aux[:4]) - C0 * aux[4:]
        return r, aux

    residual.table = table
    return residual


def _march_shared(disc, x0, U, residual, on_chunk, chunk=500, limit=1.0e4, suggest_step=None):
    """The stepping of :func:`models.integrate.integrate` for a batch that shares one
    linear part: one matrix product ``[Phi Gu Gr] @ [x; u; r]`` per step (batch last)."""
    x = np.ascontiguousarray(np.asarray(x0, float).T)
    n, nb = x.shape
    steps = U.shape[0]
    m = U.shape[-1]
    q = disc.Gr.shape[-1]
    K = n + m + q
    M = np.ascontiguousarray(np.concatenate([disc.Phi[0], disc.Gu[0], disc.Gr[0]], axis=-1))
    Uc = U[:, :, None] if U.ndim == 2 else np.swapaxes(U, 1, 2)
    Z = np.empty((chunk, K, nb))
    with np.errstate(over="ignore", invalid="ignore"):
        for k0 in range(0, steps, chunk):
            T = min(chunk, steps - k0)
            for j in range(T):
                z = Z[j]
                z[:n] = x
                z[n:n + m] = Uc[k0 + j]
                r, _ = residual(x, z[n:n + m])
                z[n + m:] = r
                x = M @ z
            if not np.all(np.isfinite(x)) or np.max(np.abs(x)) > limit or not np.all(np.isfinite(Z[:T])):
                t = (k0 + T) * disc.step
                hint = f"; use step <= {suggest_step:.3g} s" if suggest_step else "; use a smaller step"
                raise InputError(
                    f"simulation diverged (non-finite or unbounded state) before t = {t:.3g} s with "
                    f"step = {disc.step:.3g} s{hint}", field="step")
            on_chunk(k0, Z[:T], None)
    return np.ascontiguousarray(x.T)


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
    rec, largest = full_step_rule(car)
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
    shared = _is_shared(car)
    if shared:
        disc = discretise(car.A[:1], car.B[:1], car.E[:1], step)
    else:
        disc = discretise(car.A, car.B, car.E, step)
    residual = _residual_function(car, shared)
    C = np.ascontiguousarray(car.C.transpose(1, 2, 0))  # (p, K, nb)
    fz_rows = [car.output_index(f"fz_{w}") for w in WHEELS]
    fz0 = car.p["fz0"].T  # (4, nb)
    kidx = [car.output_index(k) for k in keep]
    kept = {k: [] for k in keep}
    times = []
    sel_all = on_outputs is not None

    def on_chunk(k0, Zc, AUX):
        T = Zc.shape[0]
        if sel_all:
            Y = np.einsum("pkb,tkb->tpb", C, Zc)
            Y[:, fz_rows] += fz0[None]
            on_outputs(k0, {name: Y[:, j] for j, name in enumerate(car.outputs)})
        sel = np.arange((-k0) % keep_every, T, keep_every)
        if sel.size and kidx:
            Ys = np.einsum("pkb,tkb->tpb", C[kidx], Zc[sel])
            for j, name in enumerate(keep):
                arr = Ys[:, j]
                if name.startswith("fz_"):
                    arr = arr + fz0[WHEELS.index(name[3:])][None]
                kept[name].append(arr)
            times.append((k0 + sel) * step)

    x_init = np.zeros((nb, N_STATES)) if x0 is None else np.asarray(x0, float)
    march = _march_shared if shared else integrate
    xf = march(disc, x_init, U, residual, on_chunk, limit=limit, suggest_step=rec)
    time = np.concatenate(times) if times else np.zeros(0)
    outs = {k: (np.concatenate(v, axis=0) if v else np.zeros((0, nb))) for k, v in kept.items()}
    return FullCarRun(time, outs, xf, step)
