"""``damperopt optimise JOB.yaml [--out DIR] [--workers N] [--backend loky|dask] [--scheduler ADDRESS]``."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from damperopt.api.cli.progress import ProgressBar


def add_parser(sub) -> None:
    p = sub.add_parser("optimise", help="run an optimisation job: windows, revalving spec, plots",
                       description="Search the job's damper parameters, write DIR/result.json, "
                                   "DIR/revalving.{csv,json,md} and plots, and print the windows.")
    p.add_argument("job_file", metavar="JOB.yaml")
    p.add_argument("--out", metavar="DIR", help="output folder (default results/<job name>)")
    p.add_argument("--workers", type=int, default=1, help="joblib workers (default 1)")
    p.add_argument("--backend", choices=("loky", "dask"), default="loky")
    p.add_argument("--scheduler", metavar="ADDRESS", help="dask.distributed scheduler, with --backend dask")
    p.add_argument("--cache", metavar="DIR", help="joblib cache of evaluations (default results/.cache)")
    p.add_argument("--no-cache", action="store_true", help="do not cache evaluations")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=run)


def format_windows(result: dict) -> str:
    """The windows as a table a person reads."""
    rows = [("axle", "quantity", "low", "high", "unit")]
    units = {"c": "N s/m", "c_high": "N s/m", "e_d": "-", "knee": "m/s", "progressivity": "-"}
    for axle, w in result["windows"].items():
        if not w:
            continue
        for k, v in w.items():
            if isinstance(v, list) and len(v) == 2:
                unit = units.get(k, "N s/m" if "speed" in k else "")
                rows.append((axle, k, f"{v[0]:.4g}", f"{v[1]:.4g}", unit))
        for k, v in w.get("damping_ratio", {}).items():
            rows.append((axle, f"zeta {k} (physical)", f"{v[0]:.3g}", f"{v[1]:.3g}", "-"))
        rows += _click_rows(result, axle)
    from damperopt.api.cli.tables import render

    return render(rows[0], rows[1:], right=(2, 3))


def _click_rows(result: dict, axle: str) -> list[tuple[str, ...]]:
    """The window and the tolerance band in clicks, where the axle has a click map (the revalving sheet's)."""
    from damperopt.optimizer.revalving import revalving_sheet

    if not result.get("revalving", {}).get("axles", {}).get(axle, {}).get("header", {}).get("click_maps"):
        return []
    sheet = {a.axle: a for a in revalving_sheet(result).axles}
    rows = []
    for k, c in sheet[axle].header.get("clicks", {}).items():
        for what in ("window", "tolerance"):
            cl = c[what]["clicks"]
            rows.append((axle, f"clicks {k} ({what})", str(cl[0]) if cl else "-", str(cl[-1]) if cl else "-",
                         "click" if cl else "not reachable"))
    return rows


def run(args: argparse.Namespace) -> int:
    from damperopt.optimizer.jobs import load_job
    from damperopt.optimizer.run import run_job

    job = load_job(args.job_file)
    if args.workers < 1:
        from damperopt.errors import InputError

        raise InputError(f"--workers = {args.workers}: must be >= 1")
    out = Path(args.out) if args.out else Path("results") / job.name
    cache = None if args.no_cache else Path(args.cache or "results/.cache")
    bar = ProgressBar(False if args.quiet else None, desc=job.name)
    try:
        result = run_job(job, out, progress=bar, n_jobs=args.workers, backend=args.backend,
                         scheduler=args.scheduler, cache_dir=cache)
    finally:
        bar.close()
    print(f"job {result['name']} ({result['method']}, {result['evaluations']} evaluations, {result['elapsed_s']:.1f} s)")
    print(f"objective: baseline {result['baseline']['objective']:.4f} -> recommended {result['objective']:.4f} "
          f"({100 * result['objective_change']:+.1f} %)")
    print(format_windows(result))
    for line in result.get("warnings", []):  # at_bound parameters, limits that never bind
        print(f"warning: {line}", file=sys.stderr)
    print(f"written: {out}/result.json, revalving.csv/json/md, {', '.join(result['artifacts'])}")
    return 0
