"""Benchmark of the reinforcement-learning environments: speed, and the regret leaderboard.

Prints two tables for the paper's game (Sec. VII parameters, control period 0.05 s):

* **speed**: steps per second of :class:`ddr_escape.envs.EscapeEnv` (the raw
  environment, and through ``gymnasium.make`` with its checking wrappers) and of
  :class:`ddr_escape.envs.EscapeVectorEnv` at N = 4096 (sub-environment steps per
  second), on one process, best of 3 runs;
* **regret** against the exact optimum (the optimal pursuer): mean and 95th
  percentile of escape time - V(s_0) over ``--starts`` seeded starts, split by the
  region of the start, for the evaders ``optimal`` (playing ``info["optimal_action"]``:
  the loss of sampling alone), ``flee`` (with its default steering band of 0.01 rad,
  which a 0.05 s sample-and-hold turns into chatter, and with 0.5 rad) and ``straight``
  (:mod:`ddr_escape.sim._strategies`), ``random`` (uniform actions) and ``cem``: a
  small policy a = tanh(W φ(x/r_d, y/r_d)) (φ: 1, x, y, xy, signs, |x|; 2 × 8 weights) trained for
  ``--cem-iterations`` iterations of the cross-entropy method, in numpy.
  An episode not escaped within the horizon (``--horizon`` s) counts with
  horizon - V(s_0), a lower bound of its regret; the table says how many, and marks
  the statistics that are lower bounds with ">=" (:mod:`ddr_escape.analysis._leaderboard`).

The speed table says which action was played (a fixed action, uniform random actions,
``info["optimal_action"]``): a fixed full-speed action escapes in a few steps and is the
fastest; random actions rarely escape. Below it: the kernel that ran and the load.

Usage::

    python benchmarks/bench_rl.py [--starts 1000] [--cem-iterations 20] [--horizon 30]
    python benchmarks/bench_rl.py --speed-only        # the speed table alone
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import numpy as np

import ddr_escape.envs
from ddr_escape import Game
from ddr_escape.analysis._benchmarking import conditions
from ddr_escape.analysis._leaderboard import Episodes, leaderboard_table, summarize
from ddr_escape.envs import EscapeEnv, EscapeVectorEnv
from ddr_escape.sim._strategies import FleeEvader, StraightEvader

PERIOD = 0.05


# ---------------------------------------------------------------------------- speed
REPEATS = 3  # best of: the machine is shared, and the best run is the least disturbed


def _timed(run, count):
    """(count per wall s, count per CPU s of the process) of the best of REPEATS runs."""
    best, per_cpu = 0.0, 0.0
    for _ in range(REPEATS):
        c0 = time.process_time()
        t0 = time.perf_counter()
        run()
        rate = count / (time.perf_counter() - t0)
        if rate > best:
            best, per_cpu = rate, count / max(time.process_time() - c0, 1e-9)
    return best, per_cpu


def single_speed(env, steps, action_of):
    state = {"info": env.reset(seed=0)[1]}

    def run():
        info = state["info"]
        for _ in range(steps):
            obs, r, te, tr, info = env.step(action_of(info))
            if te or tr:
                obs, info = env.reset()
        state["info"] = info

    return _timed(run, steps)


def vector_speed(n, steps, opponent, optimal_actions):
    vec = EscapeVectorEnv(n, opponent=opponent, control_period=PERIOD)
    state = {"info": vec.reset(seed=0)[1]}
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1, 1, (n, 2))

    def run():
        info = state["info"]
        for _ in range(steps):
            obs, r, te, tr, info = vec.step(info["optimal_action"] if optimal_actions
                                            else actions)
        state["info"] = info

    return _timed(run, n * steps)


# ---------------------------------------------------------------------------- policies
def features(obs: np.ndarray) -> np.ndarray:
    """φ of normalized reduced states (N, 2) -> (N, 8)."""
    x, y = obs[:, 0], obs[:, 1]
    return np.column_stack([np.ones_like(x), x, y, x * y, np.sign(x), np.sign(y),
                            np.sign(x * y), np.abs(x)])


def linear_actions(weights: np.ndarray, obs: np.ndarray) -> np.ndarray:
    """tanh(W φ): weights (N, 2, 8) per row, or (2, 8) for all."""
    phi = features(obs)
    if weights.ndim == 2:
        return np.tanh(phi @ weights.T)
    return np.tanh(np.einsum("nij,nj->ni", weights, phi))


def play_first_episodes(vec, policy, seed):
    """Run every sub-env's first episode: an Episodes of :mod:`ddr_escape.analysis._leaderboard`
    (regret, or its lower bound horizon - V(s_0) if not escaped; start region)."""
    obs, info = vec.reset(seed=seed)
    regions = info["region"].copy()
    v0 = info["optimal_time"].copy()
    regret = np.full(vec.num_envs, np.nan)
    end_time = np.full(vec.num_envs, np.nan)
    escaped = np.zeros(vec.num_envs, dtype=bool)
    live = np.ones(vec.num_envs, dtype=bool)
    while live.any():
        obs, r, te, tr, info = vec.step(policy(vec, obs, info))
        end = live & (te | tr)
        if not end.any():
            continue
        regret[end & te] = info["regret"][end & te]
        regret[end & tr] = info["time"][end & tr] - v0[end & tr]
        end_time[end] = info["time"][end]
        escaped |= end & te
        live &= ~end
    seeds = np.arange(vec.num_envs) + seed if np.isscalar(seed) else np.asarray(seed)
    return Episodes(seeds, regions, v0, end_time, escaped, regret)


def train_cem(game, iterations, population=32, elite=6, starts=48, horizon=15.0, seed=0):
    """Cross-entropy method on W (2 × 8): every candidate runs the same starts in one vector env."""
    rng = np.random.default_rng(seed)
    mean, std = np.zeros((2, 8)), np.full((2, 8), 3.0)
    vec = EscapeVectorEnv(population * starts, game, observation="normalized",
                          control_period=PERIOD, max_episode_time=horizon)
    for it in range(iterations):
        cands = mean + std * rng.standard_normal((population, 2, 8))
        per_row = np.repeat(cands, starts, axis=0)
        # the same training starts for every candidate (common random numbers); new each time
        seeds = [10_000 * (it + 1) + (i % starts) for i in range(population * starts)]

        def policy(vec, obs, info, per_row=per_row):
            return linear_actions(per_row, obs)

        regret = play_first_episodes(vec, policy, seeds).regret
        score = regret.reshape(population, starts).mean(axis=1)
        best = cands[np.argsort(score)[:elite]]
        mean, std = best.mean(axis=0), best.std(axis=0) + 0.05 / (it + 1)
        print(f"  cem iteration {it + 1}: best mean regret {np.sort(score)[0]:.3f} s, "
              f"elite mean {np.sort(score)[:elite].mean():.3f} s")
    return mean


def strategy_policy(strategy, game):
    vr = game.evader_speed

    def policy(vec, obs, info):
        return np.array([strategy(0.0, s) for s in vec.states]) / vr

    return policy


# ---------------------------------------------------------------------------- main
def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--starts", type=int, default=1000)
    p.add_argument("--horizon", type=float, default=30.0)
    p.add_argument("--cem-iterations", type=int, default=20)
    p.add_argument("--speed-steps", type=int, default=100_000)
    p.add_argument("--speed-only", action="store_true", help="only the speed table")
    args = p.parse_args(argv)
    game = Game.paper()
    before = conditions()

    print("| environment | steps/s (wall) | steps per CPU s |\n|---|---:|---:|")
    fixed = np.array([1.0, 1.0])
    env = EscapeEnv(game, control_period=PERIOD)
    actions = np.random.default_rng(0).uniform(-1, 1, (args.speed_steps, 2))
    count = iter(range(10**12))
    rows = [
        ("EscapeEnv, optimal pursuer, fixed action (1, 1)",
         single_speed(env, args.speed_steps, lambda info: fixed)),
        ("EscapeEnv, optimal pursuer, uniform random actions",
         single_speed(env, args.speed_steps,
                      lambda info: actions[next(count) % args.speed_steps])),
        ("EscapeEnv, optimal pursuer, info['optimal_action']",
         single_speed(env, args.speed_steps, lambda info: info["optimal_action"])),
        ("EscapeEnv, chase pursuer, fixed action",
         single_speed(EscapeEnv(game, opponent="chase"), args.speed_steps, lambda info: fixed)),
        ("gymnasium.make (checker wrappers), optimal pursuer",
         single_speed(gym.make(ddr_escape.envs.ENV_ID), args.speed_steps, lambda info: fixed)),
    ]
    for name, (rate, per_cpu) in rows:
        print(f"| {name} | {rate:,.0f} | {per_cpu:,.0f} |")
    for opponent, opt in (("optimal", False), ("optimal", True), ("chase", False)):
        rate, per_cpu = vector_speed(4096, 40, opponent, opt)
        what = "info['optimal_action']" if opt else "random actions"
        print(f"| EscapeVectorEnv N = 4096, {opponent} pursuer, {what} | {rate:,.0f} | "
              f"{per_cpu:,.0f} |")
    after = conditions()
    load = (f"load average {before['load_average']:.2f} at the start, "
            f"{after['load_average']:.2f} at the end, on {after['cpus']} CPUs"
            if before["load_average"] is not None and after["load_average"] is not None
            else "load unknown")
    print(f"\nkernel asked for {before['kernel_choice']} (DDR_ESCAPE_KERNEL), running "
          f"{before['kernel_active']} at the start and {after['kernel_active']} at the end; "
          f"{load}; best of {REPEATS} runs of {args.speed_steps:,} steps")
    if args.speed_only:
        return

    t0 = time.perf_counter()
    print(f"\ntraining the CEM policy ({args.cem_iterations} iterations):")
    weights = train_cem(game, args.cem_iterations)
    cem_time = time.perf_counter() - t0
    print(f"  {cem_time:.1f} s of training")

    vec = EscapeVectorEnv(args.starts, game, observation="normalized", control_period=PERIOD,
                          max_episode_time=args.horizon)
    rng = np.random.default_rng(1)
    policies = {
        "optimal (info['optimal_action'])": lambda vec, obs, info: info["optimal_action"],
        "flee (band 0.01 rad, the default)": strategy_policy(FleeEvader(game), game),
        "flee (band 0.5 rad)": strategy_policy(FleeEvader(game, band=0.5), game),
        "straight": strategy_policy(StraightEvader(game), game),
        "random": lambda vec, obs, info: rng.uniform(-1, 1, (vec.num_envs, 2)),
        f"cem ({cem_time:.0f} s of training)": lambda vec, obs, info: linear_actions(weights,
                                                                                    obs),
    }
    print(f"\nregret (s) against the optimal pursuer, {args.starts} seeded starts "
          f"(seeds 0..{args.starts - 1}), T = {PERIOD} s, horizon {args.horizon:g} s")
    rows = []
    for name, policy in policies.items():
        rows += summarize(play_first_episodes(vec, policy, seed=0), evader=name)
    print(leaderboard_table(rows))


if __name__ == "__main__":
    main()
