"""``ddr-escape sweep`` and ``ddr-escape benchmark``: the solution over many games, timed.

:func:`add_sweep` and :func:`add_benchmark` add the subcommands' parsers;
:func:`run_sweep` and :func:`run_benchmark` run them. The heatmaps (matplotlib) are
imported only when a sweep runs, Dask only for ``--scheduler``.
"""

from __future__ import annotations

import argparse
import contextlib
import inspect
import os
from typing import Any

from ..analysis._benchmarking import conditions, load_average, run_benchmarks, table_rows
from ..analysis._sweep import sweep, write_csv
from ..analysis._tables import format_table
from ..model import _policy as policy
from ..model._atomic import atomic_path
from ._args import (
    CLIError,
    add_output_dir_options,
    add_subcommand,
    game_from_args,
    game_parent,
    number_list,
    whole_number,
)
from ._files import prepare_dir, writing
from ._report import Progress

__all__ = ["SWEEP_FIGURE_NAMES", "add_benchmark", "add_sweep", "run_benchmark", "run_sweep"]

SWEEP_FIGURE_NAMES = ("sweep_regions", "sweep_saved_flee", "sweep_saved_straight")
"""File stems of the three heatmaps of :func:`~ddr_escape.viz.sweep_figures`."""


def add_sweep(subparsers: Any) -> argparse.ArgumentParser:
    """Add ``ddr-escape sweep`` to ``subparsers`` and return its parser."""
    p = add_subcommand(
        subparsers,
        "sweep",
        "characterize the solution over (rho_v, rho_l)",
        "Solve the game for every pair of ratios rho_v = V_d/V_r (in [0, 1)) and\n"
        "rho_l = r_d/b (> 1), with V_r = 1 m/s and b = 1 m (so times are in units of\n"
        "b/V_r, s), and write a CSV table (sweep.csv) and heatmaps into DIR.\n"
        "A LIST is A,B,C or START:STOP:COUNT (COUNT evenly spaced values).",
        "  ddr-escape sweep --rho-v 0:0.9:10 --rho-l 1.5,2,4 --out sweep\n",
    )
    p.add_argument(
        "--rho-v",
        dest="rho_v_values",
        type=number_list,
        default=[0.2, 0.4, 0.6, 0.8],
        metavar="LIST",
        help="values of rho_v, dimensionless (default 0.2,0.4,0.6,0.8)",
    )
    p.add_argument(
        "--rho-l",
        dest="rho_l_values",
        type=number_list,
        default=[1.5, 2.0, 4.0],
        metavar="LIST",
        help="values of rho_l, dimensionless (default 1.5,2,4)",
    )
    p.add_argument(
        "--n-states",
        type=whole_number(2, policy.MAX_STATES),
        default=20_000,
        metavar="N",
        help="sample states of the disk per game for the mean/max columns "
        "(default 20000; about 0.03 s per game)",
    )
    p.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="run on a Dask cluster: its scheduler's address, e.g. tcp://127.0.0.1:8786, "
        "or 'local' for a cluster on this machine (needs dask.distributed)",
    )
    add_output_dir_options(p, "ddr-escape-sweep")
    return p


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


def _check_sweep_size(args: argparse.Namespace) -> None:
    """The sweep's work limits (policy.MAX_SWEEP_GAMES, MAX_SWEEP_STATES), before any work."""
    n_v, n_l = len(args.rho_v_values), len(args.rho_l_values)
    if n_v * n_l > policy.MAX_SWEEP_GAMES:
        raise CLIError(f"--rho-v, --rho-l: at most {policy.MAX_SWEEP_GAMES} games (values of "
                       f"rho_v times values of rho_l), got {n_v} x {n_l}")
    if n_v * n_l * args.n_states > policy.MAX_SWEEP_STATES:
        raise CLIError(f"--n-states: at most {policy.MAX_SWEEP_STATES} states in all (games "
                       f"times --n-states), got {n_v * n_l} x {args.n_states}")


def run_sweep(args: argparse.Namespace) -> int:
    """Solve a grid of games; write the CSV table and the heatmaps into ``--out``."""
    import matplotlib.pyplot as plt  # deferred: matplotlib

    from ..viz._sweep_plots import sweep_figures  # deferred: matplotlib

    _check_ratios(args)
    _check_sweep_size(args)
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


def add_benchmark(subparsers: Any) -> argparse.ArgumentParser:
    """Add ``ddr-escape benchmark`` to ``subparsers`` and return its parser."""
    p = add_subcommand(
        subparsers,
        "benchmark",
        "time the solver and print a table",
        "Time the value on many random states of the disk (ns per state) and the\n"
        "one-state calls of a control loop (feedback, realistic_feedback,\n"
        "EvaderController.wheels; microseconds), and print a table: for each row\n"
        "the measured figure, the target, the verdict (meets / misses) and the\n"
        "kernel that ran it. Below the table: the kernel choice, the machine's load\n"
        "and the command that reproduces the run. Progress lines go to stderr.",
        "  ddr-escape benchmark --n-states 100000 --repeats 1\n"
        "  DDR_ESCAPE_KERNEL=numpy ddr-escape benchmark\n",
        parents=[game_parent()],
    )
    p.add_argument(
        "--n-states",
        type=whole_number(100, policy.MAX_STATES),
        metavar="N",
        help="random states for the vectorised value, >= 100 (default 1000000); "
        f"--n-states x --repeats <= {policy.MAX_BENCHMARK_STATES:,}",
    )
    p.add_argument(
        "--latency-calls",
        type=whole_number(1, 1_000_000),
        metavar="N",
        help="calls averaged for each single-state latency (default 2000); "
        f"--latency-calls x --repeats <= {policy.MAX_BENCHMARK_CALLS:,}",
    )
    p.add_argument(
        "--repeats",
        type=whole_number(1, 100),
        metavar="N",
        help="best of N runs (default 3)",
    )
    p.add_argument(
        "--loop-hz",
        type=float,
        metavar="HZ",
        help="also time EvaderController.wheels called at HZ calls per second, as a control "
             "loop does (--latency-calls calls: 2000 at 50 Hz take 40 s)",
    )
    p.add_argument("--quiet", "-q", action="store_true", help="no progress lines on stderr")
    return p


def run_benchmark(args: argparse.Namespace) -> int:
    """Time the solver and print the table, the conditions and the command that reproduces it."""
    game = game_from_args(args)
    kwargs: dict[str, Any] = {"game": game}
    for name in ("n_states", "latency_calls", "repeats"):
        if getattr(args, name) is not None:
            kwargs[name] = getattr(args, name)
    if args.loop_hz is not None:
        if not 0.1 <= args.loop_hz <= 10_000:
            raise CLIError(
                f"--loop-hz must be in [0.1, 10000] calls per second, got {args.loop_hz!r}"
            )
        kwargs["loop_hz"] = args.loop_hz
    # the work limits, blamed on the flags (the library checks them too)
    given = {**{k: p.default for k, p in inspect.signature(run_benchmarks).parameters.items()},
             **kwargs}
    for flag, name, limit in (("--n-states", "n_states", policy.MAX_BENCHMARK_STATES),
                              ("--latency-calls", "latency_calls", policy.MAX_BENCHMARK_CALLS)):
        if given[name] * given["repeats"] > limit:
            raise CLIError(f"{flag}, --repeats: {flag} times --repeats must be <= {limit} "
                           f"(the work limit), got {given[name]} x {given['repeats']}")
    before = conditions()
    progress = Progress(6 + (args.loop_hz is not None), enabled=not args.quiet)
    rows = run_benchmarks(**kwargs, progress=progress.step)
    after = load_average()
    print(format_table(table_rows(rows)))
    print()
    targets = [r for r in rows if r.limit is not None]
    met = sum(r.verdict == "meets" for r in targets)
    print(f"verdict: {met} of {len(targets)} targets met"
          + ("" if met == len(targets) else
             f" (missed: {'; '.join(r.name for r in targets if r.verdict == 'misses')})"))
    kernels = sorted({r.kernel for r in rows})
    print(f"kernel: asked for {before['kernel_choice']} (DDR_ESCAPE_KERNEL); ran "
          f"{' then '.join(kernels) if len(kernels) > 1 else kernels[0]}; numba "
          f"{'installed' if before['numba_installed'] else 'not installed'} (extra fast)")
    cpus = before["cpus"] or 1
    start = before["load_average"]
    if start is None or after is None:
        print(f"load: unknown on this system ({cpus} CPUs)")
    else:
        busy = max(start, after) > 0.75 * cpus
        print(f"load: 1-minute load average {start:.2f} at the start, {after:.2f} at the end, "
              f"on {cpus} CPUs" + ("; the machine was busy, the figures are pessimistic"
                                   if busy else ""))
    n = kwargs.get("n_states", 1_000_000)
    calls = kwargs.get("latency_calls", 2000)
    repeats = kwargs.get("repeats", 3)
    print(f"how: states uniform over the disk (seed 0); measured: wall time (the value with "
          f"its thread pool), CPU: the process's CPU time in the same run; latencies: mean of "
          f"{calls:,} back-to-back calls; best of {repeats} runs")
    flags = ""
    if {k: getattr(game, k) for k in policy.DEFAULT_GAME} != policy.DEFAULT_GAME:
        flags = (f" --evader-speed {game.evader_speed!r} --pursuer-speed {game.pursuer_speed!r}"
                 f" --half-axle {game.half_axle!r} --detection-radius {game.detection_radius!r}")
    if args.loop_hz is not None:
        flags += f" --loop-hz {args.loop_hz:g}"
    print(f"reproduce: DDR_ESCAPE_KERNEL={before['kernel_choice']} ddr-escape benchmark "
          f"--n-states {n} --latency-calls {calls} --repeats {repeats}{flags}")
    return 0
