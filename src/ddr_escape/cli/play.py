"""``ddr-escape simulate``: play a game with chosen strategies and write what happened."""

from __future__ import annotations

import argparse
import math
from collections.abc import Sequence

import matplotlib.pyplot as plt

from ..analysis.section7 import paper_initial_state
from ..game import Game
from ..model import policy
from ..model.frames import realistic_to_reduced, reduced_to_realistic
from ..sim.result import SimulationResult
from ..sim.simulator import simulate
from ..viz.animation import animate
from ..viz.plays import draw_realistic_play, draw_reduced_play
from .args import CLIError, game_from_args
from .files import prepare_file
from .report import fmt, phase_durations

__all__ = ["run_simulate"]


def _initial_state(args: argparse.Namespace) -> tuple[float, float, float, float, float]:
    """The realistic initial state (xp, yp, xe, ye, theta_e) of ``simulate``."""
    if args.state is not None and args.reduced is not None:
        raise CLIError("give either --state or --reduced, not both")
    if args.state is not None:
        return tuple(args.state)  # type: ignore[return-value]
    if args.reduced is not None:
        x, y = args.reduced
        theta = math.pi / 2  # evader at the origin heading +y
        xp, yp = reduced_to_realistic(x, y, 0.0, 0.0, theta)
        return float(xp), float(yp), 0.0, 0.0, theta
    return tuple(float(v) for v in paper_initial_state())  # type: ignore[return-value]


def _check_period_count(
    game: Game, state: Sequence[float], max_time: float | None, period: float
) -> None:
    """Refuse a sample-and-hold play of more than MAX_CONTROL_PERIODS periods (hours of CPU)."""
    if max_time is None:
        x, y = realistic_to_reduced(*state)
        value = float(game.value(x, y))
        speed_gap = game.evader_speed - game.pursuer_speed
        # the simulator's default horizon
        max_time = 10 * value + game.detection_radius / speed_gap
    count = max_time / period
    if count > policy.MAX_CONTROL_PERIODS:
        raise CLIError(
            f"--control-period: at most {policy.MAX_CONTROL_PERIODS} control periods per play, "
            f"got {max_time:.6g} s / {period:.6g} s = {count:.3g}; raise the period or "
            "lower --max-time"
        )


def result_figure(result: SimulationResult) -> plt.Figure:
    """A figure of a simulated play: reduced space (left), realistic space (right)."""
    fig, (ax_r, ax_w) = plt.subplots(1, 2, figsize=(11, 5), layout="constrained")
    draw_reduced_play(ax_r, result)
    draw_realistic_play(ax_w, result)
    ax_r.set_title("reduced space (the region's centre in the robot's frame)")
    escape = result.escape_time
    title = "no escape" if escape is None else f"escape at t = {escape:.3f} s"
    ax_w.set_title(f"realistic space: {title} ({result.evader} vs {result.pursuer})")
    return fig


def run_simulate(args: argparse.Namespace) -> int:
    """Simulate one play; print the escape time and write the requested files."""
    game = game_from_args(args)
    if args.max_time is not None and args.max_time <= 0:
        raise CLIError(f"--max-time must be > 0 s, got {args.max_time!r}")
    if args.control_period is not None and args.control_period <= 0:
        raise CLIError(f"--control-period must be > 0 s, got {args.control_period!r}")
    formats = tuple(f".{f}" for f in policy.FIGURE_FORMATS)
    output = prepare_file(args.output, "--output", (".csv", ".json")) if args.output else None
    figure = prepare_file(args.figure, "--figure", formats) if args.figure else None
    gif = prepare_file(args.gif, "--gif", (".gif", ".mp4")) if args.gif else None
    state = _initial_state(args)
    if args.control_period is not None:
        _check_period_count(game, state, args.max_time, args.control_period)
    result = simulate(
        game,
        state,
        evader=args.evader,
        pursuer=args.pursuer,
        max_time=args.max_time,
        control_period=args.control_period,
    )
    who = f"(evader {args.evader}, pursuer {args.pursuer})"
    if result.escape_time is None:
        end = float(result.times[-1]) if len(result.times) else 0.0
        print(f"no escape within {fmt(end)} s {who}")
    else:
        print(f"escape time: {fmt(result.escape_time)} s {who}")
    phases = phase_durations(game, result)
    if phases:
        print(f"time in each region: {phases}")
    if output is not None:
        if output.suffix.lower() == ".json":
            result.to_json(output)
        else:
            result.to_csv(output)
        print(f"trajectory written to {output}")
    if figure is not None:
        fig = result_figure(result)
        fig.savefig(figure, dpi=150, bbox_inches="tight")
        plt.close(fig)
        print(f"figure written to {figure}")
    if gif is not None:
        written = animate(result, gif)
        print(f"animation written to {written if written is not None else gif}")
    return 0
