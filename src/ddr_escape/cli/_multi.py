"""``ddr-escape multi {bounds,play}``: several cooperating regions (docs/multi.md).

:func:`add_multi` adds the subcommand's parser; :func:`run_multi` runs it. Every check
(the regions, the centres, the strategies, the number of control periods, the output
file) is done before any long computation, and a mistake is one line naming the flag
(exit status 2).
"""

from __future__ import annotations

import argparse
import csv
import json
import re
from typing import Any

import numpy as np

from ..model import _policy as policy
from ..model._atomic import atomic_write
from ..multi import EVADERS, PURSUERS, MultiGame, play
from ..multi._hji import HJIValue, load_solution
from ..multi._strategies import HJIGradientPursuers, HJIGreedyEvader
from ._args import CLIError, add_subcommand, coordinate, finite
from ._files import prepare_file
from ._report import fmt, json_number, key_value_table

__all__ = ["add_multi", "run_multi"]

_SINGLE = ("independent", "chase", "stationary")


def add_multi(subparsers: Any) -> argparse.ArgumentParser:
    """Add ``ddr-escape multi {bounds,play}`` (several cooperating regions, docs/multi.md) to
    ``subparsers`` and return its parser."""
    p = add_subcommand(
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


def _flagged(message: str) -> str:
    """The library's message with ``regions[i]`` named as the command line's flag."""
    message = re.sub(
        r"regions\[(\d+)\]\.(speed|radius)",
        lambda m: f"--region #{int(m.group(1)) + 1} {m.group(2).upper()}",
        message,
    )
    for name, flag in (("evader_speed", "--evader-speed"), ("half_axle", "--half-axle")):
        if message.startswith(name):
            return f"{flag}: {message}"
    return message


def game_and_centres(args: argparse.Namespace) -> tuple[MultiGame, np.ndarray]:
    """The game and the reduced centres (N, 2) of the flags, or CLIError."""
    if not args.region:
        raise CLIError("--region: give at least one region (--region SPEED RADIUS)")
    try:
        game = MultiGame(args.evader_speed, args.half_axle, [tuple(r) for r in args.region])
    except ValueError as exc:
        raise CLIError(_flagged(str(exc))) from None
    centres = args.centre or []
    if len(centres) != game.n_regions:
        raise CLIError(
            f"--centre: give one centre per region ({game.n_regions} --region), got "
            f"{len(centres)}"
        )
    return game, np.array(centres, dtype=float)


def _hji(game: MultiGame, args: argparse.Namespace) -> HJIValue | None:
    """The stored HJI solution of --hji, checked against the game, or None."""
    wants = args.evader == "hji" or args.pursuers == "hji"
    if args.hji is None:
        if wants:
            raise CLIError("--hji: give a stored two-region HJI solution (.npz) for 'hji'")
        return None
    try:
        sol = load_solution(args.hji)
    except (OSError, ValueError, KeyError) as exc:
        raise CLIError(f"--hji: cannot read '{args.hji}': {exc}") from None
    if sol["metadata"].get("game") != game.as_dict():
        raise CLIError(f"--hji: '{args.hji}' was solved for another game: "
                       f"{sol['metadata'].get('game')}")
    return HJIValue(sol)


def _pursuers(args: argparse.Namespace, n: int) -> object:
    names = [s.strip() for s in args.pursuers.split(",")]
    if len(names) == 1:
        if names[0] == "hji":
            return names[0]
        if names[0] not in PURSUERS:
            raise CLIError(f"--pursuers: one of {', '.join(PURSUERS)}, got {names[0]!r}")
        return names[0]
    if len(names) != n:
        raise CLIError(f"--pursuers: one name per region ({n}), got {len(names)}")
    for name in names:
        if name not in _SINGLE:
            raise CLIError(
                f"--pursuers: per-region names are {', '.join(_SINGLE)}, got {name!r}"
            )
    return names


def _bounds(game: MultiGame, centres: np.ndarray, as_json: bool) -> None:
    lower, upper = game.bounds(centres)
    plan = game.plan(centres)
    singles = game.single_values(centres)
    direction = {1: "forward", -1: "backward", 0: "none (already outside)"}[int(plan.direction)]
    if as_json:
        print(json.dumps({
            "game": game.as_dict(),
            "centres": centres.tolist(),
            "lower_bound": json_number(lower),
            "upper_bound": json_number(upper),
            "single_region_values": [json_number(v) for v in singles],
            "plan": {"turn": json_number(plan.turn), "direction": int(plan.direction),
                     "rotation_time": json_number(plan.rotation_time)},
            "exact": bool(plan.exact),
        }))
        return
    rows = [
        ("lower bound", f"{fmt(lower)} s  (max_i V_i(p_i))"),
        ("upper bound", f"{fmt(upper)} s  (open-loop plan)"),
    ]
    rows += [(f"V_{i + 1}(p_{i + 1})", f"{fmt(v)} s") for i, v in enumerate(singles)]
    rows += [
        ("plan: turn", f"{fmt(plan.turn)} rad clockwise ({fmt(plan.rotation_time)} s)"),
        ("plan: then drive", direction),
        ("exact value", "yes (both bounds agree)" if bool(plan.exact) else "not certified"),
    ]
    print(key_value_table(rows, indent=""))


def _play(game: MultiGame, centres: np.ndarray, args: argparse.Namespace) -> None:
    if args.evader not in (*EVADERS, "hji"):
        raise CLIError(f"--evader: one of {', '.join(EVADERS)}, hji, got {args.evader!r}")
    pursuers = _pursuers(args, game.n_regions)
    hji = _hji(game, args)
    evader: object = args.evader
    if args.evader == "hji":
        evader = HJIGreedyEvader(game, hji)
    if pursuers == "hji":
        pursuers = HJIGradientPursuers(game, hji)
    if args.control_period <= 0:
        raise CLIError(f"--control-period must be > 0, got {args.control_period!r}")
    if args.max_time is not None and args.max_time <= 0:
        raise CLIError(f"--max-time must be > 0, got {args.max_time!r}")
    out = prepare_file(args.output, "--output", (".csv",)) if args.output else None
    max_time = args.max_time
    if max_time is None:
        upper = float(game.upper_bound(centres))
        max_time = 3.0 * upper + 10.0 * game.half_axle / game.evader_speed
    count = max_time / args.control_period
    if count > policy.MAX_CONTROL_PERIODS:
        raise CLIError(
            f"--control-period: at most {policy.MAX_CONTROL_PERIODS} control periods per play, "
            f"got {max_time:.6g} s / {args.control_period:.6g} s = {count:.3g}"
        )
    result = play(game, centres, evader=evader, pursuers=pursuers,
                  control_period=args.control_period, max_time=max_time)
    lower, upper = game.bounds(centres)
    if out is not None:
        with atomic_write(out, "w", newline="") as fh:
            writer = csv.writer(fh)
            head = ["t", "x_e", "y_e", "theta_e"]
            for i in range(game.n_regions):
                head += [f"x_{i + 1}", f"y_{i + 1}"]
            writer.writerow(head)
            for t, r, c in zip(result.times, result.robot, result.centres, strict=True):
                writer.writerow([repr(float(v)) for v in (t, *r, *c.ravel())])
    if args.json:
        print(json.dumps({
            "game": game.as_dict(), "centres": centres.tolist(),
            "evader": result.evader, "pursuers": result.pursuers,
            "escape_time": json_number(result.escape_time),
            "lower_bound": json_number(lower), "upper_bound": json_number(upper),
        }))
        return
    escape = f"{fmt(result.escape_time)} s" if result.escaped else f"not by {fmt(max_time)} s"
    rows = [
        ("evader", result.evader),
        ("regions", result.pursuers),
        ("escape time", escape),
        ("bounds", f"[{fmt(lower)}, {fmt(upper)}] s"),
    ]
    if out is not None:
        rows.append(("trajectory", str(out)))
    print(key_value_table(rows, indent=""))


def run_multi(args: argparse.Namespace) -> int:
    """Run ``ddr-escape multi``."""
    game, centres = game_and_centres(args)
    if args.action == "bounds":
        _bounds(game, centres, args.json)
    else:
        _play(game, centres, args)
    return 0
