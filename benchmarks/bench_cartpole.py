"""Benchmark: EscapeVectorEnv against Gymnasium's own CartPole-v1 vector environment, same run.

Steps N sub-environments with random actions and prints, for each, the sub-environment steps
per CPU-second (``time.process_time``, this process only, so other jobs on the machine count
less than in wall time) and the ratio to CartPole's (issue 22 asks for >= 0.5):

* CartPole-v1, ``gymnasium.make_vec(..., vectorization_mode="vector_entry_point")`` (its numpy
  vector environment);
* EscapeVectorEnv against the optimal pursuer, which replies in continuous time inside each
  period (the regret bound; :mod:`ddr_escape.envs.reply`);
* EscapeVectorEnv against "held-optimal" (the optimal feedback sampled and held: the 0.2
  environment, no bound);
* EscapeVectorEnv with the pursuer as the agent against the optimal evader.

All with the exact per-step ``info`` (value, region, optimal action). The paper's game, control
period 0.05 s, starts uniform on the disk.

Usage::

    python benchmarks/bench_cartpole.py [--num-envs 4096] [--steps 50]
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import numpy as np

import ddr_escape.envs
from ddr_escape.envs import EscapeVectorEnv


def speed(vec, steps: int, seed: int = 0) -> float:
    """Sub-environment steps per CPU-second over ``steps`` steps with random actions."""
    vec.reset(seed=seed)
    vec.action_space.seed(seed)
    actions = [vec.action_space.sample() for _ in range(steps)]
    t0 = time.process_time()
    for a in actions:
        vec.step(a)
    return steps * vec.num_envs / (time.process_time() - t0)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--num-envs", type=int, default=4096)
    parser.add_argument("--steps", type=int, default=50)
    args = parser.parse_args()
    n, steps = args.num_envs, args.steps
    cart = gym.make_vec("CartPole-v1", num_envs=n, vectorization_mode="vector_entry_point")
    rows = [("CartPole-v1 (Gymnasium's vector env)", speed(cart, 20 * steps))]
    for label, kwargs in [
        ("EscapeVectorEnv, optimal pursuer (continuous reply)", {}),
        ("EscapeVectorEnv, held-optimal pursuer (no bound)", {"opponent": "held-optimal"}),
        ("EscapeVectorEnv, pursuer agent, optimal evader (continuous reply)",
         {"role": "pursuer"}),
    ]:
        vec = gym.make_vec(ddr_escape.envs.ENV_ID, num_envs=n, control_period=0.05, **kwargs)
        assert isinstance(vec, EscapeVectorEnv)
        rows.append((label, speed(vec, steps)))
    base = rows[0][1]
    print(f"N = {n}, {steps} steps (CartPole {20 * steps}), CPU time of this process\n")
    print(f"| {'environment':<66} | {'steps/CPU-s':>12} | {'ratio':>7} |")
    print(f"|{'-' * 68}|{'-' * 14}:|{'-' * 8}:|")
    for label, value in rows:
        print(f"| {label:<66} | {value:>12,.0f} | {value / base:>7.4f} |")


if __name__ == "__main__":
    np.seterr(all="ignore")
    main()
