"""``damperopt serve``: the HTTP API with its own worker supervisor (one command, the whole service)."""

from __future__ import annotations

import argparse
import logging
from pathlib import Path


def add_parser(sub) -> None:
    p = sub.add_parser("serve", help="run the HTTP API and its worker supervisor",
                       description="Serve the HTTP API (docs/service.md) and run DAMPEROPT_WORKERS job slots in "
                                   "the same service; more machines can join with 'damperopt worker' on the same "
                                   "database. Configuration: DAMPEROPT_* variables (docs/service.md); flags win.")
    p.add_argument("--host", default="127.0.0.1", help="address to listen on (default 127.0.0.1)")
    p.add_argument("--port", type=int, default=8000, help="TCP port (default 8000)")
    p.add_argument("--database", metavar="URL", help="job store URL (sqlite:///PATH or postgresql+psycopg://...)")
    p.add_argument("--workers", type=int, metavar="N", help="job slots in this process (0: API only)")
    p.add_argument("--results", metavar="DIR", type=Path, help="results folder (DAMPEROPT_RESULTS_DIR)")
    p.add_argument("--log-level", default="info", choices=("debug", "info", "warning", "error"))
    p.add_argument("--insecure", action="store_true",
                   help="allow a non-loopback --host without DAMPEROPT_API_TOKEN (warned at every start)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from damperopt.api.service.settings import load_settings
    from damperopt.api.web.server import serve

    logging.basicConfig(level=args.log_level.upper(), format="%(asctime)s %(levelname)s %(name)s: %(message)s")
    serve(load_settings(database_url=args.database, workers=args.workers, results_dir=args.results),
          host=args.host, port=args.port, log_level=args.log_level, insecure=args.insecure)
    return 0
