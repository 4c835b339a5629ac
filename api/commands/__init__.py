"""CLI sub-commands, one module each; every module defines ``add_parser(subparsers)``."""

COMMAND_MODULES: list = []
