"""``damperopt export RESULT.json --format csv|json|md [--out FILE]``: the revalving specification of a result."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from damperopt.errors import InputError


def add_parser(sub) -> None:
    p = sub.add_parser("export", help="write a result's revalving specification as CSV, JSON or Markdown")
    p.add_argument("result_file", metavar="RESULT.json")
    p.add_argument("--format", choices=("csv", "json", "md"), default="csv")
    p.add_argument("--out", metavar="FILE", help="file to write (default stdout)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from damperopt.optimizer.revalving import revalving_from_dict

    path = Path(args.result_file)
    if not path.is_file():
        raise InputError(f"{path}: file not found")
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except json.JSONDecodeError as exc:
        raise InputError(f"{path}: not valid JSON: {exc}") from None
    if not isinstance(doc, dict) or "revalving" not in doc:
        raise InputError(f"{path}: not a damperopt result (no 'revalving' key)")
    spec = revalving_from_dict(doc["revalving"])
    text = {"csv": spec.to_csv, "json": spec.to_json,
            "md": lambda: spec.to_markdown("damper_curves.png" if "damper_curves.png" in doc.get("artifacts", []) else None)}[args.format]()
    if args.out:
        Path(args.out).write_text(text, encoding="utf-8")
    else:
        sys.stdout.write(text)
    return 0
