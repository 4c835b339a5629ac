"""Running an optimisation job: search, per-scenario optima and intervals, windows, baseline, outputs.

:func:`run_job` is the one entry point the CLI (``damperopt optimise``), the
service's workers and nightly runs call. It writes ``result.json``,
``revalving.{csv,json,md}`` and the plots into an output folder, each file
atomically (written beside, then renamed), and returns the result document of
spec/jobs.md.
"""

from __future__ import annotations

import json
import math
import os
import time
from importlib import metadata
from pathlib import Path
from typing import Callable

import numpy as np

from damperopt.models.damping import critical_damping
from damperopt.models.vehicle import Vehicle, corner_sprung_mass
from damperopt.optimizer.evaluate import Problem, _violations, evaluator_json, make_simulate, problems_for, searched_damper, vehicle_with
from damperopt.optimizer.jobs import Job, count_evaluations, spec_hash
from damperopt.optimizer.revalving import RevalvingSpec, axle_revalving
from damperopt.optimizer.search import Evaluator, get_method
from damperopt.optimizer.windows import AxleWindow, coefficient_ranges, damping_ratio_ranges, envelope, shrink_to_feasible

__all__ = ["run_job", "package_version", "JobFailed"]


class JobFailed(RuntimeError):
    """The job ran but cannot give a result (e.g. no parameter set meets the constraints)."""


def package_version() -> str:
    try:
        return metadata.version("damperopt")
    except metadata.PackageNotFoundError:  # pragma: no cover - running from a source tree
        return "0+unknown"


def _clean(obj):
    """JSON-safe copy: numpy scalars to Python, NaN and inf to None."""
    if isinstance(obj, dict):
        return {str(k): _clean(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_clean(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _clean(obj.tolist())
    if isinstance(obj, (np.floating, float)):
        f = float(obj)
        return f if math.isfinite(f) else None
    if isinstance(obj, np.integer):
        return int(obj)
    return obj


def _write_atomic(path: Path, text: str | bytes) -> None:
    tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
    if isinstance(text, bytes):
        tmp.write_bytes(text)
    else:
        tmp.write_text(text, encoding="utf-8")
    with open(tmp, "rb") as fh:
        os.fsync(fh.fileno())
    os.replace(tmp, path)


def _line(ev: Evaluator, x0: np.ndarray, i: int, points: int) -> tuple[np.ndarray, np.ndarray]:
    """Rows sweeping coordinate i across its bounds through x0 (x0's own value included)."""
    grid = np.unique(np.concatenate([np.linspace(ev.lower[i], ev.upper[i], points), [x0[i]]]))
    X = np.tile(x0, (grid.size, 1))
    X[:, i] = grid
    return grid, X


def _interval(grid, f, x_opt, f_opt, tol) -> tuple[float, float]:
    """Contiguous range around x_opt where f <= (1 + tol) f_opt, edges interpolated linearly."""
    limit = (1.0 + tol) * f_opt
    i0 = int(np.argmin(np.abs(grid - x_opt)))
    lo = i0
    while lo > 0 and f[lo - 1] <= limit:
        lo -= 1
    hi = i0
    while hi < grid.size - 1 and f[hi + 1] <= limit:
        hi += 1
    a = grid[lo]
    if lo > 0 and f[lo - 1] != f[lo]:
        a = grid[lo - 1] + (limit - f[lo - 1]) * (grid[lo] - grid[lo - 1]) / (f[lo] - f[lo - 1])
    b = grid[hi]
    if hi < grid.size - 1 and f[hi + 1] != f[hi]:
        b = grid[hi] + (limit - f[hi]) * (grid[hi + 1] - grid[hi]) / (f[hi + 1] - f[hi])
    return float(min(a, x_opt)), float(max(b, x_opt))


def _vertex(grid, f, ok, x0) -> float:
    """Vertex of the parabola through the best feasible line point and its two neighbours.

    Falls back to ``x0`` at the ends of the line, next to an infeasible point, or where
    the three points are not convex.
    """
    f = np.where(ok, f, np.inf)
    k = int(np.argmin(f))
    if k == 0 or k == grid.size - 1 or not np.all(np.isfinite(f[k - 1:k + 2])):
        return float(x0)
    (x1, x2, x3), (y1, y2, y3) = grid[k - 1:k + 2], f[k - 1:k + 2]
    den = (x1 - x2) * (x1 - x3) * (x2 - x3)
    a = (x3 * (y2 - y1) + x2 * (y1 - y3) + x1 * (y3 - y2)) / den
    b = (x3**2 * (y1 - y2) + x2**2 * (y3 - y1) + x1**2 * (y2 - y3)) / den
    if not a > 0:
        return float(x0)
    return float(np.clip(-b / (2 * a), x1, x3))


def _method_options(job: Job, problem: Problem, base: Vehicle) -> dict:
    opts = dict(job.search.options)
    opts["counts"] = [job.search.grid.get(p, 1) for p in (n.split(".", 1)[1] for n in problem.names)]
    if job.search.method == "casadi":
        from damperopt.optimizer.casadi_qc import casadi_solver

        opts["casadi_solver"] = casadi_solver(job, base, problem)
    return opts


def run_job(job: Job, out_dir: str | Path | None = None, progress: Callable[[int, int, str], None] | None = None,
            n_jobs: int = 1, backend: str = "loky", scheduler: str | None = None,
            cache_dir: str | Path | None = None, plots: bool = True) -> dict:
    """Run an optimisation job.

    Parameters
    ----------
    job : Job
        A validated job (:func:`optimizer.jobs.parse_job`).
    out_dir : path, optional
        Folder for ``result.json``, ``revalving.*`` and the plots (created).
    progress : callable, optional
        ``progress(done, total, message)``; ``total`` is the job's evaluation count.
    n_jobs : int
        joblib workers for the batches.
    backend : {"loky", "dask"}
        joblib backend; ``dask`` needs ``scheduler`` (a dask.distributed address).
    cache_dir : path, optional
        joblib.Memory folder for evaluations (keyed by spec and package version).
    plots : bool
        Write the plots.

    Returns
    -------
    dict
        The result document (spec/jobs.md).

    Raises
    ------
    JobFailed
        No parameter set of a problem meets the constraints.
    """
    if backend == "dask":
        import joblib
        from dask.distributed import Client

        if not scheduler:
            from damperopt.errors import InputError

            raise InputError("backend = 'dask': give the scheduler address (--scheduler tcp://host:8786)")
        with Client(scheduler), joblib.parallel_config(backend="dask"):
            return _run(job, out_dir, progress, max(n_jobs, 2), "dask", cache_dir, plots)
    return _run(job, out_dir, progress, n_jobs, backend, cache_dir, plots)


def _run(job, out_dir, progress, n_jobs, backend, cache_dir, plots) -> dict:
    t_start = time.perf_counter()
    version = package_version()
    base = job.vehicle_spec()
    total = count_evaluations(job)
    memory = None
    if cache_dir is not None:
        import joblib

        memory = joblib.Memory(Path(cache_dir) / f"damperopt-{version}", verbose=0)
    obj_sc = [s for s in job.scenarios if s.role == "objective"]
    weights = np.array([s.weight for s in obj_sc], float)
    tol = job.window.tolerance
    done_before = [0]

    def report(msg):
        def cb(n, _m):
            if progress:
                progress(min(done_before[0] + n, total), total, msg)
        return cb

    optimum: dict = {a: {} for a in ("front", "rear")}
    per_scenario: dict = {s.name: {"optimum": {}, "intervals": {}} for s in obj_sc}
    windows: dict = {a: {} for a in ("front", "rear")}
    lines: dict = {}
    search_info: dict = {}
    evaluations = 0
    for problem in problems_for(job):
        label = "+".join(problem.axles)
        ev = Evaluator(problem.names, problem.lower, problem.upper, tuple(s.name for s in obj_sc), weights,
                       make_simulate(job, base, problem, n_jobs, backend, memory), progress=report(label))
        method = get_method(job.search.method)
        opts = _method_options(job, problem, base)
        res = method(ev, "weighted", opts)
        search_info[label] = {"method": res.method, "message": res.message, "evaluations": ev.nfev,
                              "gradient_evaluations": res.get("gradient_evaluations")}
        if res.x is None:
            raise JobFailed(f"{label}: no parameter set in the search box meets the constraints "
                            f"(e.g. {next((b for b in ev.history()[3] if b), 'a constraint')} is violated everywhere)")
        x_w = res.x
        xs = {}
        for j, s in enumerate(obj_sc):
            if job.search.method != "grid":  # grid: every scenario's optimum is already on the grid
                method(ev, j, opts)
            x_s, f_s = ev.best(j)
            if x_s is None:
                raise JobFailed(f"{label}: scenario {s.name!r} has no feasible optimum in the search box")
            xs[s.name] = (x_s, f_s)
        # intervals: 1-D lines through each scenario's optimum, all simulated in one batch
        todo = []
        for j, s in enumerate(obj_sc):
            x_s, f_s = xs[s.name]
            for i, name in enumerate(problem.names):
                if problem.upper[i] > problem.lower[i]:
                    grid, X = _line(ev, x_s, i, job.window.points)
                    todo.append((j, s, i, name, grid, X))
        w_lines = [(i, *_line(ev, x_w, i, job.window.points)) for i in range(len(problem.names))
                   if problem.upper[i] > problem.lower[i]] if job.search.method == "grid" else []
        if todo or w_lines:
            ev(np.vstack([t[5] for t in todo] + [t[2] for t in w_lines]))
        refined = {s.name: xs[s.name][0].copy() for s in obj_sc}
        for j, s, i, name, grid, X in todo:
            x_s, f_s = xs[s.name]
            F, V, _ = ev(X)
            lines.setdefault(name, {})[s.name] = (grid.tolist(), F[:, j].tolist(), (V <= 0).tolist())
            a, p = name.split(".", 1)
            per_scenario[s.name]["intervals"].setdefault(a, {})[p] = list(_interval(grid, F[:, j], x_s[i], f_s, tol))
            refined[s.name][i] = _vertex(grid, F[:, j], V <= 0, x_s[i])
        if job.search.method == "grid":
            # sub-grid optima: the parabola vertices along each line, kept where a true
            # evaluation confirms them (feasible and better than the grid point)
            x_wr = x_w.copy()
            for i, grid, X in w_lines:
                F, V, _ = ev(X)
                x_wr[i] = _vertex(grid, F @ weights / weights.sum(), V <= 0, x_w[i])
            cand = np.array([refined[s.name] for s in obj_sc] + [x_wr])
            F, V, _ = ev(cand)
            for j, s in enumerate(obj_sc):
                if V[j] <= 0 and F[j, j] < xs[s.name][1]:
                    xs[s.name] = (cand[j].copy(), float(F[j, j]))
            if V[-1] <= 0 and F[-1] @ weights / weights.sum() < res.fun:
                x_w = x_wr
        for s in obj_sc:
            for a, vals in problem.split(xs[s.name][0]).items():
                per_scenario[s.name]["optimum"].setdefault(a, {}).update(vals)
        for a, vals in problem.split(x_w).items():
            optimum[a].update(vals)
        # windows per axle: envelope of scenario optima, shrunk to the feasible part; the
        # feasibility lines of every axle and parameter are simulated first in one batch
        # (shrink_to_feasible's own calls then hit the evaluator's memory)
        pre = []
        for a in problem.axles:
            env = envelope({s.name: problem.split(xs[s.name][0])[a] for s in obj_sc})
            for p_name, (lo, hi) in env.params.items():
                if hi <= lo:
                    continue
                k = problem.names.index(f"{a}.{p_name}")
                anchor = np.clip(x_w, problem.lower, problem.upper)
                anchor[k] = np.clip(x_w[k], lo, hi)
                g = np.unique(np.concatenate([np.linspace(lo, hi, job.window.points), [anchor[k]]]))
                for i_other, n_other in enumerate(problem.names):  # others at the anchor, clipped into the window
                    a2, p2 = n_other.split(".", 1)
                    if a2 == a and p2 in env.params and i_other != k:
                        anchor[i_other] = np.clip(x_w[i_other], *env.params[p2])
                X = np.tile(anchor, (g.size, 1))
                X[:, k] = g
                pre.append(X)
        if pre:
            ev(np.vstack(pre))
        for a in problem.axles:
            opt_a = {s.name: problem.split(xs[s.name][0])[a] for s in obj_sc}
            w = envelope(opt_a)
            free = {p: b for p, b in w.params.items() if job.search.parameters[p][1] > job.search.parameters[p][0]}

            def feasible(cands, a=a):
                X = np.array([[c.get(n.split(".", 1)[1], x_w[k]) if n.startswith(a + ".") else x_w[k]
                               for k, n in enumerate(problem.names)] for c in cands])
                _, V, by = ev(X)
                return [(bool(v <= 0), b) for v, b in zip(V, by)]

            shrunk = shrink_to_feasible(AxleWindow(free, {p: w.bound_by[p] for p in free}), optimum[a], feasible,
                                        points=job.window.points)
            params = {**w.params, **shrunk.params}
            windows[a] = {"params": params, "bound_by": {**w.bound_by, **shrunk.bound_by}}
        evaluations += ev.nfev
        done_before[0] += ev.nfev

    searched = list(job.search.axles)
    # the recommended vehicle, the baseline and each scenario's optimum, on all scenarios
    rec_vehicle = vehicle_with(base, {a: optimum[a] for a in searched}, job.search.damper_model)
    scen_vehicles = [vehicle_with(base, per_scenario[s.name]["optimum"], job.search.damper_model) for s in obj_sc]
    # baseline, recommendation and each scenario's optimum: one batch on every scenario
    final_ev, final_raw = evaluator_json(job, memory)([base, rec_vehicle, *scen_vehicles], searched, traces=True)
    evaluations += 2 + len(scen_vehicles)

    def pick(raw, i):
        """Member i of every scenario's batch results (nested blocks included)."""
        def sub(v):
            if isinstance(v, dict):
                return {k: (w if k == "time" else sub(w)) for k, w in v.items()}
            return v[i:i + 1] if isinstance(v, np.ndarray) else v
        return [sub(r) for r in raw]

    base_raw, rec_raw = pick(final_raw, 0), pick(final_raw, 1)
    base_objs, rec_objs = final_ev.objectives[0], final_ev.objectives[1]
    base_obj = float(base_objs @ weights / weights.sum())
    rec_obj = float(rec_objs @ weights / weights.sum())

    # scenario metrics at each scenario's own optimum
    scen_out = []
    metric_keys = ("fz_rms", "fz_dlc", "body_acc_rms", "travel_rms", "travel_peak", "damper_velocity_rms",
                   "lift_off_fraction", "drift")
    for j, s in enumerate(obj_sc):
        idx = [k for k, sc in enumerate(job.scenarios) if sc.name == s.name][0]
        r = final_raw[idx]
        metrics = {m: {w: float(r[m][2 + j, k]) for k, w in enumerate(r["wheels"])} for m in metric_keys if m in r}
        scen_out.append({"name": s.name, "weight": s.weight, "optimum": per_scenario[s.name]["optimum"],
                         "objective": float(final_ev.objectives[2 + j, j]),
                         "baseline_objective": float(base_objs[j]),
                         "metrics": metrics, "intervals": per_scenario[s.name]["intervals"]})
    constraints = {}
    for k, s in enumerate(job.scenarios):
        if s.role != "constraint":
            continue
        r = rec_raw[k]
        ex, what = _violations(job, s, r, [rec_vehicle])[0]
        entry = {"feasible": bool(ex <= 0), "violated": what}
        if "step_steer" in r:
            ss = r["step_steer"]
            entry.update({"yaw_overshoot": float(np.asarray(ss["yaw_rate"]["overshoot"])[0]),
                          "yaw_response_time": float(np.asarray(ss["yaw_rate"]["response_time"])[0]),
                          "ay_overshoot": float(np.asarray(ss["lateral_acceleration"]["overshoot"])[0])})
        if "travel_peak" in r:
            entry["travel_peak"] = {w: float(r["travel_peak"][0, i]) for i, w in enumerate(r["wheels"])}
        constraints[s.name] = entry

    # windows: coefficients, damping ratios, revalving
    header = {"job": job.name, "spec_hash": spec_hash(job), "vehicle": base.name or "", "version": version}
    win_out: dict = {"front": {}, "rear": {}}
    axles_rev = []
    for a in searched:
        ax = getattr(base, a)
        params = windows[a]["params"]
        fixed_damper = searched_damper(ax.damper, job.search.damper_model, optimum[a], f"vehicle.{a}.damper")
        fixed = fixed_damper.model_dump()
        c_crit = float(critical_damping(ax.spring_rate, corner_sprung_mass(base, a)))
        out = {p: [float(v[0]), float(v[1])] for p, v in params.items()}
        if job.search.damper_model == "dual_rate":
            coeff = coefficient_ranges(params, fixed)
            out.update({k: [float(v[0]), float(v[1])] for k, v in coeff.items()})
            out["damping_ratio"] = {k: [round(v[0], 4), round(v[1], 4)] for k, v in damping_ratio_ranges(coeff, c_crit).items()}
            out.setdefault("knee", [fixed["knee"], fixed["knee"]])
            out.setdefault("c_high", [fixed["c_high"], fixed["c_high"]])
        elif job.search.damper_model == "linear":
            out["damping_ratio"] = {"low_speed": [params["c"][0] / c_crit, params["c"][1] / c_crit]}
        out["critical_damping"] = c_crit
        out["bound_by"] = windows[a]["bound_by"]
        win_out[a] = out
        axles_rev.append(axle_revalving(
            a, fixed_damper, {p: tuple(v) for p, v in params.items()}, job.revalving.velocities, current=ax.damper,
            header={"motion_ratio": ax.motion_ratio, "critical_damping_N_s_m": round(c_crit, 1),
                    "damping_ratio": out.get("damping_ratio"), "knee_m_s": fixed.get("knee", fixed.get("knee_compression")),
                    "high_speed_coefficient_N_s_m": fixed.get("c_high", fixed.get("high_speed_compression"))}))
    revalving = RevalvingSpec(header, tuple(axles_rev))

    artifacts: list[str] = []
    result = {
        "name": job.name, "spec_hash": header["spec_hash"], "version": version, "model": job.model,
        "method": job.search.method, "evaluations": int(evaluations), "search": search_info,
        "elapsed_s": round(time.perf_counter() - t_start, 3),
        "baseline": {"objective": base_obj, "per_scenario": {s.name: float(base_objs[j])
                                                            for j, s in enumerate(obj_sc)}},
        "optimum": optimum, "objective": rec_obj,
        "scenarios": scen_out, "constraints": constraints, "windows": win_out,
        "objective_change": (rec_obj - base_obj) / base_obj if base_obj else None,
        "revalving": revalving.to_dict(),
        "artifacts": artifacts,
    }
    if out_dir is not None:
        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        if plots:
            from damperopt.optimizer.plots.results import write_result_plots

            artifacts.extend(write_result_plots(out, job, base, rec_vehicle, lines, result, base_raw, rec_raw))
        _write_atomic(out / "revalving.csv", revalving.to_csv())
        _write_atomic(out / "revalving.json", json.dumps(_clean(revalving.to_dict()), indent=2, allow_nan=False))
        _write_atomic(out / "revalving.md", revalving.to_markdown("damper_curves.png" if "damper_curves.png" in artifacts else None))
        result["elapsed_s"] = round(time.perf_counter() - t_start, 3)
        _write_atomic(out / "result.json", json.dumps(_clean(result), indent=2, allow_nan=False))
    if progress:
        progress(total, total, "done")
    return _clean(result)
