"""Quarter-car throughput: the compiled stepping core (one thread, all threads, 2 joblib
workers) against the previous NumPy core and scipy's solve_ivp in the same run,
Lyapunov RMS evaluations per second, and the batch's peak memory.

Run: ``python benchmarks/bench_quarter_car.py [--batch 1000] [--duration 10]``.
Targets (issue 11): >= 50,000 config-s/s on one core, >= 100,000 on two.

The problem: URE05e front corner (69.95 kg, 8.5 kg, 61 kN/m at the damper, MR 2,
124.5 kN/m tyre) with a dual-rate damper (e_d 0.3, knee 50 mm/s, c_high 1500 N s/m,
c swept 1000-8000 N s/m across the batch), tyre lift-off, over a w = 2 road at 20 m/s
(S(n) = 2e-6 n^-2), 1 ms step. The baseline integrates the same equations (same
damper law, same lift-off, same road, linearly interpolated) one configuration at a
time with ``solve_ivp`` (RK45, rtol 1e-6), the usual way to write it. The NumPy core is
the one kept as the test reference (tests/models/reference_numpy_core.py). Memory is the
tracemalloc peak of a separate, untimed run.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
import tracemalloc
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

from damperopt.models.dampers import DamperBatch
from damperopt.models.linear import lyapunov_rms, white_road_intensity
from damperopt.models.quarter_car import quarter_car, quarter_car_state_space, reference_damping
from damperopt.models.ride import G_ACC, simulate

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "models"))
import reference_numpy_core as numpy_core  # noqa: E402  (the previous NumPy core, kept for the tests)

MS, MU, K, MR, KT = 69.95, 8.5, 61000.0, 2.0, 124496.0
SPEED, C_ROAD, STEP = 20.0, 2.0e-6, 1.0e-3


def road(duration, seed=1):
    rng = np.random.default_rng(seed)
    q = white_road_intensity(C_ROAD, SPEED)
    u = rng.normal(0.0, np.sqrt(q / STEP), int(round(duration / STEP)))
    return np.concatenate([[0.0], np.cumsum(u) * STEP])


def batch_model(n):
    d = DamperBatch.from_dual_rate(c=np.linspace(1000, 8000, n), e_d=0.3, knee=0.05, c_high=1500.0)
    return quarter_car(MS, MU, K, MR, reference_damping(d, n), KT, damper=d), d


def bench_batch(n, duration, threads=None, sim=simulate):
    """Throughput (timed without tracing) and peak memory (a second, traced run: tracemalloc
    slows every numpy allocation, so it must not be inside the timed run)."""
    import numba
    zr = road(duration)
    model, _ = batch_model(n)
    before = numba.get_num_threads()
    if threads:
        numba.set_num_threads(threads)
    try:
        sim(model, zr[:200, None], STEP, settle=0.05)  # warm-up (imports, caches)
        t0, c0 = time.perf_counter(), time.process_time()
        sim(model, zr[:, None], STEP, settle=1.0)
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
        tracemalloc.start()
        sim(model, zr[:, None], STEP, settle=1.0)
        _, peak = tracemalloc.get_traced_memory()
        tracemalloc.stop()
    finally:
        numba.set_num_threads(before)
    return n * duration / wall, wall, peak, n * duration / cpu


def _half(lo, hi, n, duration):
    """One worker's share: members lo..hi of the batch (run in a joblib process)."""
    zr = road(duration)
    d = DamperBatch.from_dual_rate(c=np.linspace(1000, 8000, n)[lo:hi], e_d=0.3, knee=0.05, c_high=1500.0)
    model = quarter_car(MS, MU, K, MR, reference_damping(d, hi - lo), KT, damper=d)
    simulate(model, zr[:, None], STEP, settle=1.0)


def bench_parallel(n, duration, workers):
    """The same batch split over ``workers`` joblib (loky) processes, as the optimiser does."""
    import joblib

    edges = np.linspace(0, n, workers + 1).astype(int)
    with joblib.Parallel(n_jobs=workers) as par:
        par(joblib.delayed(_half)(0, 2, n, 1.5) for _ in range(workers))  # start the workers
        t0 = time.perf_counter()
        par(joblib.delayed(_half)(a, b, n, duration) for a, b in zip(edges[:-1], edges[1:]))
        wall = time.perf_counter() - t0
    return n * duration / wall, wall


def bench_solve_ivp(n_cfg, duration):
    zr = road(duration)
    t_grid = np.arange(zr.size) * STEP
    zr_dot = np.concatenate([np.diff(zr) / STEP, [0.0]])
    _, d = batch_model(n_cfg)
    fz0 = (MS + MU) * G_ACC
    kw = K / MR**2
    rest = float(d.force(np.zeros(n_cfg))[0])
    wall = 0.0
    for i in range(n_cfg):
        law = DamperBatch.from_dual_rate(c=[float(d.low_speed_rebound[i] + d.low_speed_compression[i]) / 2],
                                         e_d=0.3, knee=0.05, c_high=1500.0)

        def rhs(t, y):
            s, dt, vs, vu = y  # suspension and tyre extension at the wheel, body and wheel velocity
            k = min(int(t / STEP), zr_dot.size - 1)
            v = (vu - vs) / MR
            fs = -kw * s + (law.force(np.array([v]))[0] - rest) / MR
            fz = max(fz0 - KT * dt, 0.0) - fz0
            return [vs - vu, vu - zr_dot[k], fs / MS, (-fs + fz) / MU]

        t0 = time.perf_counter()
        solve_ivp(rhs, (0.0, duration), [0.0, 0.0, 0.0, 0.0], method="RK45", rtol=1e-6, atol=1e-9,
                  max_step=5 * STEP, t_eval=t_grid[:: 10])
        wall += time.perf_counter() - t0
    return n_cfg * duration / wall


def bench_lyapunov(n):
    c = np.linspace(1000, 8000, n)
    q = white_road_intensity(C_ROAD, SPEED)
    t0 = time.perf_counter()
    reps = 0
    while time.perf_counter() - t0 < 2.0:
        lyapunov_rms(quarter_car_state_space(quarter_car(MS, MU, K, MR, c, KT)), q)
        reps += 1
    batched = reps * n / (time.perf_counter() - t0)
    # one at a time through scipy (Bartels-Stewart), for reference
    t0 = time.perf_counter()
    lin = quarter_car_state_space(quarter_car(MS, MU, K, MR, 3000.0, KT)).select(0)
    k = 0
    while time.perf_counter() - t0 < 1.0:
        lyapunov_rms(lin, q)
        k += 1
    single = k / (time.perf_counter() - t0)
    return batched, single


def main(argv=None):
    import numba
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--batch", type=int, default=1000)
    ap.add_argument("--duration", type=float, default=10.0)
    ap.add_argument("--baseline-configs", type=int, default=2)
    args = ap.parse_args(argv)
    r1, w1, peak, c1 = bench_batch(args.batch, args.duration, threads=1)
    nt = numba.get_num_threads()
    rn, wn, _, _ = bench_batch(args.batch, args.duration)
    prate, pwall = bench_parallel(args.batch, args.duration, 2)
    dur_np = min(args.duration, 2.0)
    rnp, wnp, peak_np, cnp = bench_batch(args.batch, dur_np, sim=numpy_core.simulate)
    base = bench_solve_ivp(args.baseline_configs, min(args.duration, 1.0))
    ly_batch, ly_single = bench_lyapunov(args.batch)
    trace = args.batch * args.duration / STEP * 4 * 8
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"quarter car, batch {args.batch} nonlinear configs, {args.duration:g} s at {STEP * 1e3:g} ms step "
          f"(1-min load average {load:.1f} on {os.cpu_count()} cores)")
    print(f"  compiled core, 1 thread : {r1:12,.0f} config-s/s  (wall {w1:.2f} s; {c1:,.0f} per CPU-second; "
          f"target >= 50,000)")
    print(f"  compiled core, {nt} threads: {rn:12,.0f} config-s/s  (wall {wn:.2f} s; target >= 100,000)")
    print(f"  2 joblib workers        : {prate:12,.0f} config-s/s  (wall {pwall:.2f} s; 1 numba thread each)")
    print(f"  NumPy core (previous)   : {rnp:12,.0f} config-s/s  ({dur_np:g} s run, wall {wnp:.2f} s) -> compiled "
          f"{r1 / rnp:.1f}x on one thread, {rn / rnp:.1f}x on {nt}; per CPU-second {c1 / cnp:.1f}x")
    print(f"  solve_ivp baseline      : {base:12,.1f} config-s/s  ({args.baseline_configs} configs, RK45 rtol 1e-6) "
          f"-> {rn / base:,.0f}x")
    print(f"  Lyapunov RMS            : {ly_batch:12,.0f} evaluations/s batched ({ly_single:,.0f}/s one at a time "
          f"with scipy)")
    print(f"  peak memory             : {peak / 2**20:12,.1f} MiB compiled, {peak_np / 2**20:.1f} MiB NumPy core "
          f"(tracemalloc, batch of {args.batch}; the 4-state trace would be {trace / 2**20:,.0f} MiB)")


if __name__ == "__main__":
    main()
