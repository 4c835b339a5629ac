"""The CLI sub-commands, one module each.

A command module defines ``add_parser(subparsers)``, which adds its parser and sets
``func`` (``func(args) -> exit status``). It imports only the standard library at
module level; the library it calls (physics, optimiser, service) is imported inside
``func``, so ``damperopt --help`` stays fast. Adding a command: a new module here
and its name in the one line below (the order ``--help`` lists them).
"""

from damperopt.api.cli.commands import analyse, damper, export, log, nightly, optimise, road, serve, simulate, tyre, worker

COMMAND_MODULES = (road, damper, tyre, analyse, simulate, log, optimise, export, serve, worker, nightly)
