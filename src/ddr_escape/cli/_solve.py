"""``ddr-escape value``: the value, the region and both players' controls at one state.

With ``--input`` it solves a whole file of states instead (:mod:`ddr_escape.cli._batch`).
:func:`add_value` adds the subcommand's parser; :func:`run_value` runs it.
"""

from __future__ import annotations

import argparse
import json
from typing import Any

import numpy as np

from ..model._frames import realistic_to_reduced
from ..solution._feedback import feedback, realistic_feedback
from ..solution._value import Region, solve
from ._args import CLIError, add_subcommand, coordinate, game_from_args, game_parent
from ._batch import run_batch
from ._report import escaped_text, fmt, json_number, key_value_table

__all__ = ["add_value", "run_value"]


def add_value(subparsers: Any) -> argparse.ArgumentParser:
    """Add ``ddr-escape value`` to ``subparsers`` and return its parser."""
    p = add_subcommand(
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
        parents=[game_parent()],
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
    return p


def _state(args: argparse.Namespace, game: Any) -> tuple[float, float, Any]:
    """The reduced state (m) of the command line, and the world feedback if given poses."""
    if args.realistic is not None:
        if args.x is not None or args.y is not None:
            raise CLIError("give either X Y (a reduced state) or --realistic, not both")
        if len(args.realistic) != 5:
            raise CLIError("--realistic takes 5 numbers, XP YP XE YE THETA (m, m, m, m, rad), "
                           f"got {len(args.realistic)}; or use it with --input")
        xp, yp, xe, ye, theta = args.realistic
        x, y = (float(v) for v in realistic_to_reduced(xp, yp, xe, ye, theta))
        world = realistic_feedback(game, xp, yp, xe, ye, theta, dispersal=args.dispersal)
        return x, y, world
    if args.x is None:
        raise CLIError("X and Y are required (the reduced state, m), or use --realistic")
    if args.y is None:
        raise CLIError("argument Y is required (the reduced y, m)")
    return args.x, args.y, None


def run_value(args: argparse.Namespace) -> int:
    """Print V, the region and the optimal controls (text or ``--json``); or a batch."""
    if args.input is not None:
        return run_batch(args)
    if args.output is not None:
        raise CLIError("--output needs --input (the file of states to solve)")
    game = game_from_args(args)
    x, y, world = _state(args, game)
    sol = solve(game, x, y, dispersal=args.dispersal)
    u1, u2, v1, v2 = (float(np.asarray(c)) for c in feedback(game, x, y, dispersal=args.dispersal))
    region = Region(int(np.asarray(sol.region))).name.lower()
    value = float(np.asarray(sol.value))
    extras = {
        name: float(np.asarray(getattr(sol, name)))
        for name in ("terminal_angle", "rotation_time", "translation_time", "rotation_rate")
    }
    if args.json:
        out: dict[str, Any] = {
            "x": x,
            "y": y,
            "value": json_number(value),
            "region": region,
            "evader_control": [json_number(u1), json_number(u2)],
            "pursuer_control": [json_number(v1), json_number(v2)],
        }
        out.update({k: json_number(v) for k, v in extras.items()})
        if world is not None:
            out["realistic_state"] = list(args.realistic)
            out["pursuer_heading_world"] = json_number(world[3])
        out["game"] = game.as_dict()
        out["units"] = {
            "x": "m", "y": "m", "value": "s", "evader_control": "m/s (u1 left, u2 right wheel)",
            "pursuer_control": "m/s, rad (speed; heading in the robot's frame, clockwise)",
            "terminal_angle": "rad", "rotation_time": "s", "translation_time": "s",
            "rotation_rate": "rad/s", "game": "m/s, m/s, m, m",
        }
        out["escaped"] = region == "escaped"
        if out["escaped"]:
            out["note"] = f"the game is already over: {escaped_text(game, x, y)}"
        print(json.dumps(out, indent=2))
        return 0
    rows = []
    if world is not None:
        xp, yp, xe, ye, theta = args.realistic
        rows.append(
            (
                "realistic state",
                f"pursuer ({fmt(xp)}, {fmt(yp)}) m, evader "
                f"({fmt(xe)}, {fmt(ye)}) m heading {fmt(theta)} rad",
            )
        )
    rows += [
        ("reduced state (x, y)", f"({fmt(x)}, {fmt(y)}) m"),
        ("value (time to escape)", f"{fmt(value)} s"),
        ("region", region),
        ("terminal angle s", f"{fmt(extras['terminal_angle'])} rad"),
        ("rotation time", f"{fmt(extras['rotation_time'])} s"),
        ("translation time", f"{fmt(extras['translation_time'])} s"),
        ("evader control (u1, u2)", f"({fmt(u1)}, {fmt(u2)}) m/s (left, right wheel)"),
        (
            "pursuer control (v1, v2)",
            f"({fmt(v1)} m/s, {fmt(v2)} rad) (speed, heading in the robot's frame)",
        ),
    ]
    if world is not None:
        rows.append(("pursuer heading (world)", f"{fmt(world[3])} rad"))
    if region == "escaped":
        rows.append(("note", f"the game is already over: {escaped_text(game, x, y)}"))
    print(key_value_table(rows, indent=""))
    return 0
