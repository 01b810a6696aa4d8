"""The parsers of the subcommands beyond the paper: ``explore`` and ``multi``.

Kept apart from :mod:`.parser` so that each module stays short; like it, they import
nothing heavy (each command's module loads only when it runs).
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
from typing import Any

from .args import coordinate, finite, whole_number

__all__ = ["add_explore", "add_multi"]


def add_explore(
    subparsers: Any, sub: Callable[..., argparse.ArgumentParser]
) -> argparse.ArgumentParser:
    """``ddr-escape explore``: the interactive explorer in the browser."""
    p = sub(
        subparsers,
        "explore",
        "an interactive explorer in the browser",
        "Start a local web server with an interactive page: the partition of the reduced\n"
        "space, the value as a heat map, a state picked by clicking, its optimal play\n"
        "animated in reduced and realistic space, and plays of other strategies. Every\n"
        "number is the library's; the page loads nothing from outside the server. The\n"
        "address is printed; the page's URL holds the state and the parameters, so a link\n"
        "reproduces a view. Stop with Ctrl-C.",
        "  ddr-escape explore\n  ddr-escape explore --port 8080 --no-browser\n",
    )
    p.add_argument(
        "--host",
        default="127.0.0.1",
        help="address to bind (default 127.0.0.1: this machine only)",
    )
    p.add_argument(
        "--port",
        type=whole_number(0, 65535),
        default=8050,
        help="TCP port (default 8050; 0 picks a free one)",
    )
    p.add_argument("--no-browser", action="store_true", help="do not open a web browser")
    return p



def add_multi(
    subparsers: Any, sub: Callable[..., argparse.ArgumentParser]
) -> argparse.ArgumentParser:
    """``ddr-escape multi {bounds,play}``: several cooperating regions (docs/multi.md)."""
    p = sub(
        subparsers,
        "multi",
        "several detection regions: certified bounds and plays",
        "Beyond the paper: one robot and N regions (--region SPEED RADIUS, once per\n"
        "region), centres given in the robot's frame (--centre X Y, once per region,\n"
        "robot at the origin heading +y). 'bounds' prints the certified lower and upper\n"
        "bounds on the time to escape and the upper bound's plan (turn in place by\n"
        "ALPHA rad clockwise, then drive forward or backward at full speed); 'play'\n"
        "simulates a play and prints the escape time.",
        "  ddr-escape multi bounds --region 0.6 2 --region 0.4 2.5 --centre 0.5 1 "
        "--centre -1 0.2\n"
        "  ddr-escape multi play --region 0.6 2 --region 0.4 2.5 --centre 0.5 1 "
        "--centre -1 0.2 \\\n      --pursuers guard --evader plan --output play.csv\n",
    )
    p.add_argument("action", choices=("bounds", "play"), help="what to compute")
    p.add_argument("--evader-speed", type=finite, default=1.0, metavar="M_PER_S",
                   help="V_r, the robot's largest wheel speed, m/s (default 1)")
    p.add_argument("--half-axle", type=finite, default=1.0, metavar="M",
                   help="b, the robot's half-axle, m (default 1)")
    p.add_argument("--region", nargs=2, type=finite, action="append", metavar=("SPEED", "RADIUS"),
                   help="a region: largest speed V_i (m/s, < evader speed) and radius r_i "
                   "(m, > half-axle); repeat for each region")
    p.add_argument("--centre", nargs=2, type=coordinate, action="append", metavar=("X", "Y"),
                   help="a region's centre in the robot's frame, m; one per --region, in order")
    p.add_argument("--evader", default="plan", metavar="NAME",
                   help="play: the robot's strategy, plan, straight or hji (default plan)")
    p.add_argument("--pursuers", default="independent", metavar="NAME[,NAME...]",
                   help="play: independent, guard, chase, stationary, hji, or one name per "
                   "region separated by commas (default independent)")
    p.add_argument("--control-period", type=finite, default=0.05, metavar="S",
                   help="play: sample-and-hold period, s (default 0.05)")
    p.add_argument("--max-time", type=finite, metavar="S",
                   help="play: horizon, s (default 3 x the upper bound + 10 b / V_r)")
    p.add_argument("--output", metavar="FILE", help="play: write the trajectory as CSV")
    p.add_argument("--hji", metavar="NPZ",
                   help="play: a stored two-region HJI solution (benchmarks/bench_multi_hji.py "
                   "--out); enables --evader hji and --pursuers hji")
    p.add_argument("--json", action="store_true", help="print a JSON object")
    return p
