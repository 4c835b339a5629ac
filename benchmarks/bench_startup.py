"""Start-up costs: ``damperopt --help`` and ``--version`` wall time, the import of the
models, and the compiled core's first-run compile time against a warm cache.

Each figure is the median of ``--repeat`` fresh processes (the machine is shared:
the median resists a neighbour's burst). The compile times run ``models.core.warm()``
(a tiny quarter car and full car) in a fresh process with ``NUMBA_CACHE_DIR`` pointing
at an empty directory (cold: numba compiles every loop and writes the cache) and then
again at the same directory (warm: the cache is loaded). The baseline for the warm
figure is the cold one, measured in the same run.

Run: ``python benchmarks/bench_startup.py [--repeat 5]``.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time


def _wall(cmd, env=None) -> float:
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env)
    return time.perf_counter() - t0


def _median(cmd, repeat, env=None) -> float:
    return statistics.median(_wall(cmd, env) for _ in range(repeat))


WARM = ("import time; t0 = time.perf_counter(); from damperopt.models.core import warm; warm(); "
        "print(time.perf_counter() - t0)")
IMPORTS = ("import sys, time; t0 = time.perf_counter(); import damperopt.models.full_car, damperopt.models.ride; "
           "print(time.perf_counter() - t0, 'numba' in sys.modules)")


def _inner(code, env=None) -> list:
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True, env=env)
    return out.stdout.split()


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args(argv)
    py = sys.executable
    help_ = _median([py, "-m", "damperopt.api.cli", "--help"], args.repeat)
    version = _median([py, "-m", "damperopt.api.cli", "--version"], args.repeat)
    bare = _median([py, "-c", "pass"], args.repeat)
    imp = [_inner(IMPORTS) for _ in range(args.repeat)]
    imp_t = statistics.median(float(r[0]) for r in imp)
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        cold = float(_inner(WARM, env)[0])
        warm = statistics.median(float(_inner(WARM, env)[0]) for _ in range(args.repeat))
    print(f"start-up, median of {args.repeat} processes (python itself: {bare * 1e3:.0f} ms)")
    print(f"  damperopt --help     : {help_ * 1e3:7.0f} ms wall (target < 500 ms)")
    print(f"  damperopt --version  : {version * 1e3:7.0f} ms wall")
    print(f"  import models.full_car, models.ride: {imp_t * 1e3:.0f} ms (numba imported: {imp[0][1]})")
    print(f"  core, first run (cold cache, compiles): {cold:6.2f} s")
    print(f"  core, later runs (warm cache)         : {warm:6.2f} s  ({cold / warm:.0f}x faster than cold)")


if __name__ == "__main__":
    main()
