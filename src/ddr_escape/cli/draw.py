"""``ddr-escape figures`` and ``ddr-escape partition``: the paper's figures and partitions."""

from __future__ import annotations

import argparse

import matplotlib.pyplot as plt

from ..model import policy
from ..model.atomic import atomic_path
from ..viz.figures import write_paper_figures
from ..viz.partition import partition_figure
from .args import game_from_args
from .files import prepare_dir, prepare_file, writing, writing_into
from .report import Progress

__all__ = ["PAPER_FIGURE_STEPS", "run_figures", "run_partition"]

PAPER_FIGURE_STEPS = 7
"""Progress steps of :func:`~ddr_escape.viz.figures.write_paper_figures`: six figures
and the Section VII play."""


def run_figures(args: argparse.Namespace) -> int:
    """Write the paper's Figs. 1-6 into ``--out``."""
    out = prepare_dir(args.out, "--out")
    progress = Progress(PAPER_FIGURE_STEPS, enabled=not args.quiet)
    with writing_into(out, "--out"):
        written = write_paper_figures(out, fmt=args.format, progress=progress.figure_callback)
    for path in written:
        print(f"written: {path}")
    return 0


def run_partition(args: argparse.Namespace) -> int:
    """Draw the partition of the reduced space of one game into ``--out``."""
    game = game_from_args(args)
    out = prepare_file(args.out, "--out", tuple(f".{f}" for f in policy.FIGURE_FORMATS))
    fig = partition_figure(game, contours=args.contours, arrows=args.arrows or False)
    try:
        with writing(out, "--out"), atomic_path(out) as tmp:
            fig.savefig(tmp, dpi=150, bbox_inches="tight")
    finally:
        plt.close(fig)
    print(f"partition written to {out}")
    return 0
