"""Gradient-based damper search with CasADi and IPOPT: the quarter car on a straight line.

The formulation is the batched simulator's own (:mod:`models.integrate`): the
linear part of the quarter car, with the reference damping c0 (the searched
law's secant rate over +-0.1 m/s) inside the state matrix, is discretised exactly
(zero-order hold; here by a symbolic scaling-and-squaring matrix exponential, so
c0 may depend on the decision variables); the rest of the damper law is a
residual force held over each step,

.. math:: x_{k+1} = \\Phi x_k + \\Gamma_u \\dot z_{r,k} + \\Gamma_r\\, r_k, \\qquad
          r_k = (F_{smooth}(v_k; p) - F_{smooth}(0; p) - c_0 v_k) / MR,

with v_k = C_v x_k the damper velocity. For a linear damper the residual is zero
and the roll-out equals the simulator's to rounding (tested). The damper law is the smooth variant of
:mod:`models.dampers` (softplus blending of width ``SMOOTH_WIDTH`` at the knees;
its deviation from the exact law is bounded by ``width ln 2 |c_low - c_high|``),
written here in CasADi operations and tested equal to
:meth:`models.dampers.DamperBatch.smooth_force`. The objective is the standard
deviation of the tyre load after the settle time over its static value (fz_dlc),
accumulated inside the roll-out; CasADi differentiates the whole roll-out in
reverse mode, and IPOPT (limited-memory Hessian) searches the box in scaled
coordinates. Tyre lift-off enters as the smoothed residual
``softplus(-Fz_linear)`` (width ``LIFT_OFF_WIDTH``); bump stops are left out of the
gradient model (the search's optimum is re-evaluated by the exact simulator, which
has them).
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from damperopt.models.quarter_car import quarter_car_from_vehicle
from damperopt.models.ride import state_space
from damperopt.optimizer.evaluate import searched_damper
from damperopt.errors import InputError

__all__ = ["casadi_solver", "smooth_force_ca", "SMOOTH_WIDTH"]

SMOOTH_WIDTH = 0.005
"""Blending width of the smooth damper law at the knees [m/s]."""
LIFT_OFF_WIDTH = 1.0
"""Blending width of the smoothed tyre lift-off, Fz = softplus(Fz_linear) [N] (error <= ln 2 N)."""


def _softplus(x, w):
    return w * ca.log1p(ca.exp(-ca.fabs(x) / w)) + ca.fmax(x, 0)


def _side(x, c_low, c_high, knee, n, w):
    """Smooth one-direction force for |v| = x >= 0 (as DamperBatch._side with a width)."""
    k = ca.fmax(knee, 1e-9)
    m = x - _softplus(x - k, w) + _softplus(-k, w)
    ratio = ca.fmax(m / k, 0)
    return c_low * k * ratio**n + c_high * (x - m)


def smooth_force_ca(v, p: dict, w: float = SMOOTH_WIDTH):
    """Smooth four-way damper force [N] in CasADi operations (compression positive).

    ``p`` holds ``low_speed_compression``, ``low_speed_rebound``, ``high_speed_compression``,
    ``high_speed_rebound``, ``knee_compression``, ``knee_rebound``, ``progressivity`` (numbers or
    symbols). Knees must be > 0 (a zero knee is a linear law at the high-speed slope).
    """
    comp = _side(ca.fmax(v, 0), p["low_speed_compression"], p["high_speed_compression"], p["knee_compression"],
                 p["progressivity"], w)
    reb = _side(ca.fmax(-v, 0), p["low_speed_rebound"], p["high_speed_rebound"], p["knee_rebound"],
                p["progressivity"], w)
    return comp - reb


def _four_way_symbols(damper_model: str, values: dict) -> dict:
    """Four-way parameters from searched dual_rate/linear/four_way parameters (symbols or numbers)."""
    if damper_model == "linear":
        c = values["c"]
        return {"low_speed_compression": c, "low_speed_rebound": c, "high_speed_compression": c,
                "high_speed_rebound": c, "knee_compression": 1.0, "knee_rebound": 1.0, "progressivity": 1.0}
    if damper_model == "dual_rate":
        c, e, knee, ch = values["c"], values["e_d"], values["knee"], values["c_high"]
        return {"low_speed_compression": c * (1 - e), "low_speed_rebound": c * (1 + e), "high_speed_compression": ch,
                "high_speed_rebound": ch, "knee_compression": knee, "knee_rebound": knee,
                "progressivity": values.get("progressivity", 1.0)}
    return {k: values[k] for k in ("low_speed_compression", "low_speed_rebound", "high_speed_compression",
                                   "high_speed_rebound", "knee_compression", "knee_rebound", "progressivity")}


def _rollout_terms(job, base, axle, scenario):
    """Numeric pieces of one (scenario, axle) roll-out.

    The state matrix is affine in the reference damping c0 at the damper:
    ``A(c0) = A0 + c0 dA``; it is built from two numeric evaluations of the
    simulator's own :func:`models.ride.state_space`.
    """
    from dataclasses import replace

    from damperopt.models.scenarios import _wheel_heights, parse_scenario

    sc = parse_scenario(scenario.scenario_data())
    if sc.kind != "straight_line":
        raise InputError(f"search.method = 'casadi': scenario {scenario.name!r} is {sc.kind!r}; the CasADi "
                         "formulation covers straight_line scenarios", field="search.method")
    rm = quarter_car_from_vehicle(base, axle)
    lin0, extra = state_space(replace(rm, damping=np.zeros_like(rm.damping)))
    lin1, _ = state_space(replace(rm, damping=np.ones_like(rm.damping)))
    _, z = _wheel_heights(sc, 0.0)
    iv = lin0.output_index(f"damper_velocity_{axle}")
    ifz = lin0.output_index(f"fz_{axle}")
    return {
        "A0": lin0.A[0], "dA": lin1.A[0] - lin0.A[0], "B": lin0.B[0], "E": extra["E"][0], "h": sc.step,
        "Cv": lin0.C[0, iv], "Cfz": lin0.C[0, ifz], "Dfz": float(lin0.D[0, ifz, 0]),
        "Ffz": float(extra["F"][0, ifz, 0]),
        "mr": float(rm.motion_ratio[0, 0]), "fz0": float(rm.static_tyre_load[0, 0]),
        "u": np.diff(z[0]) / sc.step, "k_settle": int(round(sc.settle / sc.step)),
    }


def _expm_zoh(t, c0, c0_max):
    """Exact zero-order-hold discretisation, symbolic in c0: (Phi, Gu, Gr).

    exp(h [[A, B, E], [0, 0, 0]]) by scaling and squaring with a degree-14 Taylor
    polynomial, the number of squarings fixed from the matrix norm at the largest c0
    in the box (so ||M h|| / 2^s <= 1/4, where the truncation error is below 1e-15).
    """
    n, m, q = t["A0"].shape[0], t["B"].shape[1], t["E"].shape[1]
    N = n + m + q

    def aug(A):
        M = ca.MX.zeros(N, N) if isinstance(A, ca.MX) else ca.DM.zeros(N, N)
        M[:n, :n] = A
        M[:n, n:n + m] = ca.DM(t["B"])
        M[:n, n + m:] = ca.DM(t["E"])
        return M

    norm = np.linalg.norm(np.asarray(aug(ca.DM(t["A0"] + c0_max * t["dA"]))) * t["h"], 1)
    s = max(0, int(np.ceil(np.log2(max(norm, 1e-12) / 0.25))))
    M = aug(ca.DM(t["A0"]) + c0 * ca.DM(t["dA"])) * (t["h"] / 2**s)
    X = ca.DM.eye(N)
    term = ca.DM.eye(N)
    for k in range(1, 15):
        term = ca.mtimes(term, M) / k
        X = X + term
    for _ in range(s):
        X = ca.mtimes(X, X)
    return X[:n, :n], X[:n, n:n + m], X[:n, n + m:]


def casadi_solver(job, base, problem, scales=None):
    """A solver ``solve(which) -> (x, info)`` for :func:`optimizer.search._casadi`.

    ``scales``: each objective scenario's normaliser in the weighted objective (as the
    evaluator's, :attr:`optimizer.search.Evaluator.scales`); default 1.

    Raises
    ------
    InputError
        For a job outside the formulation (not a quarter car, a metric other than
        fz_dlc or fz_rms, a scenario other than straight_line).
    """
    if job.model != "quarter":
        raise InputError(f"search.method = 'casadi': model {job.model!r} has no CasADi formulation; "
                         "use model: quarter, or grid, scipy or surrogate", field="search.method")
    from damperopt.optimizer.jobs import scenario_metric

    obj_sc = [s for s in job.scenarios if s.role == "objective"]
    for i, s in enumerate(job.scenarios):
        if s.role != "objective" or scenario_metric(job, s) in ("fz_dlc", "fz_rms"):
            continue
        where = f"scenarios.{i}.metric" if s.metric is not None else "objective.metric"
        raise InputError(f"{where} = {scenario_metric(job, s)!r}: the CasADi formulation optimises "
                         "fz_dlc or fz_rms", field=where)

    # numeric values of the unsearched parameters: the current damper in the searched form
    numeric = {}
    for a in problem.axles:
        probe = {p: float(job.search.parameters[p][0]) for p in problem.params}
        numeric[a] = searched_damper(getattr(base, a).damper, job.search.damper_model, probe,
                                     f"vehicle.{a}.damper").model_dump()
    terms = {(s.name, a): _rollout_terms(job, base, a, s) for s in obj_sc for a in problem.axles}
    c0_max = {}
    for a in problem.axles:
        hi_vals = {p: float(job.search.parameters[p][1]) for p in problem.params}
        fw = _four_way_symbols(job.search.damper_model, {**numeric[a], **hi_vals})
        c0_max[a] = 2.0 * max(float(v) for k, v in fw.items() if k.startswith(("low", "high")))
    active = np.flatnonzero(problem.upper > problem.lower)
    lo, hi = problem.lower, problem.upper

    def expression(which):
        z = ca.MX.sym("z", active.size)
        x_full = [float(lo[i]) for i in range(len(problem.names))]
        for k, i in enumerate(active):
            x_full[i] = lo[i] + (hi[i] - lo[i]) * z[k]
        values = {a: {} for a in problem.axles}
        for name, val in zip(problem.names, x_full):
            a, p = name.split(".", 1)
            values[a][p] = val
        objectives = []
        for s in obj_sc:
            per_axle = []
            for a in problem.axles:
                t = terms[(s.name, a)]
                fw = _four_way_symbols(job.search.damper_model, {**numeric[a], **values[a]})
                # reference damping: the law's secant over +-0.1 m/s, as the simulator's state matrix
                c0 = (smooth_force_ca(0.1, fw) - smooth_force_ca(-0.1, fw)) / 0.2
                Phi, Gu, Gr = _expm_zoh(t, c0, c0_max[a])
                n = t["A0"].shape[0]
                xs = ca.MX.sym("x", n)
                us = ca.MX.sym("u")
                ws = ca.MX.sym("w")
                acc = ca.MX.sym("acc", 2)
                ps = ca.MX.sym("p", 7 + 1 + n * n + 3 * n)
                keys = ("low_speed_compression", "low_speed_rebound", "high_speed_compression", "high_speed_rebound",
                        "knee_compression", "knee_rebound", "progressivity")
                pd = dict(zip(keys, [ps[i] for i in range(7)]))
                c0s = ps[7]
                o = 8
                Phis = ca.reshape(ps[o:o + n * n], n, n)
                Gus = ps[o + n * n:o + n * n + n]
                Grs = ps[o + n * n + n:o + n * n + 2 * n]
                Gts = ps[o + n * n + 2 * n:o + n * n + 3 * n]
                v = ca.dot(ca.DM(t["Cv"]), xs)
                r = (smooth_force_ca(v, pd) - smooth_force_ca(0, pd) - c0s * v) / t["mr"]
                fz_lin = ca.dot(ca.DM(t["Cfz"]), xs) + t["Dfz"] * us + t["Ffz"] * r
                rt = _softplus(-(t["fz0"] + fz_lin), LIFT_OFF_WIDTH)  # lift-off: Fz = max(Fz_lin, 0), smoothed
                fz = fz_lin + rt
                xn = ca.mtimes(Phis, xs) + Gus * us + Grs * r + Gts * rt
                accn = acc + ws * ca.vertcat(fz, fz * fz)
                step = ca.Function("step", [ca.vertcat(xs, acc), us, ws, ps], [ca.vertcat(xn, accn)])
                N = t["u"].size
                roll = step.mapaccum("roll", N)
                wmask = np.zeros(N)
                wmask[t["k_settle"]:] = 1.0
                pvec = ca.vertcat(*[fw[k] for k in keys], c0, ca.reshape(Phi, n * n, 1), Gu[:, 0], Gr[:, 0],
                                  Gr[:, 1])
                out = roll(ca.DM.zeros(n + 2), ca.DM(t["u"]).T, ca.DM(wmask).T, ca.repmat(pvec, 1, N))
                final = out[:, -1]
                n_w = float(wmask.sum())
                mean = final[-2] / n_w
                var = final[-1] / n_w - mean * mean
                std = ca.sqrt(ca.fmax(var, 1e-12))
                per_axle.append(std / t["fz0"] if scenario_metric(job, s) == "fz_dlc" else std)
            objectives.append(sum(per_axle) / len(per_axle))
        if which == "weighted":
            wts = np.array([s.weight for s in obj_sc], float)
            sc = np.ones(len(obj_sc)) if scales is None else np.asarray(scales, float)
            f = sum(w * o / k for w, o, k in zip(wts, objectives, sc)) / wts.sum()
        else:
            f = objectives[which]
        return z, f

    def objective(x, which="weighted") -> float:
        """The CasADi objective at a parameter vector x (for checks against the simulator)."""
        z, f = expression(which)
        zx = (np.asarray(x, float)[active] - lo[active]) / (hi[active] - lo[active])
        return float(ca.Function("f", [z], [f])(zx))

    def solve(which):
        """IPOPT from the centre of the box (scaled coordinates, limited-memory Hessian)."""
        z, f = expression(which)
        opts = {"ipopt.print_level": 0, "print_time": False, "ipopt.hessian_approximation": "limited-memory",
                "ipopt.max_iter": int(job.search.options.get("max_iter", 50)), "ipopt.tol": 1e-9,
                "ipopt.acceptable_tol": 1e-7, "ipopt.sb": "yes"}
        solver = ca.nlpsol("damper", "ipopt", {"x": z, "f": f}, opts)
        sol = solver(x0=0.5 * np.ones(active.size), lbx=0.0, ubx=1.0)
        st = solver.stats()
        zo = np.clip(np.array(sol["x"]).ravel(), 0, 1)
        x = lo.copy()
        x[active] = lo[active] + (hi[active] - lo[active]) * zo
        return x, {"iterations": int(st.get("iter_count", 0)), "message": f"IPOPT: {st.get('return_status')}",
                   "gradient_evaluations": int(st.get("n_call_nlp_grad_f", 0))}

    solve.objective = objective
    return solve
