"""Trial and accepted steps per play of the continuous-time engine, per pair of strategies.

The plays of ``bench_plays.starts`` (``--starts`` seeded starts) run through
``simulate_many`` on the numpy loop (the compiled loop switched off: it takes the same
steps, tests/sim/test_flow_kernels.py), its trial steps counted per play (each try of a
step, explicit or implicit, bisections included); the accepted steps are the result's.
Run it with ``PYTHONPATH`` set to the tree to count (any version with ``Stiff._step``).

Usage::

    python benchmarks/count_steps.py [--starts 20] [--games "paper,ρ_l 100"]
        [--pairs optimal/chase,flee/stationary]
"""

from __future__ import annotations

import argparse
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
from bench_plays import EVADERS, GAMES, PURSUERS, starts  # noqa: E402


def count(game, s0: np.ndarray, ev: str, pu: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(trial steps, accepted steps, escaped) per play of the numpy loop."""
    from ddr_escape import simulate_many
    from ddr_escape.sim import _flow_kernels as flow_kernels
    from ddr_escape.sim._flow import Flow

    trials = np.zeros(s0.shape[0], dtype=np.int64)
    real_step, real_stepper = Flow._step, flow_kernels.stepper

    def counted(self, rows, *args):
        np.add.at(trials, rows, 1)
        return real_step(self, rows, *args)

    Flow._step, flow_kernels.stepper = counted, lambda *a: None
    try:
        res = simulate_many(game, s0, ev, pu)
    finally:
        Flow._step, flow_kernels.stepper = real_step, real_stepper
    return trials, np.asarray(res.steps), np.asarray(res.escaped)


def main() -> None:
    from ddr_escape import Game

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--starts", type=int, default=20)
    ap.add_argument("--games", default=",".join(GAMES))
    ap.add_argument("--pairs", default="")
    args = ap.parse_args()
    pairs = ([tuple(p.split("/")) for p in args.pairs.split(",")] if args.pairs else
             [(e, p) for e in EVADERS for p in PURSUERS if (e, p) != ("optimal", "optimal")])
    print("| game | evader | pursuer | trial steps per play, mean (min-max) | accepted, mean |")
    print("|---|---|---|---:|---:|")
    for gname in args.games.split(","):
        game = Game(*GAMES[gname])
        s0 = starts(game, args.starts)
        for ev, pu in pairs:
            trials, steps, _ = count(game, s0, ev, pu)
            print(f"| {gname} | {ev} | {pu} | {trials.mean():.0f} ({trials.min()}-{trials.max()})"
                  f" | {steps.mean():.0f} |")


if __name__ == "__main__":
    main()
