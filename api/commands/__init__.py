"""CLI sub-commands, one module each; every module defines ``add_parser(subparsers)``."""

from api.commands import road
from api.commands import damper
from api.commands import analyse, simulate
from api.commands import optimise, export
from api.commands import serve, worker, nightly

COMMAND_MODULES: list = [road, damper, analyse, simulate, optimise, export, serve, worker, nightly]
