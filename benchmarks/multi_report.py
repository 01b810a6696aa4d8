"""Regenerate the tables and figures of docs/multi.md (several regions), seeded.

Usage::

    .venv/bin/python benchmarks/bench_multi_hji.py --grid 15 --out docs/multi   # the HJI solution
    .venv/bin/python benchmarks/multi_report.py [--hji docs/multi/hji_15.npz] [--out docs/multi]

Prints the three tables (Markdown) and writes slice.png, gap.png and play.gif into --out.
Without --hji the HJI strategies and the HJI slice are left out.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from ddr_escape.analysis._tables import format_table
from ddr_escape.multi import MultiGame, play
from ddr_escape.multi._figures import animate_play, gap_figure, save, slice_figure
from ddr_escape.multi._hji import HJIValue, load_solution
from ddr_escape.multi._study import cooperation_table, gap_table, strategy_table

GAME = MultiGame(1.0, 1.0, [(0.5, 2.0), (0.3, 2.5)])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--hji", type=Path)
    parser.add_argument("--out", type=Path, default=Path("docs/multi"))
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    hji = HJIValue(load_solution(args.hji)) if args.hji else None
    t0 = time.perf_counter()
    print("## strategy pairs (10 seeded starts, game (0.5, 2), (0.3, 2.5), period 0.05 s)\n")
    print(format_table(strategy_table(GAME, count=10, seed=0, hji=hji), markdown=True))
    games = {
        "(0.5, 2), (0.3, 2.5)": GAME,
        "(0.6, 2) x 2": MultiGame(1.0, 1.0, [(0.6, 2.0)] * 2),
        "(0.2, 1.5), (0.8, 2.5), (0.4, 2)": MultiGame(
            1.0, 1.0, [(0.2, 1.5), (0.8, 2.5), (0.4, 2.0)]
        ),
    }
    print("\n## bound gap (20000 seeded starts)\n")
    print(format_table(gap_table(games), markdown=True))
    print("\n## cooperation (guard) vs independent, replanned plan evader (6 starts each)\n")
    print(format_table(cooperation_table(), markdown=True))
    save(slice_figure(GAME, [1.5, 0.0], hji=hji), args.out / "slice.png")
    save(gap_figure(GAME, [1.5, 0.0]), args.out / "gap.png")
    start = np.array([[0.3, 1.0], [1.5, -0.5]])
    animate_play(GAME, play(GAME, start, evader="plan", pursuers="guard"), args.out / "play.gif")
    print(f"\n({time.perf_counter() - t0:.0f} s)")


if __name__ == "__main__":
    main()
