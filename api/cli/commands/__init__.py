"""CLI sub-commands, one module each; every module defines ``add_parser(subparsers)``."""

from damperopt.api.cli.commands import road
from damperopt.api.cli.commands import damper
from damperopt.api.cli.commands import analyse, simulate
from damperopt.api.cli.commands import optimise, export
from damperopt.api.cli.commands import serve, worker, nightly
from damperopt.api.cli.commands import tyre

COMMAND_MODULES: list = [road, damper, tyre, analyse, simulate, optimise, export, serve, worker, nightly]
