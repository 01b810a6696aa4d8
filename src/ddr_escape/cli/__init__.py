"""The top layer, the ``ddr-escape`` command line.

Subcommands (``ddr-escape SUBCOMMAND --help`` gives units and an example for each):

``demo``
    Solve the game of the paper's Section VII, print a summary (parameters, ratios,
    usable part, switch time, escape time of the Section VII play against the
    paper's 3.84 s, its phases) and write every paper figure and an animation.
``value X Y``
    The value (time to escape), the region and both players' optimal controls at a
    reduced state, or at a realistic one with ``--realistic XP YP XE YE THETA``; or,
    with ``--input FILE [--output FILE]``, of every row of a file (:mod:`._batch`).
``simulate``
    Play a game from a realistic or reduced state with chosen strategies; write the
    trajectory (CSV/JSON/NPZ, or ``--json`` on stdout), a figure and a GIF.
``figures``
    Write the paper's figures 1-6.
``partition``
    Draw the partition of the reduced space into regions.
``sweep``
    Characterize the solution over a grid of (rho_v, rho_l).
``benchmark``
    Time the solver and print the table.
``explore``
    Serve the interactive explorer on this machine and open it in the browser
    (:mod:`ddr_escape.web`).
``multi {bounds,play}``
    Several detection regions: certified bounds on the time to escape, and plays
    (:mod:`ddr_escape.multi`).

Every subcommand that takes a game has the flags ``--evader-speed``,
``--pursuer-speed``, ``--half-axle`` and ``--detection-radius`` (defaults: the
paper's Section VII values 1 m/s, 0.6 m/s, 1 m, 2 m) and the shortcuts ``--rho-v``
(pursuer speed = rho_v x evader speed) and ``--rho-l`` (detection radius =
rho_l x half-axle).

Bad input prints one line ``ddr-escape: error: ...`` on stderr naming the parameter
and the rule, and exits with status 2. An unexpected failure prints one line and
exits with status 1; set ``DDR_ESCAPE_DEBUG=1`` to see its traceback instead.

The top-level parser (:mod:`._parser`) and the argument helpers every command shares
(:mod:`._args`); one module per group of commands, each holding its commands' parsers
(``add_<name>``) beside the functions that run them (``run_<name>``): :mod:`._solve`
(and :mod:`._batch`), :mod:`._play`, :mod:`._draw`, :mod:`._study`, :mod:`._demo`,
:mod:`._kernel`, :mod:`._explore`, :mod:`._multi`; report formatting (:mod:`._report`) and
output files (:mod:`._files`: checked before the work, written atomically, removed
again when a command fails).

May use: every layer and :class:`ddr_escape.Game`; a command's heavy imports
(matplotlib, the web server) load only when that command runs.
"""

from ._app import main
from ._args import CLIError, game_from_args
from ._parser import build_parser

__all__ = ["CLIError", "build_parser", "game_from_args", "main"]
