"""EscapeEnv's steps per CPU-second, fixed action (1, 1) against random actions.

Usage::

    python benchmarks/bench_env_actions.py [--steps 5000] [--opponent held-optimal]

Compare two versions in one run with ``PYTHONPATH=<other checkout>/src``. Prints a table.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from ddr_escape.envs import EscapeEnv


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=5000)
    ap.add_argument("--opponent", default="held-optimal")
    args = ap.parse_args()
    env = EscapeEnv(control_period=0.05, opponent=args.opponent)
    print(f"| action | steps per CPU-second (opponent {args.opponent}) |\n|---|---:|")
    for label, fixed in (("fixed (1, 1)", np.array([1.0, 1.0], dtype=np.float32)),
                         ("uniform random", None)):
        env.reset(seed=1)
        env.action_space.seed(1)
        t0 = time.process_time()
        for _ in range(args.steps):
            a = fixed if fixed is not None else env.action_space.sample()
            _, _, term, trunc, _ = env.step(a)
            if term or trunc:
                env.reset()
        print(f"| {label} | {args.steps / (time.process_time() - t0):,.0f} |")


if __name__ == "__main__":
    main()
