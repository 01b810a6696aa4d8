"""The ``ddr-escape`` argument parser: every subcommand, its flags, units and examples.

Building the parser imports nothing heavy; each subcommand's module
(:data:`COMMANDS`) is imported only when that subcommand runs, so that
``ddr-escape value`` does not load matplotlib or scipy.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from typing import Any

from .._version import __version__
from ..model import policy
from ..sim.strategies import EVADER_STRATEGIES, PURSUER_STRATEGIES
from .args import Parser, coordinate, finite, game_parent, number_list, whole_number
from .parser_beyond import add_explore, add_multi
from .report import PROG

__all__ = ["COMMANDS", "build_parser"]

COMMANDS: dict[str, str] = {
    "demo": "demo",
    "value": "solve",
    "simulate": "play",
    "figures": "draw",
    "partition": "draw",
    "sweep": "study",
    "benchmark": "study",
    "kernel": "kernel",
    "explore": "explore",
    "multi": "multi",
}
"""The module of :mod:`ddr_escape.cli` that runs each subcommand (its ``run_<name>``)."""


_GAME_EPILOG = """\
units: lengths in m, speeds in m/s, angles in rad, times in s.
"""

_STRATEGY_HELP = """\
evader strategies (--evader):
  optimal     the paper's optimal feedback: rotate in place, then translate at full speed
  flee        turn in place to face away from the region's centre, then drive forward
  straight    drive along the current heading at full speed (backward if the centre is ahead)
pursuer strategies (--pursuer):
  optimal     the paper's optimal feedback: a straight line at full speed (eq. 13)
  chase       full speed straight at the robot
  stationary  stay put (speed 0)
"""


def _add_animation_options(p: argparse.ArgumentParser) -> None:
    """--fps and --dpi of the animation."""
    p.add_argument("--fps", type=whole_number(1, 100), default=20, metavar="N",
                   help="frames per second of the animation (default 20)")
    p.add_argument("--dpi", type=whole_number(20, 600), default=80, metavar="N",
                   help="resolution of the animation, pixels per inch; the figure is 5 in "
                   "high (default 80)")


def _add_output_dir_options(p: argparse.ArgumentParser, default: str) -> None:
    """--out DIR, --format and --quiet, shared by the subcommands that write figures."""
    p.add_argument(
        "--out",
        default=default,
        metavar="DIR",
        help=f"output directory, created if needed (default ./{default})",
    )
    p.add_argument(
        "--format",
        choices=policy.FIGURE_FORMATS,
        default="png",
        help="figure file format (default png)",
    )
    p.add_argument("--quiet", "-q", action="store_true", help="no progress lines on stderr")


def _sub(
    subparsers: Any,
    name: str,
    help_: str,
    description: str,
    examples: str,
    parents: Sequence[argparse.ArgumentParser] = (),
) -> argparse.ArgumentParser:
    epilog = _GAME_EPILOG + ("\n" + _STRATEGY_HELP if name == "simulate" else "") + (
        "\nexamples:\n" + examples)
    return subparsers.add_parser(
        name,
        help=help_,
        description=description,
        epilog=epilog,
        parents=list(parents),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )


def build_parser() -> argparse.ArgumentParser:
    """The ``ddr-escape`` argument parser with all its subcommands."""
    parser = Parser(
        prog=PROG,
        description=(
            "Exact solution of the pursuit-evasion game of a differential drive robot\n"
            "escaping from a circular detection region (U. Ruiz, arXiv 2501.18899)."
        ),
        epilog=_GAME_EPILOG + "\nexamples:\n  ddr-escape demo\n  ddr-escape value 1.5 0.2 --json\n"
        "\nRun 'ddr-escape SUBCOMMAND --help' for the flags of a subcommand.",
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    subparsers = parser.add_subparsers(
        dest="command", metavar="SUBCOMMAND", required=True, parser_class=Parser
    )
    game = game_parent()

    p = _sub(
        subparsers,
        "demo",
        "solve the paper's Section VII game, print a summary, write figures",
        "Solve the game of the paper's Section VII (V_r = 1 m/s, V_d = 0.6 m/s, b = 1 m,\n"
        "r_d = 2 m), print a summary (ratios, usable part, switch time, the escape time\n"
        "of the Section VII play against the paper's 3.84 s and its phases), and write\n"
        "the paper's figures and an animation of the play into DIR.",
        "  ddr-escape demo\n  ddr-escape demo --out results --no-animation\n",
    )
    _add_output_dir_options(p, "ddr-escape-output")
    p.add_argument("--no-animation", action="store_true", help="do not write the GIF")
    _add_animation_options(p)
    p.set_defaults(command_module=COMMANDS["demo"])

    p = _sub(
        subparsers,
        "value",
        "value, region and optimal controls at a state",
        "The value V (time to escape under optimal play, s), the region of the\n"
        "solution and both players' optimal controls at a reduced state (x, y): the\n"
        "pursuer's position in the robot's frame (robot at the origin heading +y,\n"
        "x to its right), in m. Or give a realistic (world) state with --realistic.\n"
        "Controls: evader wheel speeds u1, u2 (left, right) in m/s; pursuer speed v1\n"
        "in m/s and heading v2 in rad (in the robot's frame, clockwise from its heading).",
        "  ddr-escape value 1.5 0.2\n"
        "  ddr-escape value 0 0 --json --rho-v 0.5\n"
        "  ddr-escape value --realistic 0 0 0.5 1 1.57   # XP YP XE YE THETA\n"
        "  ddr-escape value -1e-3 -0.5\n"
        "  ddr-escape value --input states.csv --output values.csv   # many states\n"
        "  ddr-escape value --input poses.npy --realistic --output values.npz\n",
        parents=[game],
    )
    p.add_argument("x", nargs="?", type=coordinate, metavar="X", help="reduced x, m")
    p.add_argument("y", nargs="?", type=coordinate, metavar="Y", help="reduced y, m")
    p.add_argument(
        "--realistic",
        nargs="*",
        type=coordinate,
        metavar="XP YP XE YE THETA",
        help="realistic state instead: pursuer (XP, YP) m, evader (XE, YE) m, "
        "evader heading THETA rad (counter-clockwise from world x); with --input, no "
        "numbers: the input rows are world poses xp, yp, xe, ye, theta_e",
    )
    p.add_argument("--json", action="store_true", help="print a JSON object")
    p.add_argument(
        "--input",
        metavar="PATH",
        help="many states: a .csv (columns x,y or, with --realistic, xp,yp,xe,ye,theta_e; "
        "header row and '#' comments optional), a .npy array of shape (N, 2) or (N, 5), "
        "or a .npz with one such array (or one array per column)",
    )
    p.add_argument(
        "--output",
        metavar="PATH",
        help="with --input: write value, region and both players' controls per row to "
        "a .csv or .npz (default: CSV on stdout)",
    )
    p.add_argument(
        "--dispersal",
        choices=("upper", "lower"),
        default="upper",
        help="which optimal play on the dispersal surface y = 0 (default upper)",
    )
    p.set_defaults(command_module=COMMANDS["value"])

    p = _sub(
        subparsers,
        "simulate",
        "simulate a play and write its trajectory",
        "Simulate a play from a realistic state (--state) or a reduced state (--reduced,\n"
        "the robot at the origin heading +y); without either, the paper's Section VII\n"
        "initial state. Prints the escape time; writes the trajectory (CSV or JSON, by\n"
        "the suffix of --output), a figure and an animation.",
        "  ddr-escape simulate --reduced 1.5 0 --output play.csv --figure play.png\n"
        "  ddr-escape simulate --state 0 0 0.5 1 1.57 --evader flee --pursuer chase\n"
        "  ddr-escape simulate --reduced 1.5 0.2 --json > play.json\n",
        parents=[game],
    )
    p.add_argument(
        "--state",
        nargs=5,
        type=coordinate,
        metavar=("XP", "YP", "XE", "YE", "THETA"),
        help="realistic initial state: pursuer (XP, YP) m, evader (XE, YE) m, heading THETA rad",
    )
    p.add_argument(
        "--reduced",
        nargs=2,
        type=coordinate,
        metavar=("X", "Y"),
        help="reduced initial state (x, y), m",
    )
    p.add_argument(
        "--evader",
        choices=EVADER_STRATEGIES,
        default="optimal",
        help="evader strategy (default optimal; see the list below)",
    )
    p.add_argument(
        "--pursuer",
        choices=PURSUER_STRATEGIES,
        default="optimal",
        help="pursuer strategy (default optimal; see the list below)",
    )
    p.add_argument(
        "--max-time",
        type=finite,
        metavar="S",
        help="stop after S seconds of play, s (default: well past the optimal escape time)",
    )
    p.add_argument(
        "--control-period",
        type=finite,
        metavar="S",
        help="sample-and-hold period of the controls, s (default continuous)",
    )
    p.add_argument("--output", metavar="PATH",
                   help="write the trajectory: PATH.csv, PATH.json or PATH.npz")
    p.add_argument("--json", action="store_true",
                   help="print the whole result as JSON on stdout (messages go to stderr)")
    p.add_argument("--figure", metavar="PATH", help="write a figure: .png, .svg or .pdf")
    p.add_argument("--gif", metavar="PATH", help="write an animation: .gif (or .mp4, needs ffmpeg)")
    _add_animation_options(p)
    p.set_defaults(command_module=COMMANDS["simulate"])

    p = _sub(
        subparsers,
        "figures",
        "write the paper's figures 1-6",
        "Write the paper's figures 1-6 (Section VII game) into DIR.",
        "  ddr-escape figures --out figs --format pdf\n",
    )
    _add_output_dir_options(p, "ddr-escape-output")
    p.set_defaults(command_module=COMMANDS["figures"])

    p = _sub(
        subparsers,
        "partition",
        "draw the regions of the reduced space",
        "Draw the partition of the reduced space (x, y in m) into the primary (blue)\n"
        "and rotation (golden) regions, with the transition (red) and dispersal (green)\n"
        "surfaces and optionally contours of the value (s) and the players' controls.",
        "  ddr-escape partition --out partition.png --contours 10 --arrows --rho-v 0.3\n"
        "  ddr-escape partition --out p.svg --arrows pursuer --rho-l 4\n",
        parents=[game],
    )
    p.add_argument(
        "--out",
        default="partition.png",
        metavar="PATH",
        help="output file: .png, .svg or .pdf (default partition.png)",
    )
    p.add_argument(
        "--contours",
        type=whole_number(0, 1000),
        nargs="?",
        const=10,
        default=0,
        metavar="N",
        help="number of value contours (time to escape, s); 10 when the flag is given "
        "alone, 0 for none",
    )
    p.add_argument(
        "--arrows",
        nargs="?",
        const="velocity",
        choices=("velocity", "pursuer"),
        help="arrows on a grid: 'velocity' (the default when the flag is given) is the\n"
        "reduced-space velocity under optimal play; 'pursuer' its optimal heading",
    )
    p.set_defaults(command_module=COMMANDS["partition"])

    p = _sub(
        subparsers,
        "sweep",
        "characterize the solution over (rho_v, rho_l)",
        "Solve the game for every pair of ratios rho_v = V_d/V_r (in [0, 1)) and\n"
        "rho_l = r_d/b (> 1), with V_r = 1 m/s and b = 1 m (so times are in units of\n"
        "b/V_r, s), and write a CSV table (sweep.csv) and heatmaps into DIR.\n"
        "A LIST is A,B,C or START:STOP:COUNT (COUNT evenly spaced values).",
        "  ddr-escape sweep --rho-v 0:0.9:10 --rho-l 1.5,2,4 --out sweep\n",
    )
    p.add_argument(
        "--rho-v",
        dest="rho_v_values",
        type=number_list,
        default=[0.2, 0.4, 0.6, 0.8],
        metavar="LIST",
        help="values of rho_v, dimensionless (default 0.2,0.4,0.6,0.8)",
    )
    p.add_argument(
        "--rho-l",
        dest="rho_l_values",
        type=number_list,
        default=[1.5, 2.0, 4.0],
        metavar="LIST",
        help="values of rho_l, dimensionless (default 1.5,2,4)",
    )
    p.add_argument(
        "--n-states",
        type=whole_number(2, policy.MAX_STATES),
        default=20_000,
        metavar="N",
        help="sample states of the disk per game for the mean/max columns "
        "(default 20000; about 0.03 s per game)",
    )
    p.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="run on a Dask cluster: its scheduler's address, e.g. tcp://127.0.0.1:8786, "
        "or 'local' for a cluster on this machine (needs dask.distributed)",
    )
    _add_output_dir_options(p, "ddr-escape-sweep")
    p.set_defaults(command_module=COMMANDS["sweep"])

    p = _sub(
        subparsers,
        "benchmark",
        "time the solver and print a table",
        "Time the value on many random states of the disk (s, and ns per state) and\n"
        "the feedback latency for one state (microseconds), and print a table.",
        "  ddr-escape benchmark --n-states 100000 --repeats 1\n",
        parents=[game],
    )
    p.add_argument(
        "--n-states",
        type=whole_number(100, policy.MAX_STATES),
        metavar="N",
        help="random states for the vectorised value, >= 100 (default 1000000)",
    )
    p.add_argument(
        "--latency-calls",
        type=whole_number(1, 1_000_000),
        metavar="N",
        help="calls averaged for each single-state latency (default 2000)",
    )
    p.add_argument(
        "--repeats",
        type=whole_number(1, 100),
        metavar="N",
        help="best of N runs (default 3)",
    )
    p.set_defaults(command_module=COMMANDS["benchmark"])

    p = _sub(
        subparsers,
        "kernel",
        "say which value kernel runs; build the compiled one",
        "Say which kernel computes the value: numpy, or the compiled one of the fast\n"
        "extra (numba), as DDR_ESCAPE_KERNEL=auto|numpy|compiled chooses. With --build,\n"
        "build the compiled kernel now and fill numba's cache, so that later processes\n"
        "load it instead of compiling it.",
        "  ddr-escape kernel\n  ddr-escape kernel --build\n",
    )
    p.add_argument("--build", action="store_true",
                   help="build the compiled kernel (needs the fast extra)")
    p.set_defaults(command_module=COMMANDS["kernel"])

    add_explore(subparsers, _sub).set_defaults(command_module=COMMANDS["explore"])
    add_multi(subparsers, _sub).set_defaults(command_module=COMMANDS["multi"])
    return parser
