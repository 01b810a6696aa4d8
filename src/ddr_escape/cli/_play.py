"""``ddr-escape simulate``: play a game with chosen strategies and write what happened.

:func:`add_simulate` adds the subcommand's parser (its epilog lists the strategies,
:func:`strategy_help`); :func:`run_simulate` runs it. Drawing (matplotlib) is imported
only when a figure or an animation is written.
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..analysis._section7 import paper_initial_state
from ..game import Game
from ..model import _policy as policy
from ..model._atomic import atomic_path
from ..model._frames import realistic_to_reduced, reduced_to_realistic
from ..sim._result import SimulationResult
from ..sim._simulator import simulate
from ..sim._strategies import EVADER_STRATEGIES, PURSUER_STRATEGIES, summaries
from ._args import (
    CLIError,
    add_animation_options,
    add_subcommand,
    coordinate,
    finite,
    game_from_args,
    game_parent,
)
from ._files import prepare_file, writing
from ._report import escaped_text, fmt, phase_durations

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["add_simulate", "run_simulate", "strategy_help"]


def strategy_help() -> str:
    """The list of the evader's and the pursuer's strategies, one line each, for ``--help``.

    The built-in strategies of :mod:`ddr_escape.sim._strategies`, in their order, each
    with the ``summary`` of its class (:func:`~ddr_escape.sim._strategies.summaries`):
    a new built-in strategy shows here without a change to the command line.

    Returns
    -------
    str
        One block per role: a heading line, then ``  name  summary`` lines, the
        summaries aligned; ends with a newline.
    """
    roles = (("evader", summaries("evader")), ("pursuer", summaries("pursuer")))
    width = max(len(name) for _, found in roles for name in found) + 2
    lines = []
    for role, found in roles:
        lines.append(f"{role} strategies (--{role}):")
        lines += [f"  {name:<{width}}{line}" for name, line in found.items()]
    return "\n".join(lines) + "\n"


def add_simulate(subparsers: Any) -> argparse.ArgumentParser:
    """Add ``ddr-escape simulate`` to ``subparsers`` and return its parser."""
    p = add_subcommand(
        subparsers,
        "simulate",
        "simulate a play and write its trajectory",
        "Simulate a play from a realistic state (--state) or a reduced state (--reduced,\n"
        "the robot at the origin heading +y); without either, the paper's Section VII\n"
        "initial state. Prints the escape time; writes the trajectory (CSV or JSON, by\n"
        "the suffix of --output), a figure and an animation.",
        "  ddr-escape simulate --reduced 1.5 0 --output play.csv --figure play.png\n"
        "  ddr-escape simulate --state 0 0 0.5 1 1.57 --evader flee --pursuer chase\n"
        "  ddr-escape simulate --reduced 1.5 0.2 --json > play.json\n",
        parents=[game_parent()],
        notes=strategy_help(),
    )
    p.add_argument(
        "--state",
        nargs=5,
        type=coordinate,
        metavar=("XP", "YP", "XE", "YE", "THETA"),
        help="realistic initial state: pursuer (XP, YP) m, evader (XE, YE) m, heading THETA rad",
    )
    p.add_argument(
        "--reduced",
        nargs=2,
        type=coordinate,
        metavar=("X", "Y"),
        help="reduced initial state (x, y), m",
    )
    p.add_argument(
        "--evader",
        choices=EVADER_STRATEGIES,
        default="optimal",
        help="evader strategy (default optimal; see the list below)",
    )
    p.add_argument(
        "--pursuer",
        choices=PURSUER_STRATEGIES,
        default="optimal",
        help="pursuer strategy (default optimal; see the list below)",
    )
    p.add_argument(
        "--max-time",
        type=finite,
        metavar="S",
        help="stop after S seconds of play, s (default: well past the optimal escape time)",
    )
    p.add_argument(
        "--control-period",
        type=finite,
        metavar="S",
        help="sample-and-hold period of the controls, s (default continuous)",
    )
    p.add_argument("--output", metavar="PATH",
                   help="write the trajectory: PATH.csv, PATH.json or PATH.npz")
    p.add_argument("--json", action="store_true",
                   help="print the whole result as JSON on stdout (messages go to stderr)")
    p.add_argument("--figure", metavar="PATH", help="write a figure: .png, .svg or .pdf")
    p.add_argument("--gif", metavar="PATH", help="write an animation: .gif (or .mp4, needs ffmpeg)")
    add_animation_options(p)
    return p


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


def result_figure(result: SimulationResult) -> Figure:
    """A figure of a simulated play: reduced space (left), realistic space (right)."""
    import matplotlib.pyplot as plt  # deferred: matplotlib

    from ..viz._plays import draw_realistic_play, draw_reduced_play  # deferred: matplotlib

    fig, (ax_r, ax_w) = plt.subplots(1, 2, figsize=(11, 5), layout="constrained")
    draw_reduced_play(ax_r, result)
    draw_realistic_play(ax_w, result)
    ax_r.set_title("reduced space (the region's centre in the robot's frame)")
    escape = result.escape_time
    title = "no escape" if escape is None else f"escape at t = {escape:.3f} s"
    ax_w.set_title(f"realistic space: {title} ({result.evader} vs {result.pursuer})")
    for ax in (ax_r, ax_w):  # legends below the axes: they never hide a player
        handles, labels = ax.get_legend_handles_labels()
        ax.legend(handles, labels, loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=2,
                  fontsize=9, frameon=False)
    return fig


def _write_figure(result: SimulationResult, path: Path) -> None:
    """Draw the play (:func:`result_figure`) into ``path`` (the ``--figure``), atomically."""
    import matplotlib.pyplot as plt  # deferred: matplotlib

    fig = result_figure(result)
    try:
        with writing(path, "--figure"), atomic_path(path) as tmp:
            fig.savefig(tmp, dpi=150, bbox_inches="tight")
    finally:
        plt.close(fig)


def _say(args: argparse.Namespace, message: str) -> None:
    """A message line: on stdout, or on stderr when stdout carries the JSON."""
    print(message, file=sys.stderr if args.json else sys.stdout)


def _progress(t: float, horizon: float) -> None:
    """A long play's progress, on stderr (every ``policy.PROGRESS_STEPS`` engine steps)."""
    print(f"playing: t = {fmt(t)} s of at most {fmt(horizon)} s", file=sys.stderr, flush=True)


def run_simulate(args: argparse.Namespace) -> int:
    """Simulate one play; print the escape time (or the JSON) and write the requested files."""
    game = game_from_args(args)
    if args.max_time is not None and args.max_time <= 0:
        raise CLIError(f"--max-time must be > 0 s, got {args.max_time!r}")
    if args.control_period is not None and args.control_period <= 0:
        raise CLIError(f"--control-period must be > 0 s, got {args.control_period!r}")
    state = _initial_state(args)
    if args.control_period is not None:
        _check_period_count(game, state, args.max_time, args.control_period)
    formats = tuple(f".{f}" for f in policy.FIGURE_FORMATS)
    # every output is checked before the play is computed
    output = (prepare_file(args.output, "--output", (".csv", ".json", ".npz"))
              if args.output else None)
    figure = prepare_file(args.figure, "--figure", formats) if args.figure else None
    gif = prepare_file(args.gif, "--gif", (".gif", ".mp4")) if args.gif else None
    if gif is not None:
        from ..viz._animation import check_animation_path  # deferred: matplotlib

        try:
            check_animation_path(gif)
        except ValueError as exc:
            raise CLIError(f"--gif: {exc}") from None
    result = simulate(
        game,
        state,
        evader=args.evader,
        pursuer=args.pursuer,
        max_time=args.max_time,
        control_period=args.control_period,
        progress=_progress,
    )
    who = f"(evader {args.evader}, pursuer {args.pursuer})"
    if result.escape_time == 0.0 and result.times.size == 1:
        x, y = (float(v) for v in result.reduced[0])
        _say(args, f"the game is already over: {escaped_text(game, x, y)}; escape time 0 s")
    elif result.escape_time is None:
        end = float(result.times[-1]) if len(result.times) else 0.0
        _say(args, f"no escape within {fmt(end)} s {who}")
    else:
        _say(args, f"escape time: {fmt(result.escape_time)} s {who}")
    phases = phase_durations(game, result)
    if phases:
        _say(args, f"phases (from the applied controls): {phases}")
    if args.json:
        print(result.to_json(indent=2))  # as value --json
    if output is not None:
        with writing(output, "--output"):
            suffix = output.suffix.lower()
            if suffix == ".json":
                result.to_json(output)
            elif suffix == ".npz":
                result.to_npz(output)
            else:
                result.to_csv(output)
        _say(args, f"trajectory written to {output}")
    if figure is not None:
        _write_figure(result, figure)
        _say(args, f"figure written to {figure}")
    if gif is not None:
        from ..viz._animation import animate  # deferred: matplotlib

        with writing(gif, "--gif"):
            animate(result, gif, fps=args.fps, dpi=args.dpi)
        _say(args, f"animation written to {gif}")
    return 0
