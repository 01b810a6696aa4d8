"""Benchmark of the closed-loop simulator: accuracy, sampled-data error, naive evaders.

Prints, for the paper's game (Sec. VII parameters):

* the Section VII play's escape time against the paper's 3.84 s;
* max |escape time - V| of optimal vs optimal (exact integrator) over random states;
* max and mean |escape time - V| of the sampled-data controller for several periods T,
  and max |error| / T;
* how much later the naive evaders ``flee`` and ``straight`` escape than the optimal
  evader against the optimal pursuer, over random states of the rotation region
  (states from which they do not escape within V + ``--horizon`` s are counted apart).

Usage::

    python benchmarks/bench_simulation.py [--states 40] [--horizon 10]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from ddr_escape import Game
from ddr_escape.analysis._section7 import paper_play
from ddr_escape.model._frames import reduced_to_realistic
from ddr_escape.sim._simulator import simulate


def random_states(game, n, rng, region=None):
    out = []
    while len(out) < n:
        r = game.detection_radius * np.sqrt(rng.uniform(0.0, 0.98))
        a = rng.uniform(0, 2 * np.pi)
        x, y = r * np.sin(a), r * np.cos(a)
        if region is None or int(game.solve(x, y).region) == region:
            out.append((x, y))
    return out


def start(x, y, th=0.4):
    xp, yp = reduced_to_realistic(x, y, 0.0, 0.0, th)
    return (float(xp), float(yp), 0.0, 0.0, th)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--states", type=int, default=40)
    p.add_argument("--horizon", type=float, default=10.0)
    p.add_argument("--seed", type=int, default=0)
    args = p.parse_args(argv)
    game = Game.paper()
    rng = np.random.default_rng(args.seed)

    t0 = time.perf_counter()
    res = paper_play()
    first = time.perf_counter() - t0
    t0 = time.perf_counter()
    paper_play()
    print(f"Section VII: escape {res.escape_time:.6f} s (paper 3.84 s), "
          f"switch {res.switch_times[0]:.6f} s, {first:.3f} s wall for the first play of the "
          f"process (its imports included), {time.perf_counter() - t0:.4f} s for the next")

    states = random_states(game, args.states, rng)
    errs = []
    t0 = time.perf_counter()
    for x, y in states:
        errs.append(abs(simulate(game, start(x, y), samples=2).escape_time
                        - float(game.value(x, y))))
    print(f"optimal vs optimal (exact): max |err| {max(errs):.2e} s over {len(states)} states, "
          f"{(time.perf_counter() - t0) / len(states) * 1e3:.1f} ms per play")

    for period in (0.1, 0.03, 0.01, 0.003):
        e = np.array([abs(simulate(game, start(x, y), control_period=period,
                                   samples=2).escape_time - float(game.value(x, y)))
                      for x, y in states])
        print(f"sampled T={period:g} s: max |err| {e.max():.3e} s, mean {e.mean():.3e} s, "
              f"max/T {e.max() / period:.3f}")

    rot = random_states(game, args.states, rng, region=2)
    for ev in ("flee", "straight"):
        extra, stuck = [], 0
        t0 = time.perf_counter()
        for x, y in rot:
            v = float(game.value(x, y))
            r = simulate(game, start(x, y), evader=ev, max_time=v + args.horizon, samples=2)
            if r.escape_time is None:
                stuck += 1
            else:
                extra.append(r.escape_time - v)
        extra = np.array(extra)
        msg = (f"{ev} vs optimal pursuer, rotation region ({len(rot)} states): ")
        if extra.size:
            msg += (f"later by mean {extra.mean():.4f} s, max {extra.max():.4f} s, "
                    f"min {extra.min():.2e} s")
        msg += (f"; no escape within V+{args.horizon:g} s: {stuck}; "
                f"{time.perf_counter() - t0:.1f} s wall")
        print(msg)


if __name__ == "__main__":
    main()
