"""Full-car batch throughput against scipy's solve_ivp, measured in the same run.

Throughput is config-seconds per wall-second: batch size x simulated time / wall
time. The batch is 200 URE05e variants (examples/ure05e_vehicle.yaml) differing in
their front and rear dual-rate damper coefficient c (1000..8000 N s/m), in a
step steer of 10 deg at 16.1 m/s on a flat road (the cost of a step does not
depend on the road; building the model and tabulating the dampers is included in
the wall time). The baseline integrates one
member with ``solve_ivp`` (RK45, rtol 1e-6, atol 1e-9) on the same right-hand side
``x' = A x + B u + E r(x)`` (same damper and tyre laws, piecewise-constant inputs).
Target: >= 1000 config-s/s on a 2-core machine.

Run: ``python benchmarks/bench_full_car.py [--batch 200] [--duration 5]``.
"""

from __future__ import annotations

import argparse
import copy
import time
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

from damperopt.models.full_car import N_STATES, _residual_function, full_car_from_vehicle, simulate_full_car
from damperopt.models.vehicle import load_vehicle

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
    args = ap.parse_args(argv)
    vs = batch_vehicles(args.batch)
    u, h = 16.1, args.step
    steps = int(round(args.duration / h))
    steer = np.zeros(steps)
    k0, kr = int(0.5 / h), int(0.1 / h)
    steer[k0:k0 + kr] = np.radians(10.0) / vs[0].steering_ratio / (kr * h)

    t0 = time.perf_counter()
    car = full_car_from_vehicle(vs, u)
    run = simulate_full_car(car, h, steer_rate=steer, keep=("yaw_rate",))
    wall = time.perf_counter() - t0
    ours = args.batch * args.duration / wall

    one = full_car_from_vehicle(vs[:1], u)
    res = _residual_function(one, True)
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
    print(f"full car, batch {args.batch}, {args.duration:g} s at h = {h * 1e3:g} ms: {wall:.2f} s wall "
          f"(build included) -> {ours:,.0f} config-s/s")
    print(f"solve_ivp RK45 (rtol 1e-6), one config: {wall_ivp:.2f} s wall, {sol.nfev} evaluations -> "
          f"{ivp:,.1f} config-s/s")
    print(f"ratio: {ours / ivp:,.0f}x; final yaw rate member 0: fixed step {r_end:.6f}, solve_ivp {r_ivp:.6f} rad/s "
          f"(rel. diff {abs(r_end - r_ivp) / abs(r_ivp):.1e})")
    print(f"target >= 1000 config-s/s: {'met' if ours >= 1000 else 'NOT met'}")


if __name__ == "__main__":
    main()
