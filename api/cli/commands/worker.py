"""``damperopt worker``: a worker supervisor alone, for more machines on one job store."""

from __future__ import annotations

import argparse
import logging
from pathlib import Path


def add_parser(sub) -> None:
    p = sub.add_parser("worker", help="run job slots against a shared job store (no HTTP)",
                       description="Claim queued jobs from the job store and run them, each in its own process, "
                                   "until SIGINT/SIGTERM. All workers and servers must share the database and the "
                                   "results folder.")
    p.add_argument("--database", metavar="URL", help="job store URL (sqlite:///PATH or postgresql+psycopg://...)")
    p.add_argument("--workers", type=int, metavar="N", help="job slots (DAMPEROPT_WORKERS, default 1)")
    p.add_argument("--results", metavar="DIR", type=Path, help="results folder (DAMPEROPT_RESULTS_DIR)")
    p.add_argument("--log-level", default="info", choices=("debug", "info", "warning", "error"))
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from damperopt.api.service.settings import load_settings
    from damperopt.api.service.worker import run_worker

    logging.basicConfig(level=args.log_level.upper(), format="%(asctime)s %(levelname)s %(name)s: %(message)s")
    run_worker(load_settings(database_url=args.database, workers=args.workers, results_dir=args.results))
    return 0
