"""The ``damperopt`` command line.

Exit status: 0 success; 2 bad input (the message names the file, the field path
and the allowed range); 1 anything else. Each sub-command lives in its own module
under :mod:`damperopt.api.cli.commands` and registers itself through ``add_parser``;
each parses its arguments, makes one library call and prints. Nothing heavy is
imported before a command runs: ``damperopt --help`` and ``--version`` answer at
once.
"""

from __future__ import annotations

import argparse
import os
import sys
import traceback

from damperopt.api.cli.commands import COMMAND_MODULES
from damperopt.errors import InputError


def _version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("damperopt")
    except PackageNotFoundError:  # pragma: no cover - a source tree without metadata
        return "0+unknown"


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="damperopt",
        description="Damper-setting optimisation: roads, ride and handling models, windows, revalving specs.",
    )
    parser.add_argument("--version", action="version", version=f"damperopt {_version()}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for module in COMMAND_MODULES:
        module.add_parser(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run the CLI; return the exit status (also used by ``sys.exit``)."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        status = args.func(args)
    except InputError as exc:
        print(f"damperopt: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("damperopt: interrupted", file=sys.stderr)
        return 130
    except Exception as exc:  # noqa: BLE001 - the CLI's last line of defence
        if os.environ.get("DAMPEROPT_DEBUG"):
            traceback.print_exc()
        print(f"damperopt: failed: {type(exc).__name__}: {exc}", file=sys.stderr)
        return 1
    return int(status or 0)


def entry() -> None:  # pragma: no cover - console-script shim
    sys.exit(main())


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
