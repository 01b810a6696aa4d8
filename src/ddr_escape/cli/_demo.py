"""``ddr-escape demo``: the paper's Section VII game, summarised, drawn and animated.

:func:`add_demo` adds the subcommand's parser; :func:`run_demo` runs it. The figures
and the animation (matplotlib) are imported only when it runs.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import Any

import numpy as np

from ..analysis._section7 import PAPER_ESCAPE_TIME, PAPER_TERMINAL_ANGLE, paper_play
from ..game import Game
from ._args import add_animation_options, add_output_dir_options, add_subcommand
from ._draw import PAPER_FIGURE_STEPS
from ._files import prepare_dir, writing_into
from ._report import Progress, fmt, game_rows, key_value_table, phase_durations, usable_part_text

__all__ = ["add_demo", "run_demo"]


def add_demo(subparsers: Any) -> argparse.ArgumentParser:
    """Add ``ddr-escape demo`` to ``subparsers`` and return its parser."""
    p = add_subcommand(
        subparsers,
        "demo",
        "solve the paper's Section VII game, print a summary, write figures",
        "Solve the game of the paper's Section VII (V_r = 1 m/s, V_d = 0.6 m/s, b = 1 m,\n"
        "r_d = 2 m), print a summary (ratios, usable part, switch time, the escape time\n"
        "of the Section VII play against the paper's 3.84 s and its phases), and write\n"
        "the paper's figures and an animation of the play into DIR.",
        "  ddr-escape demo\n  ddr-escape demo --out results --no-animation\n",
    )
    add_output_dir_options(p, "ddr-escape-output")
    p.add_argument("--no-animation", action="store_true", help="do not write the GIF")
    add_animation_options(p)
    return p


def run_demo(args: argparse.Namespace) -> int:
    """Print the Section VII summary; write the play (CSV), Figs. 1-6 and the GIF."""
    from ..viz._animation import animate  # deferred: matplotlib
    from ..viz._figures import write_paper_figures  # deferred: matplotlib

    start = time.perf_counter()
    out = prepare_dir(args.out, "--out")
    game = Game.paper()
    # the figures reuse the play simulated here: one step fewer than `figures`
    steps = 2 + PAPER_FIGURE_STEPS - 1 + (not args.no_animation)
    progress = Progress(steps, enabled=not args.quiet)

    progress.step("solving the Section VII game")
    tau_s = float(game.switch_time(PAPER_TERMINAL_ANGLE))
    progress.step("simulating the Section VII play")
    result = paper_play()
    x0, y0 = (float(v) for v in result.reduced[0])
    sol = game.solve(x0, y0)
    value = float(sol.value)
    escape = np.nan if result.escape_time is None else float(result.escape_time)
    rows = game_rows(game) + [
        ("usable part", usable_part_text(game)),
        (f"switch time tau_s(s={PAPER_TERMINAL_ANGLE})", f"{fmt(tau_s)} s"),
        ("initial reduced state (x, y)", f"({fmt(x0)}, {fmt(y0)}) m"),
        (
            "value at the initial state",
            f"{fmt(value)} s (paper: {PAPER_ESCAPE_TIME} s, "
            f"difference {fmt(value - PAPER_ESCAPE_TIME, 3)} s)",
        ),
        (
            "escape time of the simulated play",
            f"{fmt(escape)} s (paper: {PAPER_ESCAPE_TIME} s, "
            f"difference {fmt(escape - PAPER_ESCAPE_TIME, 3)} s)",
        ),
        ("phase 1: rotation in place", f"{fmt(sol.rotation_time)} s"),
        ("phase 2: full-speed translation", f"{fmt(sol.translation_time)} s"),
    ]
    phases = phase_durations(game, result)
    if phases:
        rows.append(("phases of the simulated play", phases))

    print("ddr-escape demo: the game of Section VII of U. Ruiz, 'Minimum Time Strategies for a")
    print("Differential Drive Robot Escaping from a Circular Detection Region'")
    print()
    print(key_value_table(rows))
    print(flush=True)

    # every file goes through a staging directory: an interrupted demo leaves out as it was
    with writing_into(out, "--out") as stage:
        result.to_csv(stage / "section7_play.csv")
        staged = [stage / "section7_play.csv"]
        staged += write_paper_figures(stage, fmt=args.format,
                                      progress=progress.figure_callback, result=result)
        if not args.no_animation:
            progress.step("writing section7.gif")
            staged.append(Path(animate(result, stage / "section7.gif", fps=args.fps,
                                       dpi=args.dpi)))
    written = [out / p.name for p in staged]

    print(f"files written to {out}/:")
    for path in written:
        print(f"  {path.name}")
    print(f"done in {time.perf_counter() - start:.1f} s")
    return 0
