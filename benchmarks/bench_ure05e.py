"""Benchmark: the URE05e example job end to end (examples/ure05e.yaml).

Prints evaluations, wall time, evaluations per second and peak memory (of this
process and its joblib workers' largest resident set) for 1 worker and for 2
workers in the same run, so the ratio is measured, not assumed. No cache.
Run: ``python benchmarks/bench_ure05e.py [--workers 2]``.
"""

from __future__ import annotations

import argparse
import resource
import time
import tracemalloc
from pathlib import Path

from optimizer.jobs import load_job
from optimizer.run import run_job

ROOT = Path(__file__).resolve().parent.parent


def run(n_jobs: int) -> tuple[dict, float, float]:
    job = load_job(ROOT / "examples" / "ure05e.yaml")
    tracemalloc.start()
    t0 = time.perf_counter()
    res = run_job(job, None, n_jobs=n_jobs, plots=False)
    wall = time.perf_counter() - t0
    peak = tracemalloc.get_traced_memory()[1] / 2**20
    tracemalloc.stop()
    return res, wall, peak


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args(argv)
    rows = []
    for n in sorted({1, args.workers}):
        res, wall, peak = run(n)
        rows.append((n, res["evaluations"], wall, peak))
        print(f"workers {n}: {res['evaluations']} evaluations (parameter sets x 3 scenarios) in {wall:.1f} s, "
              f"{res['evaluations'] / wall:.1f} evaluations/s, peak traced memory {peak:.0f} MiB (main process)")
    rss = max(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss, resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)
    print(f"largest resident set (main or a worker): {rss / 1024:.0f} MiB")
    if len(rows) == 2:
        print(f"speed-up with {rows[1][0]} workers: {rows[0][2] / rows[1][2]:.2f}x")


if __name__ == "__main__":
    main()
