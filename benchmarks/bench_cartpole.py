"""Benchmark: EscapeVectorEnv against Gymnasium's own CartPole-v1 vector environment, same run.

Steps N sub-environments with random actions and prints, for each, the sub-environment steps
per CPU-second (``time.process_time``, this process only, so other jobs on the machine count
less than in wall time) and the ratio to CartPole's (issue 22 asks for >= 0.5):

* CartPole-v1, ``gymnasium.make_vec(..., vectorization_mode="vector_entry_point")`` (its numpy
  vector environment);
* EscapeVectorEnv against the optimal pursuer: the certified one-period reply of
  :mod:`ddr_escape.envs._period_reply` (the regret bound, 0.3's final form);
* the same against the continuous-time reply of :mod:`ddr_escape.envs._reply` for every period
  (the first form of the bound, before the one-period reply: kept as the fallback);
* EscapeVectorEnv against "held-optimal" (the optimal feedback sampled and held: the 0.2
  environment, no bound);
* EscapeVectorEnv with the pursuer as the agent against the optimal evader (its continuous
  reply).

All with the exact per-step ``info`` (value, region, optimal action). The paper's game, control
period 0.05 s, starts uniform on the disk. The machine is shared, so the environments are
measured in turn, ``--rounds`` times, and each row gives the best round (the least disturbed)
and the median, and the ratios of each to CartPole's; the load average is printed with them.

Usage::

    python benchmarks/bench_cartpole.py [--num-envs 4096] [--steps 50] [--rounds 5]
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

import gymnasium as gym
import numpy as np

import ddr_escape.envs
from ddr_escape.envs import EscapeVectorEnv
from ddr_escape.solution import _compiled as compiled


def speed(vec, steps: int, seed: int = 0) -> float:
    """Sub-environment steps per CPU-second over ``steps`` steps with random actions."""
    vec.reset(seed=seed)
    vec.action_space.seed(seed)
    actions = [vec.action_space.sample() for _ in range(steps + 1)]
    vec.step(actions[0])  # (a first step may load a compiled kernel)
    t0 = time.process_time()
    for a in actions[1:]:
        vec.step(a)
    return steps * vec.num_envs / (time.process_time() - t0)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--num-envs", type=int, default=4096)
    parser.add_argument("--steps", type=int, default=50)
    parser.add_argument("--rounds", type=int, default=5)
    args = parser.parse_args()
    n, steps = args.num_envs, args.steps
    cart = gym.make_vec("CartPole-v1", num_envs=n, vectorization_mode="vector_entry_point")
    envs = [("CartPole-v1 (Gymnasium's vector env)", cart, 20 * steps)]
    for label, kwargs, slow in [
        ("EscapeVectorEnv, optimal pursuer (certified one-period reply)", {}, False),
        ("EscapeVectorEnv, optimal pursuer (continuous reply every period)", {}, True),
        ("EscapeVectorEnv, held-optimal pursuer (no bound)", {"opponent": "held-optimal"},
         False),
        ("EscapeVectorEnv, pursuer agent, optimal evader (continuous reply)",
         {"role": "pursuer"}, True),
    ]:
        vec = gym.make_vec(ddr_escape.envs.ENV_ID, num_envs=n, control_period=0.05, **kwargs)
        assert isinstance(vec, EscapeVectorEnv)
        if label.endswith("(continuous reply every period)"):
            vec._fused = False  # the step of the first form: reply.reply_many every period
        envs.append((label, vec, max(2, steps // 10) if slow else steps))
    results: dict[str, list[float]] = {label: [] for label, _, _ in envs}
    loads = []
    for _ in range(args.rounds):
        for label, vec, k in envs:
            results[label].append(speed(vec, k))
        loads.append(os.getloadavg()[0])
    base = max(results[envs[0][0]])
    base_median = statistics.median(results[envs[0][0]])
    status = compiled.status()
    print(f"N = {n}, {steps} steps (CartPole {20 * steps}; the continuous replies "
          f"{max(2, steps // 10)}), {args.rounds} rounds, CPU time of this process; kernel "
          f"{status['active']}; load average (1 min) {min(loads):.1f}-{max(loads):.1f}\n")
    print(f"| {'environment':<66} | {'best':>12} | {'median':>12} | {'ratio, best':>11} "
          f"| {'ratio, median':>13} |")
    print(f"|{'-' * 68}|{'-' * 13}:|{'-' * 13}:|{'-' * 12}:|{'-' * 14}:|")
    for label, values in results.items():
        best, median = max(values), statistics.median(values)
        print(f"| {label:<66} | {best:>12,.0f} | {median:>12,.0f} | {best / base:>11.4f} "
              f"| {median / base_median:>13.4f} |")


if __name__ == "__main__":
    np.seterr(all="ignore")
    main()
