"""Benchmark: the URE05e example job end to end (examples/ure05e.yaml).

Prints evaluations, wall time and evaluations per second for one process (the compiled
core on all numba threads) and for 2 joblib workers (one numba thread each), and for
one process on the previous NumPy core (tests/models/reference_numpy_core.py patched in
for the models' stepping functions), all in the same run, so the ratios are measured,
not assumed; and the largest resident set of the process and its joblib workers. The
compile cache is warmed first (its cold cost is bench_startup.py's). No cache, no plots.
Target (issue 11): <= 10 s on 2 cores.
Run: ``python benchmarks/bench_ure05e.py [--workers 2] [--no-numpy]``.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import resource
import sys
import time
from pathlib import Path

from damperopt.optimizer.jobs import load_job
from damperopt.optimizer.run import run_job

ROOT = Path(__file__).resolve().parent.parent


@contextlib.contextmanager
def numpy_core():
    """The models' stepping functions replaced by the previous NumPy core (one process).

    The event scenarios (kerb, braking: models.events) have no NumPy-core version; they
    step through the compiled core in this baseline too, with the compiled core's own ride
    accumulator (the reference core's simulate uses its own), so the ratio understates
    the NumPy core's cost on a job that has events."""
    sys.path.insert(0, str(ROOT / "tests" / "models"))
    import reference_numpy_core as ref

    from damperopt.models import full_car, handling, ride
    saved = [(m, k, getattr(m, k)) for m, k in ((full_car, "simulate_full_car"), (handling, "simulate_full_car"),
                                                 (ride, "simulate"))]
    full_car.simulate_full_car = handling.simulate_full_car = ref.simulate_full_car
    ride.simulate = ref.simulate
    try:
        yield
    finally:
        for m, k, v in saved:
            setattr(m, k, v)


def run(n_jobs: int) -> tuple[dict, float]:
    job = load_job(ROOT / "examples" / "ure05e.yaml")
    t0 = time.perf_counter()
    res = run_job(job, None, n_jobs=n_jobs, plots=False)
    return res, time.perf_counter() - t0


def main(argv=None):
    import numba

    from damperopt.models.core import warm
    ap = argparse.ArgumentParser()
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--no-numpy", action="store_true", help="skip the NumPy-core baseline (about a minute)")
    args = ap.parse_args(argv)
    warm()
    print(f"URE05e job, {numba.get_num_threads()} numba threads in the main process, 1-min load average "
          f"{os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    rows = []
    for n in sorted({1, args.workers}):
        res, wall = run(n)
        rows.append((n, res["evaluations"], wall))
        what = "one process" if n == 1 else f"{n} joblib workers"
        print(f"  compiled core, {what}: {res['evaluations']} evaluations (parameter sets, each on every scenario "
              f"of the job) in {wall:.1f} s, {res['evaluations'] / wall:.1f} evaluations/s (target <= 10 s)")
    rss = max(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss, resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)
    if len(rows) == 2:
        print(f"  {rows[1][0]} workers against one process: {rows[0][2] / rows[1][2]:.2f}x")
    if not args.no_numpy:
        with numpy_core():
            res, wall = run(1)
        print(f"  NumPy core, one process: {res['evaluations']} evaluations in {wall:.1f} s -> compiled "
              f"{wall / rows[0][2]:.1f}x faster (one process)")
    print(f"  largest resident set (main or a worker): {rss / 1024:.0f} MiB")


if __name__ == "__main__":
    main()
