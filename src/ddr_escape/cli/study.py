"""``ddr-escape sweep`` and ``ddr-escape benchmark``: the solution over many games, timed."""

from __future__ import annotations

import argparse
import contextlib
import os
from typing import Any

import matplotlib.pyplot as plt

from ..analysis.benchmarking import run_benchmarks, table_rows
from ..analysis.sweep import sweep, write_csv
from ..analysis.tables import format_table
from ..model import policy
from ..model.atomic import atomic_path
from ..viz.sweep_plots import sweep_figures
from .args import CLIError, game_from_args
from .files import prepare_dir, writing
from .report import Progress

__all__ = ["SWEEP_FIGURE_NAMES", "run_benchmark", "run_sweep"]

SWEEP_FIGURE_NAMES = ("sweep_regions", "sweep_saved_flee", "sweep_saved_straight")
"""File stems of the three heatmaps of :func:`~ddr_escape.viz.sweep_plots.sweep_figures`."""


def _dask_client(address: str, stack: contextlib.ExitStack) -> Any:
    """A Dask client for ``--scheduler``: 'local' starts a cluster on this machine."""
    try:
        from dask.distributed import Client, LocalCluster  # deferred: the distributed extra
    except ImportError:
        raise CLIError(
            "--scheduler needs dask.distributed (pip install 'ddr-escape[distributed]')"
        ) from None
    if address == "local":
        cluster = stack.enter_context(
            LocalCluster(
                n_workers=max(1, min(os.cpu_count() or 1, 8)),
                threads_per_worker=1,
                processes=False,
                dashboard_address=None,
            )
        )
        return stack.enter_context(Client(cluster))
    try:
        return stack.enter_context(Client(address, timeout="10s"))
    except (OSError, TimeoutError) as exc:
        raise CLIError(f"--scheduler: cannot connect to {address!r}: {exc}") from None


def _check_ratios(args: argparse.Namespace) -> None:
    """Every ratio of the grid inside the supported range, before any work."""
    for flag, values, rule, ok in (
        ("--rho-v", args.rho_v_values, f"in [0, {policy.MAX_RHO_V!r}]",
         lambda v: 0 <= v <= policy.MAX_RHO_V),
        ("--rho-l", args.rho_l_values, f"in (1, {policy.MAX_RHO_L:g}]",
         lambda v: 1 < v <= policy.MAX_RHO_L),
    ):
        bad = [v for v in values if not ok(v)]
        if bad:
            raise CLIError(f"{flag}: every value must be {rule}, got {bad[0]!r}")


def run_sweep(args: argparse.Namespace) -> int:
    """Solve a grid of games; write the CSV table and the heatmaps into ``--out``."""
    _check_ratios(args)
    out = prepare_dir(args.out, "--out")
    progress = Progress(2 + len(SWEEP_FIGURE_NAMES), enabled=not args.quiet)
    n_games = len(args.rho_v_values) * len(args.rho_l_values)
    progress.step(f"solving {n_games} games ({args.n_states} states each)")
    with contextlib.ExitStack() as stack:
        client = _dask_client(args.scheduler, stack) if args.scheduler else None
        table = sweep(
            args.rho_v_values,
            args.rho_l_values,
            n_states=args.n_states,
            progress=False if args.quiet else None,
            client=client,
        )
    csv_path = out / "sweep.csv"
    progress.step(f"writing {csv_path.name}")
    with writing(csv_path, "--out"):
        write_csv(table, csv_path)
    written = [csv_path]
    for name, fig in zip(SWEEP_FIGURE_NAMES, sweep_figures(table), strict=True):
        path = out / f"{name}.{args.format}"
        progress.step(f"writing {path.name}")
        try:
            with writing(path, "--out"), atomic_path(path) as tmp:
                fig.savefig(tmp, dpi=150, bbox_inches="tight")
        finally:
            plt.close(fig)
        written.append(path)
    names = table.dtype.names or ()
    print(format_table([{name: float(row[name]) for name in names} for row in table]))
    print()
    for path in written:
        print(f"written: {path}")
    return 0


def run_benchmark(args: argparse.Namespace) -> int:
    """Time the solver and print the table."""
    game = game_from_args(args)
    kwargs: dict[str, Any] = {"game": game}
    for name in ("n_states", "latency_calls", "repeats"):
        if getattr(args, name) is not None:
            kwargs[name] = getattr(args, name)
    print(format_table(table_rows(run_benchmarks(**kwargs))))
    return 0
