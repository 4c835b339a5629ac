"""CLI sub-commands, one module each; every module defines ``add_parser(subparsers)``."""

from damperopt.api.commands import road
from damperopt.api.commands import damper
from damperopt.api.commands import analyse, simulate
from damperopt.api.commands import optimise, export
from damperopt.api.commands import serve, worker, nightly

COMMAND_MODULES: list = [road, damper, analyse, simulate, optimise, export, serve, worker, nightly]
