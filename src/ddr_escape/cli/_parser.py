"""The ``ddr-escape`` argument parser: the top-level parser and its subcommands.

Each subcommand's parser (its flags, help, units and examples) is built by the
``add_<name>`` function of its command module (:data:`COMMANDS`), beside the
``run_<name>`` function that runs it; this module holds only the top-level parser
and the loop over the commands.

Building the parser imports nothing heavy: a command module imports matplotlib,
scipy, numba or the web server only inside its ``run_<name>``, so that
``ddr-escape value`` does not load matplotlib or scipy.
"""

from __future__ import annotations

import argparse
from types import ModuleType

from .._version import __version__
from . import _demo as demo
from . import _draw as draw
from . import _explore as explore
from . import _kernel as kernel
from . import _multi as multi
from . import _play as play
from . import _solve as solve
from . import _study as study
from ._args import GAME_EPILOG, Parser
from ._report import PROG

__all__ = ["COMMANDS", "build_parser"]

COMMANDS: dict[str, ModuleType] = {
    "demo": demo,
    "value": solve,
    "simulate": play,
    "figures": draw,
    "partition": draw,
    "sweep": study,
    "benchmark": study,
    "kernel": kernel,
    "explore": explore,
    "multi": multi,
}
"""The module of :mod:`ddr_escape.cli` that holds each subcommand, in the order of the
help: its ``add_<name>(subparsers)`` adds the subcommand's parser, its
``run_<name>(args)`` runs it."""


def build_parser() -> argparse.ArgumentParser:
    """The ``ddr-escape`` argument parser with all its subcommands.

    Returns
    -------
    argparse.ArgumentParser
        The top-level parser; each subcommand's namespace has ``command`` (its
        name) and ``command_module`` (the name of its module in :data:`COMMANDS`).
    """
    parser = Parser(
        prog=PROG,
        description=(
            "Exact solution of the pursuit-evasion game of a differential drive robot\n"
            "escaping from a circular detection region (U. Ruiz, arXiv 2501.18899)."
        ),
        epilog=GAME_EPILOG + "\nexamples:\n  ddr-escape demo\n  ddr-escape value 1.5 0.2 --json\n"
        "\nRun 'ddr-escape SUBCOMMAND --help' for the flags of a subcommand.",
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    subparsers = parser.add_subparsers(
        dest="command", metavar="SUBCOMMAND", required=True, parser_class=Parser
    )
    for name, module in COMMANDS.items():
        sub = getattr(module, f"add_{name}")(subparsers)
        sub.set_defaults(command_module=module.__name__.rpartition(".")[2])
    return parser
