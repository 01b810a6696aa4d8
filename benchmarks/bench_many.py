"""Benchmark of batch plays: ``simulate_many`` against a loop over ``simulate``, games per second.

For each row, the same random starts (reduced states uniform in the disk, any heading)
are played by the old path, a Python loop of ``simulate(game, state, ..., samples=2)``
(the fewest output samples, its fastest setting), and by the new path,
``simulate_many(game, states, ...)``. The old path plays the first ``--old`` states;
the new path plays those same states, and then the whole batch of ``--states``. Times
are CPU times of this process (``time.process_time``) on one thread: ``simulate_many``
solves at most ``ddr_escape.sim._many.CHUNK`` states per call, below the size at which
the value spreads over threads. The new path is the best of ``--repeat`` runs; the old
path runs once. The last column is the largest difference of the escape times of the
two paths over the shared states (s).

With ``--accuracy N`` it prints instead, for each parameter set of the tests, the largest
|escape time - V(x_0)| of the exact mode over N random starts (evaders anywhere, any
heading) in three bands of the start's distance r from the centre.

Usage::

    python benchmarks/bench_many.py [--states 20000] [--old 200] [--period 0.05] [--repeat 3]
    python benchmarks/bench_many.py --accuracy 100000
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

from ddr_escape import Game, simulate, simulate_many
from ddr_escape.model._frames import realistic_to_reduced, reduced_to_realistic

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from parameter_sets import GAMES  # noqa: E402  (the parameter sets of the tests)

ROWS = [
    # label, game, evader, pursuer, sampled
    ("paper, optimal vs optimal, exact", Game.paper(), "optimal", "optimal", False),
    ("ρ_v = 0.95, optimal vs optimal, exact", Game(1.0, 0.95, 1.0, 3.0), "optimal", "optimal",
     False),
    ("ρ_l = 100, optimal vs optimal, exact", Game(1.0, 0.6, 0.02, 2.0), "optimal", "optimal",
     False),
    ("paper, optimal vs optimal, sampled", Game.paper(), "optimal", "optimal", True),
    ("paper, optimal vs chase, sampled", Game.paper(), "optimal", "chase", True),
    ("paper, straight vs chase, sampled", Game.paper(), "straight", "chase", True),
]


def starts(game: Game, n: int, seed: int) -> np.ndarray:
    """n realistic starts: reduced states uniform in the disk, evader at the origin."""
    rng = np.random.default_rng(seed)
    r = game.detection_radius * np.sqrt(rng.random(n))
    a = rng.uniform(0, 2 * np.pi, n)
    th = rng.uniform(-np.pi, np.pi, n)
    xp, yp = reduced_to_realistic(r * np.sin(a), r * np.cos(a), 0.0, 0.0, th)
    return np.column_stack([xp, yp, np.zeros(n), np.zeros(n), th])


def cpu(fn, *args, **kwargs) -> tuple[float, object]:
    """(CPU seconds of ``fn(*args, **kwargs)``, its result)."""
    t0 = time.process_time()
    out = fn(*args, **kwargs)
    return time.process_time() - t0, out


def loop(game, states, ev, pu, period):
    """The old path: one ``simulate`` per state."""
    return [simulate(game, s, ev, pu, control_period=period, samples=2) for s in states]


def accuracy(n: int, seed: int) -> None:
    """The table of max |escape time - V| of the exact mode, by band of r / r_d."""
    rng = np.random.default_rng(seed)
    bands = ((0.0, 0.99), (0.99, 1 - 1e-6), (1 - 1e-6, 1.0))
    print(f"max |escape time - V(x_0)| (s) of simulate_many (exact) over {n} starts per band\n")
    print("| game | " + " | ".join(f"r/r_d in [{lo:g}, {hi:.7g})" for lo, hi in bands) + " |")
    print("|---|" + "---|" * len(bands))
    for name, game in GAMES.items():
        cells = []
        for lo, hi in bands:
            r = game.detection_radius * rng.uniform(lo, hi, n)
            a = rng.uniform(0, 2 * np.pi, n)
            th = rng.uniform(-7, 7, n)
            xe, ye = rng.uniform(-10, 10, (2, n))
            xp, yp = reduced_to_realistic(r * np.sin(a), r * np.cos(a), xe, ye, th)
            states = np.column_stack([xp, yp, xe, ye, th])
            plays = simulate_many(game, states)
            v = game.value(*realistic_to_reduced(*states.T))
            cells.append(f"{np.max(np.abs(plays.escape_time - v)):.1e}")
        print(f"| {name} | " + " | ".join(cells) + " |", flush=True)


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--states", type=int, default=20000, help="batch size of the new path")
    p.add_argument("--old", type=int, default=200, help="states played by the old loop")
    p.add_argument("--period", type=float, default=0.05, help="control period T, s")
    p.add_argument("--repeat", type=int, default=3, help="best of this many runs (new path)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--accuracy", type=int, default=0, metavar="N",
                   help="print the accuracy table over N starts per band instead")
    args = p.parse_args(argv)
    if args.accuracy:
        accuracy(args.accuracy, args.seed)
        return

    print(f"{args.old} states for the loop of simulate, {args.states} for the batch; "
          f"T = {args.period} s in the sampled rows; CPU time, one thread\n")
    print("| play | loop of simulate, games/s | simulate_many, same states, games/s "
          "| ratio | simulate_many, whole batch, games/s | ratio | max abs diff (s) |")
    print("|---|---|---|---|---|---|---|")
    for label, game, ev, pu, sampled in ROWS:
        period = args.period if sampled else None
        batch = starts(game, args.states, args.seed)
        few = batch[:args.old]
        t_old, old = cpu(loop, game, few, ev, pu, period)
        t_same = min(cpu(simulate_many, game, few, ev, pu, control_period=period)[0]
                     for _ in range(args.repeat))
        runs = [cpu(simulate_many, game, batch, ev, pu, control_period=period)
                for _ in range(args.repeat)]
        t_all = min(t for t, _ in runs)
        plays = runs[0][1]
        ref = np.array([np.nan if r.escape_time is None else r.escape_time for r in old])
        diff = float(np.nanmax(np.abs(plays.escape_time[:args.old] - ref)))
        rate_old = args.old / t_old
        rate_same = args.old / t_same
        rate_all = args.states / t_all
        print(f"| {label} | {rate_old:,.0f} | {rate_same:,.0f} | {rate_same / rate_old:,.0f}× "
              f"| {rate_all:,.0f} | {rate_all / rate_old:,.0f}× | {diff:.1e} |", flush=True)


if __name__ == "__main__":
    main()
