"""The evader's sample-and-hold loss: the held feedback against EvaderController; a table.

    PYTHONPATH=src python benchmarks/bench_controllers.py [--states N]

For N random states of the rotation region of the paper's game, both players held
for T (the simulator's sampled integrator) with the optimal pursuer, prints the mean
and max of (escape time - V) for the optimal feedback held as is and for
:class:`ddr_escape.EvaderController` (the period average), next to the stated bound
2 V_r² T² / (8 b (V_r - V_d)) of docs/controllers.md.
"""

from __future__ import annotations

import argparse
import math

import numpy as np

from ddr_escape import EvaderController, Game, simulate
from ddr_escape.model._frames import reduced_to_realistic


def main() -> None:
    """Print the table."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--states", type=int, default=30)
    args = parser.parse_args()
    game = Game.paper()
    rng = np.random.default_rng(0)
    states = []
    while len(states) < args.states:
        x, y = rng.uniform(-1.95, 1.95, 2)
        if math.hypot(x, y) < 1.95 and float(game.solve(x, y).rotation_time) > 0:
            states.append((float(x), float(y)))
    print(f"{'T (s)':>6} {'held: mean':>11} {'max':>9} {'averaged: mean':>15} {'max':>9} "
          f"{'bound':>9}")
    for T in (0.2, 0.1, 0.05):
        held, avg = [], []
        for x, y in states:
            xp, yp = reduced_to_realistic(x, y, 0.0, 0.0, math.pi / 2)
            s0 = (float(xp), float(yp), 0.0, 0.0, math.pi / 2)
            v = float(game.value(x, y))
            held.append(simulate(game, s0, "optimal", "optimal", control_period=T).escape_time - v)
            avg.append(simulate(game, s0, EvaderController(game, T), "optimal",
                                control_period=T).escape_time - v)
        bound = 2 * T**2 / (8 * (1 - 0.6))
        print(f"{T:6.2f} {np.mean(held):11.2e} {np.max(held):9.2e} {np.mean(avg):15.2e} "
              f"{np.max(avg):9.2e} {bound:9.2e}")


if __name__ == "__main__":
    main()
