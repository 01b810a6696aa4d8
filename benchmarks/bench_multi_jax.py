"""CPU time of the numerical value's jax backend against the numpy solve (ddr_escape.multi).

Usage::

    .venv/bin/python benchmarks/bench_multi_jax.py [--grid 17 33]

Game: regions (0.5, 2) and (0.3, 2.5), V_r = b = 1, the default scheme (mixed, Δt = 3 h,
with the bounds). The certified bounds are computed once per grid and passed to every
solve, so the times are of the solve (set-up of the edges and the iteration). For each grid:
the numpy solve, the first jax solve (tracing and XLA compile included) and a second one
(compiled), in the same process, CPU time (time.process_time, all threads) and wall time;
the largest node difference to the numpy solve and both iteration counts. jax runs on the
device it picks (printed).
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from ddr_escape.multi import MultiGame
from ddr_escape.multi._numerical import grid_bounds, numerical_value

GAME = MultiGame(1.0, 1.0, [(0.5, 2.0), (0.3, 2.5)])


def timed(n: int, bounds: tuple, backend: str):
    cpu, wall = time.process_time(), time.perf_counter()
    out = numerical_value(GAME, n, bounds=bounds, backend=backend)
    return out, time.process_time() - cpu, time.perf_counter() - wall


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--grid", type=int, nargs="+", default=[17, 33])
    args = parser.parse_args()
    import jax  # deferred: the hji extra, only for this benchmark

    print(f"jax {jax.__version__} on {jax.devices()}")
    for n in args.grid:
        half = float(np.max(GAME.radii)) * 1.05
        bounds = grid_bounds(GAME, np.linspace(-half, half, n))
        ref, cpu, wall = timed(n, bounds, "numpy")
        print(f"{n}^4 numpy: {cpu:.2f} CPU s, {wall:.2f} wall s, "
              f"{ref.metadata['iterations']} iterations")
        for label in ("jax (first: compile)", "jax (compiled)"):
            out, cpu, wall = timed(n, bounds, "jax")
            diff = float(np.max(np.abs(out.values - ref.values)))
            print(f"{n}^4 {label}: {cpu:.2f} CPU s, {wall:.2f} wall s, "
                  f"{out.metadata['iterations']} iterations, max |T_jax - T_numpy| = {diff:.1e} s")


if __name__ == "__main__":
    main()
