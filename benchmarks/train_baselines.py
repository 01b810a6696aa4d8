"""Baselines from Stable-Baselines3: PPO and SAC on EscapeEnv, with their exact regret.

Trains each algorithm of ``--algorithms`` (Stable-Baselines3's PPO and SAC, their
default hyperparameters and ``MlpPolicy``) with each seed of ``--seeds`` for
``--steps`` environment steps on :class:`ddr_escape.envs.EscapeEnv`: the robot
against the optimal pursuer in the paper's game, control period ``--period`` s,
the normalized observation (x, y) / r_d, training episodes truncated at
``--train-horizon`` s (``--opponent`` names another pursuer). Every
``--eval-every`` steps the deterministic policy is evaluated on ``--curve-starts``
fixed seeded starts (the learning curve); at the end on ``--starts`` others (the
leaderboard). Evaluation episodes are truncated at
``--horizon`` s; a start not escaped counts with horizon - V(s_0), a lower bound
of its regret (:mod:`ddr_escape.analysis.leaderboard`).

Two reference rows need no training: ``optimal`` plays ``info["optimal_action"]``
(the loss of holding it for a period) and ``straight`` translates at full speed
away from the centre along its heading (optimal in the primary region).

Writes, in ``--out``: ``leaderboard.txt`` (the Markdown table: algorithm, seed,
steps, start region, starts, mean and 95th-percentile regret, not escaped),
``learning_curve.png`` and ``learning_curve.json`` (the curve's numbers). Prints
the table and the wall time.

Needs the extra ``rl-baselines`` (stable-baselines3 and torch; take torch's CPU
build). Torch runs on one thread (``torch.set_num_threads(1)``).

Usage::

    python benchmarks/train_baselines.py [--steps 30000] [--seeds 0 1]
        [--algorithms ppo sac] [--starts 200] [--out docs/figures/rl-baselines]
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ddr_escape import Game
from ddr_escape.analysis.leaderboard import (
    PERCENTILE,
    Episodes,
    evaluate_policy,
    leaderboard_table,
    summarize,
)
from ddr_escape.envs import EscapeEnv
from ddr_escape.model.atomic import atomic_path, atomic_write

ALGORITHMS = ("ppo", "sac")
REFERENCES = ("optimal", "straight")
CURVE_SEED0 = 100_000  # the curve's starts: seeds CURVE_SEED0, CURVE_SEED0 + 1, ...
EVAL_SEED0 = 200_000  # the leaderboard's starts


# ---------------------------------------------------------------------------- policies
def optimal_policy(obs: np.ndarray, infos: list[dict[str, Any]]) -> np.ndarray:
    """``info["optimal_action"]`` of every live episode."""
    return np.array([info["optimal_action"] for info in infos])


def straight_policy(obs: np.ndarray, infos: list[dict[str, Any]]) -> np.ndarray:
    """Full speed along the heading, away from the centre: backward if it is ahead (y > 0)."""
    ahead = np.asarray(obs)[:, 1] > 0
    return np.where(ahead[:, None], -1.0, 1.0) * np.ones((len(obs), 2))


def model_policy(model: Any) -> Callable[[np.ndarray, list[dict[str, Any]]], np.ndarray]:
    """The deterministic policy of a Stable-Baselines3 model, on a batch of observations."""
    def policy(obs: np.ndarray, infos: list[dict[str, Any]]) -> np.ndarray:
        return model.predict(obs, deterministic=True)[0]
    return policy


# ---------------------------------------------------------------------------- evaluation
def make_env_factory(game: Game, period: float, horizon: float,
                     opponent: str = "optimal") -> Callable[[], EscapeEnv]:
    def make() -> EscapeEnv:
        return EscapeEnv(game, opponent=opponent, observation="normalized",
                         control_period=period, max_episode_time=horizon)
    return make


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
    from stable_baselines3.common.callbacks import BaseCallback

    class Curve(BaseCallback):
        def __init__(self) -> None:
            super().__init__()
            self.points: list[dict] = []

        def _on_training_start(self) -> None:
            self.points.append(curve_point(0, evaluate_curve(model_policy(self.model))))

        def _on_step(self) -> bool:
            if self.num_timesteps % args.eval_every == 0:
                point = curve_point(self.num_timesteps, evaluate_curve(model_policy(self.model)))
                self.points.append(point)
                print(f"  {algorithm.upper()} seed {seed}, {point['steps']} steps: mean regret "
                      f"{point['mean']:.4f} s, {point['not escaped']} of {point['starts']} "
                      f"not escaped", flush=True)
            return True

    env = make_env_factory(game, args.period, args.train_horizon, args.opponent)()
    cls = {"ppo": sb3.PPO, "sac": sb3.SAC}[algorithm]
    t0 = time.perf_counter()
    model = cls("MlpPolicy", env, seed=seed, device="cpu", verbose=0)
    curve = Curve()
    model.learn(total_timesteps=steps, callback=curve)
    if not curve.points or curve.points[-1]["steps"] != model.num_timesteps:
        curve.points.append(curve_point(model.num_timesteps,
                                        evaluate_curve(model_policy(model))))
    return model, curve.points, time.perf_counter() - t0


# ---------------------------------------------------------------------------- outputs
def plot_curves(curves: Sequence[dict], references: dict[str, float], path: Path,
                title: str) -> None:
    """The learning curves (mean regret and share not escaped against steps) as a PNG."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    colors = {"ppo": "tab:blue", "sac": "tab:orange"}
    styles = ["-", "--", ":", "-."]
    fig, (ax_r, ax_f) = plt.subplots(1, 2, figsize=(11, 4.2), constrained_layout=True)
    floor = 1e-4
    for k, c in enumerate(curves):
        steps = [p["steps"] for p in c["points"]]
        mean = [max(p["mean"], floor) for p in c["points"]]
        failed = [100.0 * p["not escaped"] / p["starts"] for p in c["points"]]
        kw = {"color": colors.get(c["algorithm"], f"C{k}"),
              "ls": styles[c["seed_index"] % len(styles)], "marker": "o", "ms": 3,
              "label": f"{c['algorithm'].upper()}, seed {c['seed']}"}
        ax_r.plot(steps, mean, **kw)
        ax_f.plot(steps, failed, **kw)
    for (name, value), ls in zip(references.items(), ("-.", ":"), strict=False):
        ax_r.axhline(max(value, floor), color="0.4", ls=ls, lw=1,
                     label=f"reference: {name} ({value:.2g} s)")
    ax_r.set_yscale("log")
    ax_r.set_xlabel("training steps")
    ax_r.set_ylabel(f"mean regret on the curve's starts, s (log; floor {floor:g})")
    ax_r.set_title("regret (lower bound while some start is not escaped)", fontsize=10)
    ax_r.grid(True, which="both", alpha=0.3)
    ax_r.legend(fontsize=8)
    ax_f.set_xlabel("training steps")
    ax_f.set_ylabel("starts not escaped within the horizon, %")
    ax_f.set_ylim(-3, 103)
    ax_f.grid(True, alpha=0.3)
    ax_f.set_title("failures to escape", fontsize=10)
    fig.suptitle(title, fontsize=11)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=110, format="png")
    plt.close(fig)


def parse_args(argv: Sequence[str] | None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--algorithms", nargs="+", default=list(ALGORITHMS), choices=ALGORITHMS)
    p.add_argument("--seeds", nargs="+", type=int, default=[0, 1])
    p.add_argument("--steps", type=int, default=30_000, help="training steps per run")
    p.add_argument("--eval-every", type=int, default=2_500, help="steps between curve points")
    p.add_argument("--curve-starts", type=int, default=40)
    p.add_argument("--starts", type=int, default=200, help="starts of the leaderboard")
    p.add_argument("--period", type=float, default=0.05, help="control period T, s")
    p.add_argument("--train-horizon", type=float, default=15.0, help="s")
    p.add_argument("--horizon", type=float, default=30.0, help="evaluation horizon, s")
    p.add_argument("--opponent", default="optimal",
                   help="the pursuer, a name EscapeEnv accepts (default optimal)")
    p.add_argument("--out", type=Path, default=Path("docs/figures/rl-baselines"))
    args = p.parse_args(argv)
    for name in ("steps", "eval_every", "curve_starts", "starts"):
        if getattr(args, name) < 1:
            p.error(f"--{name.replace('_', '-')} must be >= 1, got {getattr(args, name)}")
    for name in ("period", "train_horizon", "horizon"):
        value = getattr(args, name)
        if not (math.isfinite(value) and value > 0):
            p.error(f"--{name.replace('_', '-')} must be finite and > 0 (s), got {value}")
    try:
        EscapeEnv(opponent=args.opponent)
    except ValueError as exc:
        p.error(f"--opponent: {exc}")
    if not args.out.is_dir():
        p.error(f"--out must be an existing directory, got {str(args.out)!r}")
    return args


def main(argv: Sequence[str] | None = None) -> dict[str, Any]:
    args = parse_args(argv)
    try:
        import torch
    except ImportError:
        sys.exit("train_baselines.py needs the extra rl-baselines (stable-baselines3, torch)")
    torch.set_num_threads(1)
    game = Game.paper()
    t_start = time.perf_counter()

    def evaluate(policy: Callable, first: int, count: int) -> Episodes:
        return evaluate_policy(make_env_factory(game, args.period, args.horizon, args.opponent),
                               policy, seeds_from(first, count))

    def evaluate_curve(policy: Callable) -> Episodes:
        return evaluate(policy, CURVE_SEED0, args.curve_starts)

    rows: list[dict] = []
    references: dict[str, float] = {}
    for name, policy in (("optimal", optimal_policy), ("straight", straight_policy)):
        rows += summarize(evaluate(policy, EVAL_SEED0, args.starts), algorithm=name,
                          seed="-", steps=0)
        references[name] = curve_point(0, evaluate_curve(policy))["mean"]
    curves: list[dict] = []

    def write(final: bool) -> tuple[str, str]:
        """The three files, rewritten after every run: an interrupted run keeps what it did."""
        wall = time.perf_counter() - t_start
        table = leaderboard_table(rows)
        conditions = (f"T = {args.period:g} s, pursuer {args.opponent!r}, paper's game; "
                      f"{args.starts} starts (seeds {EVAL_SEED0}..{EVAL_SEED0 + args.starts - 1}"
                      f"), horizon {args.horizon:g} s; {PERCENTILE:g}th percentile; wall time "
                      f"{wall:.0f} s" + ("" if final else " (partial: rewritten after each run)"))
        with atomic_write(args.out / "leaderboard.txt") as fh:
            fh.write(table + "\n\n" + conditions + "\n")
        with atomic_write(args.out / "learning_curve.json") as fh:
            json.dump({"conditions": conditions, "references": references, "curves": curves},
                      fh, indent=1)
        plot_curves(curves, references, args.out / "learning_curve.png",
                    f"Stable-Baselines3 on ddr_escape/Escape-v0 (T = {args.period:g} s): "
                    f"{args.curve_starts} fixed starts, horizon {args.horizon:g} s")
        return table, conditions

    for algorithm in args.algorithms:
        for k, seed in enumerate(args.seeds):
            model, points, wall = train(algorithm, seed, args.steps, args, game,
                                        evaluate_curve)
            episodes = evaluate(model_policy(model), EVAL_SEED0, args.starts)
            rows += summarize(episodes, algorithm=algorithm.upper(), seed=seed,
                              steps=model.num_timesteps)
            curves.append({"algorithm": algorithm, "seed": seed, "seed_index": k,
                           "wall_time_s": wall, "points": points})
            print(f"{algorithm.upper()} seed {seed}: {model.num_timesteps} steps, "
                  f"{wall:.0f} s (training and curve), final mean regret "
                  f"{rows[-3]['mean regret (s)']:.4f} s, "
                  f"{rows[-3]['not escaped']} of {args.starts} not escaped", flush=True)
            write(final=False)
    table, conditions = write(final=True)
    wall = time.perf_counter() - t_start
    print(table)
    print(conditions)
    return {"rows": rows, "curves": curves, "references": references, "wall_time_s": wall}


if __name__ == "__main__":
    main()
