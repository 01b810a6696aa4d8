"""``ddr-escape figures`` and ``ddr-escape partition``: the paper's figures and partitions.

:func:`add_figures` and :func:`add_partition` add the subcommands' parsers;
:func:`run_figures` and :func:`run_partition` run them. Drawing (matplotlib) is imported
only when they run.
"""

from __future__ import annotations

import argparse
from typing import Any

from ..model import _policy as policy
from ..model._atomic import atomic_path
from ._args import add_output_dir_options, add_subcommand, game_from_args, game_parent, whole_number
from ._files import prepare_dir, prepare_file, writing, writing_into
from ._report import Progress

__all__ = ["PAPER_FIGURE_STEPS", "add_figures", "add_partition", "run_figures", "run_partition"]

PAPER_FIGURE_STEPS = 7
"""Progress steps of :func:`~ddr_escape.viz.write_paper_figures`: six figures
and the Section VII play."""


def add_figures(subparsers: Any) -> argparse.ArgumentParser:
    """Add ``ddr-escape figures`` to ``subparsers`` and return its parser."""
    p = add_subcommand(
        subparsers,
        "figures",
        "write the paper's figures 1-6",
        "Write the paper's figures 1-6 (Section VII game) into DIR.",
        "  ddr-escape figures --out figs --format pdf\n",
    )
    add_output_dir_options(p, "ddr-escape-output")
    return p


def run_figures(args: argparse.Namespace) -> int:
    """Write the paper's Figs. 1-6 into ``--out``."""
    from ..viz._figures import write_paper_figures  # deferred: matplotlib

    out = prepare_dir(args.out, "--out")
    progress = Progress(PAPER_FIGURE_STEPS, enabled=not args.quiet)
    with writing_into(out, "--out") as stage:
        staged = write_paper_figures(stage, fmt=args.format, progress=progress.figure_callback)
    written = [out / p.name for p in staged]
    for path in written:
        print(f"written: {path}")
    return 0


def add_partition(subparsers: Any) -> argparse.ArgumentParser:
    """Add ``ddr-escape partition`` to ``subparsers`` and return its parser."""
    p = add_subcommand(
        subparsers,
        "partition",
        "draw the regions of the reduced space",
        "Draw the partition of the reduced space (x, y in m) into the primary (blue)\n"
        "and rotation (golden) regions, with the transition (red) and dispersal (green)\n"
        "surfaces and optionally contours of the value (s) and the players' controls.",
        "  ddr-escape partition --out partition.png --contours 10 --arrows --rho-v 0.3\n"
        "  ddr-escape partition --out p.svg --arrows pursuer --rho-l 4\n",
        parents=[game_parent()],
    )
    p.add_argument(
        "--out",
        default="partition.png",
        metavar="PATH",
        help="output file: .png, .svg or .pdf (default partition.png)",
    )
    p.add_argument(
        "--contours",
        type=whole_number(0, 1000),
        nargs="?",
        const=10,
        default=0,
        metavar="N",
        help="number of value contours (time to escape, s); 10 when the flag is given "
        "alone, 0 for none",
    )
    p.add_argument(
        "--arrows",
        nargs="?",
        const="velocity",
        choices=("velocity", "pursuer"),
        help="arrows on a grid: 'velocity' (the default when the flag is given) is the\n"
        "reduced-space velocity under optimal play; 'pursuer' its optimal heading",
    )
    return p


def run_partition(args: argparse.Namespace) -> int:
    """Draw the partition of the reduced space of one game into ``--out``."""
    import matplotlib.pyplot as plt  # deferred: matplotlib

    from ..viz._partition import partition_figure  # deferred: matplotlib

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
