"""``damperopt export RESULT.json --format csv|json|md|pdf [--units ...] [--out FILE]``: the revalving sheet of a result."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from damperopt.errors import InputError


def add_parser(sub) -> None:
    p = sub.add_parser("export", help="write a result's revalving sheet as CSV, JSON, Markdown or a one-page PDF",
                       description="The supplier's revalving sheet of a result.json: per axle the recommended "
                                   "force at each dyno velocity (to 0.5 m/s) with its tolerance band and the "
                                   "current damper, in N and lbf at m/s and in/s; physical damping ratios.")
    p.add_argument("result_file", metavar="RESULT.json")
    p.add_argument("--format", choices=("csv", "json", "md", "pdf"), default="csv")
    p.add_argument("--units", choices=("si", "metric-mm", "imperial"), default="si",
                   help="unit system of the header and the first table columns (default si)")
    p.add_argument("--out", metavar="FILE", help="file to write (default stdout; required for pdf)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from damperopt.optimizer.revalving import revalving_sheet

    path = Path(args.result_file)
    if not path.is_file():
        raise InputError(f"{path}: file not found")
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except json.JSONDecodeError as exc:
        raise InputError(f"{path}: not valid JSON: {exc}") from None
    if not isinstance(doc, dict) or "revalving" not in doc:
        raise InputError(f"{path}: not a damperopt result (no 'revalving' key)")
    sheet = revalving_sheet(doc, units=args.units)
    if args.format == "pdf":
        if not args.out:
            raise InputError("--out: required with --format pdf (a PDF is not written to a terminal)", field="--out")
        sheet.to_pdf(args.out)
        return 0
    text = {"csv": sheet.to_csv, "json": sheet.to_json,
            "md": lambda: sheet.to_markdown("damper_curves.png" if "damper_curves.png" in doc.get("artifacts", []) else None)}[args.format]()
    if args.out:
        Path(args.out).write_text(text, encoding="utf-8")
    else:
        sys.stdout.write(text)
    return 0
