"""Speed of the several-regions bounds (ddr_escape.multi): states per second, best of runs.

Random states: every centre uniform in the square [-1.2 r_max, 1.2 r_max]^2 (most of them
hold the robot). The lower bound is N exact single-region values; the upper bound is the
exactly optimised open-loop plan (docs/multi.md). Wall-clock rates use the worker threads
of ddr_escape.multi._bounds; "states per CPU-s" divides by the CPU time of all threads, a
figure that depends less on what else the machine runs. "seed exact" is the share of
states where a single-region seed meets the lower bound (no search needed).

Usage::

    .venv/bin/python benchmarks/bench_multi.py [--states 100000] [--repeats 3]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from ddr_escape.analysis._tables import format_table
from ddr_escape.multi import MultiGame

GAMES = {
    "N=1 (paper)": [(0.6, 2.0)],
    "N=2": [(0.6, 2.0), (0.4, 2.5)],
    "N=3": [(0.2, 1.5), (0.8, 2.5), (0.4, 2.0)],
}


def best_of(fn, repeats: int) -> tuple[float, float]:
    """Best wall time and best CPU time (all threads) of ``repeats`` runs, s."""
    best, best_cpu = float("inf"), float("inf")
    for _ in range(repeats):
        t0, c0 = time.perf_counter(), time.process_time()
        fn()
        best = min(best, time.perf_counter() - t0)
        best_cpu = min(best_cpu, time.process_time() - c0)
    return best, best_cpu


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--states", type=int, default=100_000)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    rows = []
    for name, regions in GAMES.items():
        mg = MultiGame(1.0, 1.0, regions)
        half = 1.2 * max(r for _, r in regions)
        c = rng.uniform(-half, half, (args.states, len(regions), 2))
        held = float(np.mean((np.linalg.norm(c, axis=-1) <= mg.radii).any(axis=-1)))
        t_lo, _ = best_of(lambda mg=mg, c=c: mg.lower_bound(c), args.repeats)
        t_up, cpu_up = best_of(lambda mg=mg, c=c: mg.upper_bound(c), args.repeats)
        t_both, _ = best_of(lambda mg=mg, c=c: mg.bounds(c), args.repeats)
        exact = float(np.mean(mg.plan(c).exact))
        rows.append({
            "game": name,
            "held": f"{held:.2f}",
            "lower bound, states/s": f"{args.states / t_lo:,.0f}",
            "upper bound, states/s": f"{args.states / t_up:,.0f}",
            "both, states/s": f"{args.states / t_both:,.0f}",
            "upper bound, states per CPU-s": f"{args.states / cpu_up:,.0f}",
            "seed exact": f"{exact:.2f}",
        })
    print(format_table(rows, markdown=True))


if __name__ == "__main__":
    main()
