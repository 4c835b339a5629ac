"""``damperopt nightly JOBS_DIR [--results results/]``: run every job file in a folder.

The work is :func:`damperopt.api.service.nightly.run_nightly`; exit status 1 if any
job failed or was invalid, else 0.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path


def add_parser(sub) -> None:
    p = sub.add_parser("nightly", help="run every job file in a folder; skip specs that already have a result",
                       description="Run every job file (*.yaml, *.yml, *.json) in JOBS_DIR into "
                                   "RESULTS/<YYYY-MM-DD>/<job-name>/, skipping jobs whose spec hash already has a "
                                   "result and, with a note, vehicle and scenario files (recognised by their "
                                   "schema, not their name); write RESULTS/<YYYY-MM-DD>/index.{json,md}, appending "
                                   "when the day already has one. Resumable after an interruption. Exit status 1 "
                                   "if a job of this run failed or was invalid.")
    p.add_argument("jobs_dir", metavar="JOBS_DIR", type=Path)
    p.add_argument("--results", metavar="DIR", type=Path, default=Path("results"),
                   help="results folder (default results/)")
    p.add_argument("--date", metavar="YYYY-MM-DD", help="the run's folder name (default: today, local time)")
    p.add_argument("--workers", type=int, default=1, metavar="N", help="joblib workers inside each job")
    p.add_argument("--backend", choices=("loky", "dask"), default=None,
                   help="joblib backend of each job (default DAMPEROPT_BACKEND or loky)")
    p.add_argument("--scheduler", metavar="ADDRESS", default=None,
                   help="dask.distributed scheduler address (with --backend dask; default DAMPEROPT_SCHEDULER)")
    p.add_argument("--quiet", action="store_true", help="no progress on stderr")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from damperopt.api.cli.progress import progress_bar
    from damperopt.api.service.nightly import run_nightly
    from damperopt.api.service.runner import default_runner
    from damperopt.api.service.settings import load_settings

    settings = load_settings(backend=args.backend, scheduler=args.scheduler)

    def say(line: str) -> None:
        if not args.quiet:
            print(line, file=sys.stderr, flush=True)

    index = run_nightly(args.jobs_dir, args.results, default_runner(), date=args.date, n_jobs=args.workers,
                        backend=settings.backend, scheduler=settings.scheduler,
                        progress=lambda label, total: progress_bar(label, total, quiet=args.quiet), report=say)
    s = index["summary"]
    print(f"nightly {index['date']}: {s['succeeded']} succeeded, {s['skipped']} skipped, {s['failed']} failed, "
          f"{s['invalid']} invalid; index: {Path(args.results) / index['date'] / 'index.md'}")
    return 1 if s["failed"] or s["invalid"] else 0

