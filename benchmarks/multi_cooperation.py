"""Cooperation from the numerical value: regions along its gradient against independent play.

Usage::

    .venv/bin/python benchmarks/multi_cooperation.py [--grid 33 | --value FILE.npz] \
        [--count 8] [--seed 0] [--period 0.05]

Game (0.5, 2), (0.3, 2.5), V_r = b = 1. The regions' strategies: ``independent`` (each its
single-region optimum) and ``numerical`` (both along the gradient of the numerical value,
:class:`ddr_escape.multi.strategies.HJIGradientPursuers` on a
:class:`ddr_escape.multi.numerical.NumericalValue`). The robots: the replanned ``plan``,
``straight``, and ``greedy`` (HJIGreedyEvader on the same numerical value). Seeded random
starts (``multi.study.random_starts``), split into those where the bounds differ by more
than 0.05 s and those where they agree. The gain is the escape time against ``numerical``
minus against ``independent``, start by start, same robot.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from ddr_escape.analysis.tables import format_table
from ddr_escape.multi import MultiGame, play
from ddr_escape.multi.numerical import load_numerical, numerical_value
from ddr_escape.multi.strategies import HJIGradientPursuers, HJIGreedyEvader
from ddr_escape.multi.study import random_starts

GAME = MultiGame(1.0, 1.0, [(0.5, 2.0), (0.3, 2.5)])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--grid", type=int, default=33)
    parser.add_argument("--value", type=Path, help="a saved NumericalValue of the game")
    parser.add_argument("--count", type=int, default=8)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--period", type=float, default=0.05)
    args = parser.parse_args()
    t0 = time.process_time()
    nv = load_numerical(GAME, args.value) if args.value else numerical_value(GAME, args.grid)
    pool = random_starts(GAME, 40 * args.count, args.seed)
    lower, upper = GAME.bounds(pool)
    groups = {
        "gap > 0.05 s": np.nonzero(upper - lower > 0.05)[0][: args.count],
        "bounds agree": np.nonzero(upper - lower <= 1e-12)[0][: args.count],
    }
    robots = {
        "plan": lambda: "plan",
        "straight": lambda: "straight",
        "greedy": lambda: HJIGreedyEvader(GAME, nv),
    }
    regions = {"independent": lambda: "independent",
               "numerical": lambda: HJIGradientPursuers(GAME, nv)}
    rows = []
    for group, idx in groups.items():
        for rname, robot in robots.items():
            times = {k: [] for k in regions}
            for j in idx:
                c, up = pool[j], float(upper[j])
                for k, reg in regions.items():
                    r = play(GAME, c, evader=robot(), pursuers=reg(),
                             control_period=args.period, max_time=up + 10.0)
                    times[k].append(r.escape_time)
            ind, num = np.array(times["independent"]), np.array(times["numerical"])
            gain = num - ind
            rows.append({
                "starts": group, "robot": rname, "n": len(idx),
                "independent (s)": f"{np.nanmean(ind):.3f}",
                "numerical (s)": f"{np.nanmean(num):.3f}",
                "gain mean (s)": f"{np.nanmean(gain):.3f}",
                "gain min / max (s)": f"{np.nanmin(gain):.3f} / {np.nanmax(gain):.3f}",
                "starts with gain > 0.05 s": int(np.sum(gain > 0.05)),
                "lower / upper (s)": f"{lower[idx].mean():.3f} / {upper[idx].mean():.3f}",
            })
    print(format_table(rows, markdown=True))
    print(f"\ngrid {nv.axis.size}^4, seed {args.seed}, period {args.period} s; "
          f"{time.process_time() - t0:.0f} CPU s")


if __name__ == "__main__":
    main()
