"""Full-car batch throughput: the compiled stepping core against the previous NumPy
core and scipy's solve_ivp, measured in the same run.

Throughput is config-seconds per wall-second: batch size x simulated time / wall
time. The batch is 200 URE05e variants (examples/ure05e_vehicle.yaml) differing in
their front and rear dual-rate damper coefficient c (1000..8000 N s/m), in a
step steer of 10 deg at 16.1 m/s on a flat road (the cost of a step does not
depend on the road). Two figures: the simulation alone (discretisation, damper
tables and the time loop) and with the model build (``full_car_from_vehicle`` from
200 vehicle specs). The NumPy core is the one kept as the test reference
(tests/models/reference_numpy_core.py), on the same car. The solve_ivp baseline
integrates one member (RK45, rtol 1e-6, atol 1e-9) on the same right-hand side
``x' = A x + B u + E r(x)``. Memory: tracemalloc peak of a separate run (not timed).
Target (issue 11): >= 10,000 config-s/s.

Run: ``python benchmarks/bench_full_car.py [--batch 200] [--duration 5] [--threads N]``.
"""

from __future__ import annotations

import argparse
import copy
import sys
import time
import tracemalloc
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

from damperopt.models.full_car import N_STATES, full_car_from_vehicle, simulate_full_car
from damperopt.models.vehicle import load_vehicle

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "models"))
import reference_numpy_core as numpy_core  # noqa: E402  (the previous NumPy core, kept for the tests)

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "ure05e_vehicle.yaml"


def batch_vehicles(n: int):
    doc = load_vehicle(EXAMPLE).model_dump(exclude_none=True)
    out = []
    for c in np.linspace(1000.0, 8000.0, n):
        d = copy.deepcopy(doc)
        d["front"]["damper"]["c"] = float(c)
        d["rear"]["damper"]["c"] = float(c) * 0.9
        out.append(load_vehicle(d))
    return out


def main(argv=None) -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--batch", type=int, default=200)
    ap.add_argument("--duration", type=float, default=5.0)
    ap.add_argument("--step", type=float, default=0.001)
    ap.add_argument("--threads", type=int, default=None, help="numba threads (default: all cores)")
    args = ap.parse_args(argv)
    if args.threads:
        import numba
        numba.set_num_threads(args.threads)
    vs = batch_vehicles(args.batch)
    u, h = 16.1, args.step
    steps = int(round(args.duration / h))
    steer = np.zeros(steps)
    k0, kr = int(0.5 / h), int(0.1 / h)
    steer[k0:k0 + kr] = np.radians(10.0) / vs[0].steering_ratio / (kr * h)
    simulate_full_car(full_car_from_vehicle(vs[:2], u), h, steer_rate=steer[:50], keep=("yaw_rate",))  # warm

    t0 = time.perf_counter()
    car = full_car_from_vehicle(vs, u)
    t1, c1 = time.perf_counter(), time.process_time()
    run = simulate_full_car(car, h, steer_rate=steer, keep=("yaw_rate",))
    t2, c2 = time.perf_counter(), time.process_time()
    sim, build = t2 - t1, t1 - t0
    ours, ours_build = args.batch * args.duration / sim, args.batch * args.duration / (sim + build)

    t3 = time.perf_counter()
    ref = numpy_core.simulate_full_car(car, h, steer_rate=steer, keep=("yaw_rate",))
    wall_np = time.perf_counter() - t3
    rate_np = args.batch * args.duration / wall_np
    agree = float(np.max(np.abs(run.outputs["yaw_rate"] - ref.outputs["yaw_rate"]))
                  / np.max(np.abs(ref.outputs["yaw_rate"])))

    tracemalloc.start()
    simulate_full_car(car, h, steer_rate=steer, keep=("yaw_rate",))
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()

    one = full_car_from_vehicle(vs[:1], u)
    res = numpy_core._residual_function(one, True)
    A, B, E = one.A[0], one.B[0], one.E[0]

    def rhs(t, x):
        k = min(int(t / h), steps - 1)
        uu = np.zeros((B.shape[1], 1))
        uu[4, 0] = steer[k]
        r, _ = res(x[:, None], uu)
        return A @ x + B @ uu[:, 0] + E @ r[:, 0]

    t1 = time.perf_counter()
    sol = solve_ivp(rhs, (0.0, args.duration), np.zeros(N_STATES), rtol=1e-6, atol=1e-9, max_step=0.01)
    wall_ivp = time.perf_counter() - t1
    ivp = args.duration / wall_ivp
    r_end = float(run.outputs["yaw_rate"][-1, 0])
    r_ivp = float(sol.y[16, -1])
    import numba
    import os
    print(f"full car, batch {args.batch}, {args.duration:g} s at h = {h * 1e3:g} ms, {numba.get_num_threads()} "
          f"numba threads (1-min load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores)")
    print(f"  compiled core : {ours:12,.0f} config-s/s  (simulation {sim:.3f} s; with the model build "
          f"{build:.3f} s: {ours_build:,.0f} config-s/s; {args.batch * args.duration / (c2 - c1):,.0f} per CPU-second; "
          f"target >= 10,000)")
    print(f"  NumPy core    : {rate_np:12,.0f} config-s/s  (wall {wall_np:.2f} s) -> compiled {ours / rate_np:.1f}x; "
          f"yaw rates agree to {agree:.1e} relative")
    print(f"  solve_ivp     : {ivp:12,.1f} config-s/s  (RK45 rtol 1e-6, one config, {sol.nfev} evaluations) -> "
          f"{ours / ivp:,.0f}x; final yaw rate member 0: {r_end:.6f} vs {r_ivp:.6f} rad/s "
          f"(rel. diff {abs(r_end - r_ivp) / abs(r_ivp):.1e})")
    print(f"  peak memory   : {peak / 2**20:12,.1f} MiB (tracemalloc, the simulation of the batch; its whole "
          f"25-state trace would be {steps * args.batch * N_STATES * 8 / 2**20:,.0f} MiB)")


if __name__ == "__main__":
    main()
