"""Benchmark: the characterization sweep of Section VI, locally and on a Dask cluster.

Prints the wall time of :func:`ddr_escape.sweep` over an
n_v x n_l grid of (ρ_v, ρ_l) with a given number of sample states per game, the
time per game, and, with ``--workers N``, the same on a local Dask cluster of N
worker processes (checking that the tables agree).

Usage::

    python benchmarks/bench_sweep.py                         # 10 x 10 grid, 20 000 states
    python benchmarks/bench_sweep.py --grid 20 20 --states 50000 --workers 4

``--workers`` needs ``pip install 'ddr-escape[distributed]'``.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from ddr_escape.analysis._sweep import sweep


def _parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--grid", nargs=2, type=int, default=(10, 10), metavar=("N_V", "N_L"))
    p.add_argument("--states", type=int, default=20_000, help="sample states per game")
    p.add_argument("--workers", type=int, default=0, help="also run on N Dask workers")
    return p.parse_args(argv)


def main(argv: list[str] | None = None) -> None:
    """Run the benchmark and print one line per run."""
    args = _parse_args(argv)
    rvs = np.linspace(0.0, 0.9, args.grid[0])
    rls = np.linspace(1.5, 10.0, args.grid[1])
    games = rvs.size * rls.size
    t0 = time.perf_counter()
    local = sweep(rvs, rls, n_states=args.states, progress=False)
    dt = time.perf_counter() - t0
    per = 1e3 * dt / games
    print(f"local : {games} games x {args.states} states: {dt:.2f} s ({per:.1f} ms/game)")
    if args.workers:
        from dask.distributed import Client, LocalCluster

        with (
            LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True) as cluster,
            Client(cluster) as client,
        ):
            sweep(rvs[:1], rls[:1], n_states=10, client=client)  # warm the workers up
            t0 = time.perf_counter()
            remote = sweep(rvs, rls, n_states=args.states, progress=False, client=client)
            dt = time.perf_counter() - t0
        same = np.array_equal(local, remote)
        print(
            f"dask  : {args.workers} workers: {dt:.2f} s ({1e3 * dt / games:.1f} ms/game), "
            f"same table: {same}"
        )


if __name__ == "__main__":
    main()
