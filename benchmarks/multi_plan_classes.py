"""Can a larger robot plan class narrow the certified gap? (docs/multi.md, "Narrowing the gap").

Two certified robot strategies beyond the one-turn plans of the upper bound, on the
seeded starts of the gap table (``study.random_starts``, seed 0):

1. **Two-turn open-loop plans** (:mod:`ddr_escape.multi._plans`): per start, 4,000 random
   plans, then 40 rounds of 400 local perturbations of the best (shrinking steps). Printed:
   the mean gap / lower bound with the one-turn bound and with the best of both, the share of
   starts where a two-turn plan was better by more than 1e-9 s, and how close the search got
   to the one-turn optimum (it should reach it: the one-turn plans are in the class).
2. **Observe once, then commit**: follow the best one-turn plan for s seconds (or stand
   still), observe the centres, then play the best one-turn plan from there. Certified by
   covering each region's reachable disc at time s with k x k squares: against a square,
   the plan of the game with radius r_i + (half-diagonal) is safe for every centre in it,
   so G = s + max over the squares' combinations of that game's upper bound. On the starts
   with the largest gaps of the first game.

Usage::

    .venv/bin/python benchmarks/multi_plan_classes.py [--count 1000] [--stage 12]
"""

from __future__ import annotations

import argparse
import itertools
import time

import numpy as np

from ddr_escape.analysis._tables import format_table
from ddr_escape.multi import MultiGame
from ddr_escape.multi._plans import two_turn_times
from ddr_escape.multi._study import random_starts

GAMES = {
    "(0.5, 2), (0.3, 2.5)": [(0.5, 2.0), (0.3, 2.5)],
    "(0.6, 2) x 2": [(0.6, 2.0)] * 2,
    "(0.2, 1.5), (0.8, 2.5), (0.4, 2)": [(0.2, 1.5), (0.8, 2.5), (0.4, 2.0)],
}


def search_two_turn(game, P, upper, rng, block=500):
    """The best two-turn plan found per start (random, then local), its time (S,)."""
    best = np.empty(len(P))
    for lo in range(0, len(P), block):
        Q, U = P[lo:lo + block], upper[lo:lo + block]
        S, rows = len(Q), np.arange(len(Q))
        sign = lambda shape: np.where(rng.uniform(size=shape) < 0.5, -1.0, 1.0)  # noqa: E731
        shape = (S, 4000)
        cand = [rng.uniform(-np.pi / 2, np.pi / 2, shape), sign(shape),
                rng.uniform(0, 1, shape) * U[:, None], rng.uniform(-np.pi / 2, np.pi / 2, shape),
                sign(shape)]
        T = two_turn_times(game, Q, *cand)
        k = T.argmin(axis=1)
        cur = np.stack([c[rows, k] for c in cand], axis=1)
        cur_t = T[rows, k]
        for it in range(40):
            step = 0.5 * 0.85 ** it
            shape = (S, 400)
            flip = lambda col, shape=shape: np.where(  # noqa: E731
                rng.uniform(size=shape) < 0.05, -col, col)
            cand = [cur[:, 0:1] + step * rng.standard_normal(shape), flip(cur[:, 1:2]),
                    np.abs(cur[:, 2:3] + step * rng.standard_normal(shape)),
                    cur[:, 3:4] + step * rng.standard_normal(shape), flip(cur[:, 4:5])]
            T = two_turn_times(game, Q, *cand)
            k = T.argmin(axis=1)
            better = T[rows, k] < cur_t
            cur[better] = np.stack([c[rows, k] for c in cand], axis=1)[better]
            cur_t = np.minimum(cur_t, T[rows, k])
        best[lo:lo + block] = cur_t
    return best


def squares(p, radius, k):
    """Centres of the k x k squares covering the disc B(p, radius) that meet it; half-diagonal."""
    if radius == 0:
        return p[None], 0.0
    h = 2 * radius / k
    g = -radius + h * (np.arange(k) + 0.5)
    c = np.stack([a.ravel() for a in np.meshgrid(g, g)], axis=1)
    dx = np.maximum(np.abs(c[:, 0]) - h / 2, 0)
    dy = np.maximum(np.abs(c[:, 1]) - h / 2, 0)
    return p + c[dx * dx + dy * dy <= radius * radius], h / np.sqrt(2)


def observe_then_commit(game, p, s, k, first):
    """The certified guarantee G of 'first part for s seconds, observe, best plan'."""
    vr, b = game.evader_speed, game.half_axle
    if first == "plan":
        plan = game.plan(p)
        turn, tau = float(plan.turn), abs(float(plan.turn)) * b / vr
        if s <= tau:
            R, heading = np.zeros(2), np.sign(turn) * s * vr / b
        else:
            u = float(plan.direction) * np.array([np.sin(turn), np.cos(turn)])
            R, heading = vr * (s - tau) * u, turn
    else:
        R, heading = np.zeros(2), 0.0
    cover = [squares(p[i], game.speeds[i] * s, k) for i in range(game.n_regions)]
    grown = MultiGame(vr, b, [(game.speeds[i], game.radii[i] + cover[i][1])
                              for i in range(game.n_regions)])
    combos = np.array(list(itertools.product(*[range(len(c[0])) for c in cover])))
    world = np.stack([cover[i][0][combos[:, i]] for i in range(game.n_regions)], axis=1)
    right = np.array([np.cos(heading), -np.sin(heading)])
    ahead = np.array([np.sin(heading), np.cos(heading)])
    rel = world - R
    return s + float(grown.upper_bound(np.stack([rel @ right, rel @ ahead], axis=-1)).max())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--count", type=int, default=1000)
    parser.add_argument("--stage", type=int, default=12)
    parser.add_argument("--squares", type=int, default=8)
    args = parser.parse_args()
    t0 = time.perf_counter()
    rng = np.random.default_rng(0)
    rows = []
    for name, regions in GAMES.items():
        game = MultiGame(1.0, 1.0, regions)
        P = random_starts(game, args.count, 0)
        lower, upper = game.bounds(P)
        two = search_two_turn(game, P, upper, rng)
        both = np.minimum(upper, two)
        rows.append({
            "game": name, "starts": len(P),
            "mean gap / lower, one turn": f"{np.mean((upper - lower) / lower):.4f}",
            "with two turns": f"{np.mean((both - lower) / lower):.4f}",
            "max gap (s), one / two": f"{(upper - lower).max():.3f} / {(both - lower).max():.3f}",
            "two turns better (> 1e-9 s)": f"{np.mean(upper - two > 1e-9):.3f}",
            "search - one-turn optimum, median (s)": f"{np.median(two - upper):.1e}",
        })
    print("## two-turn open-loop plans\n")
    print(format_table(rows, markdown=True))
    game = MultiGame(1.0, 1.0, GAMES["(0.5, 2), (0.3, 2.5)"])
    P = random_starts(game, 200, 0)
    lower, upper = game.bounds(P)
    rows = []
    for j in np.argsort(-(upper - lower))[:args.stage]:
        row = {"lower (s)": f"{lower[j]:.3f}", "upper (s)": f"{upper[j]:.3f}"}
        for s in (0.1, 0.3):
            for first in ("plan", "still"):
                g = observe_then_commit(game, P[j], s, args.squares, first)
                row[f"G, {first} {s} s"] = f"{g:.3f}"
        rows.append(row)
    print(f"\n## observe once, then commit ({args.squares} x {args.squares} squares per "
          f"region; the {args.stage} largest gaps of 200 starts, game (0.5, 2), (0.3, 2.5))\n")
    print(format_table(rows, markdown=True))
    print(f"\n({time.perf_counter() - t0:.0f} s)")


if __name__ == "__main__":
    main()
