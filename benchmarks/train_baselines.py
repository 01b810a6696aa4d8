"""Baselines from Stable-Baselines3: PPO and SAC on EscapeEnv, with their exact regret.

Trains each algorithm of ``--algorithms`` (Stable-Baselines3's PPO and SAC,
``MlpPolicy``, the settings of :data:`SETTINGS`) with each seed of ``--seeds`` for a
fixed budget of environment steps (``--ppo-steps``, ``--sac-steps``) on
:class:`ddr_escape.envs.EscapeEnv`: the robot against the default optimal pursuer
(continuous-time reply, so that the regret is >= 0 for every policy) in the paper's
game, control period ``--period`` s, the observation "normalized" ((x, y) / r_d),
training episodes truncated at ``--train-horizon`` s.

The learner's reward is shaped by the exact value (``--shaping value``, the default:
:class:`ddr_escape.envs.ValueShaping` with γ = 1 and scale 1/T, so that an
episode's shaped return is minus its regret in periods) and discounted by
``--gamma``; ``--shaping none`` trains on the environment's own reward (-T a step).
Neither changes what is measured: every evaluation plays the unwrapped
environment and reads its exact ``info["regret"]``.

The deterministic policy is evaluated ``--curve-points`` times during training (and
before it) on ``--curve-starts`` fixed seeded starts (the learning curve), and at the
end on ``--starts`` other starts (the leaderboard: mean and 95th-percentile regret,
all starts and by start region). Evaluation episodes are truncated at ``--horizon``
s; a start not escaped counts with horizon - V(s_0), a lower bound of its regret
(:mod:`ddr_escape.analysis._leaderboard`).

Three reference rows need no training: ``optimal`` plays ``info["optimal_action"]``
(the loss of holding it for a period), ``straight`` translates at full speed away
from the centre along its heading (optimal in the primary region) and ``random``
draws uniform wheel speeds every period (seeded).

Writes, in ``--out``: ``leaderboard.txt`` (the Markdown table and the conditions),
``learning_curve.png`` and ``learning_curve.json`` (the curve's numbers), rewritten
after every run. Prints the table and the wall and CPU times.

Needs the extra ``rl-baselines`` (stable-baselines3 and torch's CPU build). Torch
runs on one thread (``torch.set_num_threads(1)``).

Usage::

    python benchmarks/train_baselines.py [--seeds 0 1] [--algorithms ppo sac]
        [--ppo-steps 40000] [--sac-steps 6000] [--out docs/figures/rl-baselines]
"""

from __future__ import annotations

import argparse
import json
import math
import multiprocessing
import os
import sys
import time
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path
from typing import Any

import numpy as np

from ddr_escape import Game
from ddr_escape.analysis._leaderboard import (
    PERCENTILE,
    Episodes,
    evaluate_policy,
    leaderboard_table,
    summarize,
)
from ddr_escape.envs import EscapeEnv
from ddr_escape.envs._shaping import ValueShaping
from ddr_escape.model._atomic import atomic_path, atomic_write

ALGORITHMS = ("ppo", "sac")
CURVE_SEED0 = 100_000  # the curve's starts: seeds CURVE_SEED0, CURVE_SEED0 + 1, ...
EVAL_SEED0 = 200_000  # the leaderboard's starts
RANDOM_SEED = 7  # the random reference's generator

SETTINGS: dict[str, dict[str, Any]] = {
    # 8 environments stepped together (one forward pass for 8 observations), 2048 steps a
    # rollout, 10 epochs of minibatches of 256; a short discount: the shaped reward already
    # carries the future (the exact value); SB3's defaults otherwise
    "ppo": {"n_envs": 8, "n_steps": 256, "batch_size": 256, "gamma": 0.2},
    # one environment, a smaller network than SB3's 256 x 256 (the gradient step is the cost
    # of a SAC step), learning after 1000 random steps; SB3's defaults otherwise
    "sac": {"n_envs": 1, "learning_starts": 1000, "policy_kwargs": {"net_arch": [64, 64]},
            "gamma": 0.5},
}
"""The settings of each algorithm that are not Stable-Baselines3's defaults."""


# ---------------------------------------------------------------------------- policies
def optimal_policy(obs: np.ndarray, infos: list[dict[str, Any]]) -> np.ndarray:
    """``info["optimal_action"]`` of every live episode."""
    return np.array([info["optimal_action"] for info in infos])


def straight_policy(obs: np.ndarray, infos: list[dict[str, Any]]) -> np.ndarray:
    """Full speed along the heading, away from the centre: backward if it is ahead (y > 0)."""
    ahead = np.asarray(obs)[:, 1] > 0
    return np.where(ahead[:, None], -1.0, 1.0) * np.ones((len(obs), 2))


def random_policy(seed: int = RANDOM_SEED) -> Callable[[np.ndarray, list], np.ndarray]:
    """Uniform wheel speeds in [-1, 1]² every period, from a generator seeded with ``seed``."""
    rng = np.random.default_rng(seed)

    def policy(obs: np.ndarray, infos: list[dict[str, Any]]) -> np.ndarray:
        return rng.uniform(-1.0, 1.0, size=(len(obs), 2))
    return policy


def model_policy(model: Any) -> Callable[[np.ndarray, list[dict[str, Any]]], np.ndarray]:
    """The deterministic policy of a Stable-Baselines3 model, on a batch of observations."""
    def policy(obs: np.ndarray, infos: list[dict[str, Any]]) -> np.ndarray:
        return model.predict(obs, deterministic=True)[0]
    return policy


# ---------------------------------------------------------------------------- environments
def make_env_factory(game: Game, period: float, horizon: float,
                     opponent: str = "optimal") -> Callable[[], EscapeEnv]:
    """Environments of the evaluation: unwrapped, the exact regret in ``info``."""
    def make() -> EscapeEnv:
        return EscapeEnv(game, opponent=opponent, observation="normalized",
                         control_period=period, max_episode_time=horizon)
    return make


def make_training_env(game: Game, args: argparse.Namespace) -> Any:
    """One training environment: the evaluation's, with a shorter horizon, shaped if asked."""
    env = make_env_factory(game, args.period, args.train_horizon, args.opponent)()
    if args.shaping == "value":
        env = ValueShaping(env, gamma=1.0, scale=1.0 / args.period)
    return env


def seeds_from(first: int, count: int) -> list[int]:
    return list(range(first, first + count))


def curve_point(steps: int, episodes: Episodes) -> dict[str, float]:
    """One point of a learning curve: the evaluation's mean and p95 regret, failures."""
    row = summarize(episodes, regions=())[0]
    return {"steps": int(steps), "mean": row["mean regret (s)"], "p95": row["p95 regret (s)"],
            "not escaped": row["not escaped"], "starts": row["starts"]}


# ---------------------------------------------------------------------------- training
def train(algorithm: str, seed: int, steps: int, args: argparse.Namespace, game: Game,
          evaluate_curve: Callable[[Callable], Episodes]) -> tuple[Any, list[dict], float]:
    """Train one model; returns (model, learning curve, wall time of training and curve, s)."""
    import stable_baselines3 as sb3  # the optional extra rl-baselines
    from stable_baselines3.common.env_util import make_vec_env

    settings = dict(SETTINGS[algorithm])
    n_envs = settings.pop("n_envs")
    if args.gamma is not None:
        settings["gamma"] = args.gamma
    t0 = time.perf_counter()
    env = make_vec_env(lambda: make_training_env(game, args), n_envs=n_envs, seed=seed)
    cls = {"ppo": sb3.PPO, "sac": sb3.SAC}[algorithm]
    model = cls("MlpPolicy", env, seed=seed, device="cpu", verbose=0, **settings)
    points = [curve_point(0, evaluate_curve(model_policy(model)))]
    marks = sorted({round(steps * k / args.curve_points) for k in range(1, args.curve_points + 1)})
    for mark in marks:
        if mark > model.num_timesteps:
            model.learn(total_timesteps=mark - model.num_timesteps, reset_num_timesteps=False)
        point = curve_point(model.num_timesteps, evaluate_curve(model_policy(model)))
        points.append(point)
        print(f"  {algorithm.upper()} seed {seed}, {point['steps']} steps: mean regret "
              f"{point['mean']:.4f} s, p95 {point['p95']:.4f} s, {point['not escaped']} of "
              f"{point['starts']} not escaped ({time.perf_counter() - t0:.0f} s)", flush=True)
    env.close()
    return model, points, time.perf_counter() - t0


# ---------------------------------------------------------------------------- outputs
REFERENCE_STYLES = {"random": ("0.25", "--"), "straight": ("tab:green", ":"),
                    "optimal": ("0.25", "-.")}


def plot_curves(curves: Sequence[dict], references: dict[str, dict[str, float]], path: Path,
                title: str) -> None:
    """The learning curves (mean and p95 regret against steps, log scale) as a PNG.

    ``references`` maps a reference policy's name to its curve point (``mean``, ``p95``,
    ``not escaped``); each is a horizontal line. A point with a start not escaped is a
    lower bound of the regret: drawn hollow.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    colors = {"ppo": "tab:blue", "sac": "tab:orange"}
    styles = ["-", "--", ":", "-."]
    fig, axes = plt.subplots(1, 2, figsize=(11, 5.0), layout="constrained", sharey=True)
    floor = 1e-4
    for ax, key, name in zip(axes, ("mean", "p95"), ("mean", f"{PERCENTILE:g}th percentile"),
                             strict=True):
        for k, c in enumerate(curves):
            steps = np.array([p["steps"] for p in c["points"]])
            value = np.array([max(p[key], floor) for p in c["points"]])
            bound = np.array([p["not escaped"] > 0 for p in c["points"]])
            color = colors.get(c["algorithm"], f"C{k}")
            ax.plot(steps, value, color=color, ls=styles[c["seed_index"] % len(styles)],
                    label=f"{c['algorithm'].upper()}, seed {c['seed']}")
            ax.plot(steps[~bound], value[~bound], "o", ms=4, color=color)
            ax.plot(steps[bound], value[bound], "o", ms=4, mfc="white", color=color)
        for ref, point in references.items():
            color, ls = REFERENCE_STYLES.get(ref, ("0.5", "-"))
            shown = max(point[key], floor)
            ge = ">= " if point["not escaped"] else ""
            ax.axhline(shown, color=color, ls=ls, lw=1.2,
                       label=f"{ref} policy ({ge}{point[key]:.2g} s)")
        ax.set_yscale("log")
        ax.set_xlabel("training steps (environment steps)")
        ax.set_title(f"{name} regret on the curve's starts", fontsize=10)
        ax.grid(True, which="both", alpha=0.3)
    axes[0].set_ylabel(f"exact regret, s (log scale, floor {floor:g})")
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncol=4, fontsize=8)
    fig.suptitle(title + "\nhollow marker: some start not escaped (the value is a lower bound)",
                 fontsize=10)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=110, format="png")
    plt.close(fig)


def parse_args(argv: Sequence[str] | None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--algorithms", nargs="+", default=list(ALGORITHMS), choices=ALGORITHMS)
    p.add_argument("--seeds", nargs="+", type=int, default=[0, 1])
    p.add_argument("--ppo-steps", type=int, default=32_768,
                   help="PPO's training steps per run (rounded up to whole rollouts of 2048)")
    p.add_argument("--sac-steps", type=int, default=8_000, help="SAC's training steps per run")
    p.add_argument("--curve-points", type=int, default=4,
                   help="evaluations during training (plus one before)")
    p.add_argument("--curve-starts", type=int, default=20)
    p.add_argument("--starts", type=int, default=100, help="starts of the leaderboard")
    p.add_argument("--shaping", choices=("value", "none"), default="value")
    p.add_argument("--gamma", type=float, default=None,
                   help="the learner's discount (default: that of SETTINGS, per algorithm)")
    p.add_argument("--jobs", type=int, default=1,
                   help="runs trained at once, each in its own process")
    p.add_argument("--period", type=float, default=0.05, help="control period T, s")
    p.add_argument("--train-horizon", type=float, default=15.0, help="s")
    p.add_argument("--horizon", type=float, default=15.0, help="evaluation horizon, s")
    p.add_argument("--opponent", default="optimal",
                   help="the pursuer, a name EscapeEnv accepts (default optimal)")
    p.add_argument("--out", type=Path, default=Path("docs/figures/rl-baselines"))
    args = p.parse_args(argv)
    for name in ("ppo_steps", "sac_steps", "curve_points", "curve_starts", "starts", "jobs"):
        if getattr(args, name) < 1:
            p.error(f"--{name.replace('_', '-')} must be >= 1, got {getattr(args, name)}")
    for name in ("period", "train_horizon", "horizon"):
        value = getattr(args, name)
        if not (math.isfinite(value) and value > 0):
            p.error(f"--{name.replace('_', '-')} must be finite and > 0 (s), got {value}")
    if args.gamma is not None and not 0.0 <= args.gamma <= 1.0:
        p.error(f"--gamma must be in [0, 1], got {args.gamma}")
    try:
        EscapeEnv(opponent=args.opponent)
    except ValueError as exc:
        p.error(f"--opponent: {exc}")
    if not args.out.is_dir():
        p.error(f"--out must be an existing directory, got {str(args.out)!r}")
    return args


def evaluator(game: Game, args: argparse.Namespace) -> Callable[[Callable, int, int], Episodes]:
    """``evaluate(policy, first_seed, count)``: the episodes of the seeded starts."""
    def evaluate(policy: Callable, first: int, count: int) -> Episodes:
        return evaluate_policy(make_env_factory(game, args.period, args.horizon, args.opponent),
                               policy, seeds_from(first, count))
    return evaluate


def run(algorithm: str, seed: int, seed_index: int,
        args: argparse.Namespace) -> tuple[list[dict], dict]:
    """Train one model and evaluate it: (its leaderboard rows, its learning curve)."""
    import torch

    torch.set_num_threads(1)
    game = Game.paper()
    evaluate = evaluator(game, args)
    steps = {"ppo": args.ppo_steps, "sac": args.sac_steps}[algorithm]
    model, points, wall = train(algorithm, seed, steps, args, game,
                                lambda policy: evaluate(policy, CURVE_SEED0, args.curve_starts))
    rows = summarize(evaluate(model_policy(model), EVAL_SEED0, args.starts),
                     algorithm=algorithm.upper(), seed=seed, steps=model.num_timesteps)
    print(f"{algorithm.upper()} seed {seed}: {model.num_timesteps} steps, {wall:.0f} s "
          f"(training and curve), final mean regret {rows[0]['mean regret (s)']:.4f} s, "
          f"{rows[0]['not escaped']} of {args.starts} not escaped", flush=True)
    return rows, {"algorithm": algorithm, "seed": seed, "seed_index": seed_index,
                  "wall_time_s": wall, "points": points}


def main(argv: Sequence[str] | None = None) -> dict[str, Any]:
    args = parse_args(argv)
    try:
        import stable_baselines3
        import torch
    except ImportError:
        sys.exit("train_baselines.py needs the extra rl-baselines (stable-baselines3, torch)")
    torch.set_num_threads(1)
    game = Game.paper()
    t_start = time.perf_counter()
    evaluate = evaluator(game, args)
    gammas = ", ".join(f"{a.upper()} {SETTINGS[a]['gamma'] if args.gamma is None else args.gamma:g}"
                       for a in args.algorithms)

    rows: list[dict] = []
    references: dict[str, dict[str, float]] = {}
    for name, make_policy in (("optimal", lambda: optimal_policy),
                              ("straight", lambda: straight_policy), ("random", random_policy)):
        rows += summarize(evaluate(make_policy(), EVAL_SEED0, args.starts), algorithm=name,
                          seed="-", steps=0)
        references[name] = curve_point(0, evaluate(make_policy(), CURVE_SEED0,
                                                   args.curve_starts))
    curves: list[dict] = []
    references_rows = len(rows)

    def write(final: bool) -> tuple[str, str]:
        """The three files, rewritten after every run: an interrupted run keeps what it did."""
        wall = time.perf_counter() - t_start
        children = os.times()  # this process and its finished workers
        cpu = children.user + children.system + children.children_user + children.children_system
        table = leaderboard_table(rows)
        conditions = (
            f"T = {args.period:g} s, pursuer {args.opponent!r}, paper's game; shaping "
            f"{args.shaping!r}, discount {gammas}; {args.starts} starts (seeds {EVAL_SEED0}.."
            f"{EVAL_SEED0 + args.starts - 1}), horizon {args.horizon:g} s; {PERCENTILE:g}th "
            f"percentile; stable-baselines3 {stable_baselines3.__version__}, torch "
            f"{torch.__version__}; wall time {wall:.0f} s, CPU time {cpu:.0f} s "
            f"({args.jobs} job{'s' if args.jobs > 1 else ''})"
            + ("" if final else " (partial: rewritten after each run)"))
        with atomic_write(args.out / "leaderboard.txt") as fh:
            fh.write(table + "\n\n" + conditions + "\n")
        with atomic_write(args.out / "learning_curve.json") as fh:
            json.dump({"conditions": conditions, "references": references, "curves": curves},
                      fh, indent=1)
        plot_curves(curves, references, args.out / "learning_curve.png",
                    f"Stable-Baselines3 on ddr_escape/Escape-v0 (T = {args.period:g} s, optimal "
                    f"pursuer): {args.curve_starts} fixed starts, horizon {args.horizon:g} s")
        return table, conditions

    runs = [(a, seed, k) for a in args.algorithms for k, seed in enumerate(args.seeds)]
    done: dict[tuple, tuple[list[dict], dict]] = {}

    def record(key: tuple, result: tuple[list[dict], dict]) -> None:
        done[key] = result
        rows[:] = rows[:references_rows] + [r for k in runs if k in done for r in done[k][0]]
        curves[:] = [done[k][1] for k in runs if k in done]
        write(final=False)

    if args.jobs == 1:
        for key in runs:
            record(key, run(*key, args))
    else:
        with ProcessPoolExecutor(max_workers=args.jobs,
                                 mp_context=multiprocessing.get_context("spawn")) as pool:
            futures = {pool.submit(run, *key, args): key for key in runs}
            for future in as_completed(futures):
                record(futures[future], future.result())
    table, conditions = write(final=True)
    print(table)
    print(conditions)
    return {"rows": rows, "curves": curves, "references": references,
            "wall_time_s": time.perf_counter() - t_start}


if __name__ == "__main__":
    main()
