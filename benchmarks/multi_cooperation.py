"""Cooperation from the numerical value: region strategies against independent play.

Usage::

    .venv/bin/python benchmarks/multi_cooperation.py [--grid 65 | --value FILE.npz] \
        [--count 8] [--seeds 0 1 2] [--period 0.05]

Game (0.5, 2), (0.3, 2.5), V_r = b = 1. The regions' strategies: ``independent`` (each its
single-region optimum), ``gradient`` (both along the gradient of the numerical value,
:class:`ddr_escape.multi._strategies.HJIGradientPursuers`), ``scheme`` (the scheme's one-step
max-min, :class:`ddr_escape.multi._cooperation.SchemePolicyPursuers`) and ``leader`` (the
leader plays its optimum, the other region the max-min,
:class:`ddr_escape.multi._cooperation.LeaderPolicyPursuers`), all on the same
:class:`ddr_escape.multi._numerical.NumericalValue`. The robots: the replanned ``plan``,
``straight``, and ``greedy`` (HJIGreedyEvader on the same numerical value). For every seed,
random starts (``multi._study.random_starts``) split into the first ``count`` where the bounds
differ by more than 0.05 s and the first ``count`` where they agree. The gain is the escape
time against a strategy minus against ``independent``, start by start, same robot; "± se" is
the standard error of the mean gain over the starts.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from ddr_escape.analysis._tables import format_table
from ddr_escape.multi import MultiGame, play
from ddr_escape.multi._cooperation import LeaderPolicyPursuers, SchemePolicyPursuers
from ddr_escape.multi._numerical import load_numerical, numerical_value
from ddr_escape.multi._strategies import HJIGradientPursuers, HJIGreedyEvader
from ddr_escape.multi._study import random_starts

GAME = MultiGame(1.0, 1.0, [(0.5, 2.0), (0.3, 2.5)])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--grid", type=int, default=None)
    parser.add_argument("--value", type=Path, help="a saved NumericalValue of the game")
    parser.add_argument("--count", type=int, default=8)
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    parser.add_argument("--period", type=float, default=0.05)
    args = parser.parse_args()
    t0, w0 = time.process_time(), time.perf_counter()
    nv = load_numerical(GAME, args.value) if args.value else numerical_value(GAME, args.grid)
    starts: dict[str, list] = {"gap > 0.05 s": [], "bounds agree": []}
    for seed in args.seeds:
        pool = random_starts(GAME, 40 * args.count, seed)
        lower, upper = GAME.bounds(pool)
        for group, sel in (("gap > 0.05 s", upper - lower > 0.05),
                           ("bounds agree", upper - lower <= 1e-12)):
            for j in np.nonzero(sel)[0][: args.count]:
                starts[group].append((seed, pool[j], float(lower[j]), float(upper[j])))
    robots = {
        "plan": lambda: "plan",
        "straight": lambda: "straight",
        "greedy": lambda: HJIGreedyEvader(GAME, nv),
    }
    regions = {
        "independent": lambda: "independent",
        "gradient": lambda: HJIGradientPursuers(GAME, nv),
        "scheme": lambda: SchemePolicyPursuers(GAME, nv),
        "leader": lambda: LeaderPolicyPursuers(GAME, nv),
    }
    rows = []
    for group, items in starts.items():
        lo = np.mean([s[2] for s in items])
        up = np.mean([s[3] for s in items])
        for rname, robot in robots.items():
            times = {k: [] for k in regions}
            for _seed, c, _lo, up_j in items:
                for k, reg in regions.items():
                    r = play(GAME, c, evader=robot(), pursuers=reg(),
                             control_period=args.period, max_time=up_j + 10.0)
                    times[k].append(r.escape_time)
            ind = np.array(times["independent"])
            for k in regions:
                if k == "independent":
                    continue
                t = np.array(times[k])
                gain = t - ind
                se = np.nanstd(gain, ddof=1) / np.sqrt(np.sum(np.isfinite(gain)))
                rows.append({
                    "starts": group, "robot": rname, "regions": k, "n": len(items),
                    "independent (s)": f"{np.nanmean(ind):.3f}",
                    "cooperative (s)": f"{np.nanmean(t):.3f}",
                    "gain ± se (s)": f"{np.nanmean(gain):.3f} ± {se:.3f}",
                    "gain min / max (s)": f"{np.nanmin(gain):.3f} / {np.nanmax(gain):.3f}",
                    "gain > 0.05 / < -0.05": f"{int(np.sum(gain > 0.05))} / "
                                             f"{int(np.sum(gain < -0.05))}",
                    "lower / upper (s)": f"{lo:.3f} / {up:.3f}",
                })
    print(format_table(rows, markdown=True))
    print(f"\ngrid {nv.axis.size}^4 (Δt = {nv.metadata.get('step_cells', 1)} h), seeds "
          f"{' '.join(map(str, args.seeds))}, {args.count} starts per group and seed, period "
          f"{args.period} s; {time.process_time() - t0:.0f} CPU s, "
          f"{time.perf_counter() - w0:.0f} s wall")


if __name__ == "__main__":
    main()
