"""Benchmark: the URE05e example job end to end (examples/ure05e.yaml).

Prints evaluations, wall time and evaluations per second for 1 worker and for 2
workers in the same run, so the ratio is measured, not assumed, and the largest
resident set of the process and its joblib workers. No cache, no plots.
Run: ``python benchmarks/bench_ure05e.py [--workers 2]``.
"""

from __future__ import annotations

import argparse
import resource
import time
from pathlib import Path

from damperopt.optimizer.jobs import load_job
from damperopt.optimizer.run import run_job

ROOT = Path(__file__).resolve().parent.parent


def run(n_jobs: int) -> tuple[dict, float]:
    job = load_job(ROOT / "examples" / "ure05e.yaml")
    t0 = time.perf_counter()
    res = run_job(job, None, n_jobs=n_jobs, plots=False)
    return res, time.perf_counter() - t0


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args(argv)
    rows = []
    for n in sorted({1, args.workers}):
        res, wall = run(n)
        rows.append((n, res["evaluations"], wall))
        print(f"workers {n}: {res['evaluations']} evaluations (parameter sets, each on all 3 scenarios) in "
              f"{wall:.1f} s, {res['evaluations'] / wall:.1f} evaluations/s")
    rss = max(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss, resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)
    print(f"largest resident set (main or a worker): {rss / 1024:.0f} MiB")
    if len(rows) == 2:
        print(f"speed-up with {rows[1][0]} workers: {rows[0][2] / rows[1][2]:.2f}x")


if __name__ == "__main__":
    main()
