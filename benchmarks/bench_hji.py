"""Benchmark: HJI grid solver (hj_reachability) against the exact value function.

For each grid size and mode it prints the wall time of ``hji_time_to_escape`` (JIT
compilation included, single call), the wall time of ``Game.value`` on the same
nodes (best of three), their ratio, and the max and mean absolute difference over
the nodes inside the detection disk, also with the nodes within 2.5 grid spacings
of the circle left out (there the value jumps on the non-usable part of the
boundary, which a grid cannot resolve).

Usage::

    python benchmarks/bench_hji.py                      # grids 201 and 401, full mode
    python benchmarks/bench_hji.py --grids 101 201 --modes full symmetric

Needs ``pip install 'ddr-escape[hji]'``.  The paper's Section VII parameters are
used unless overridden.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from ddr_escape import Game
from ddr_escape.verify._hji import hji_time_to_escape


def _parse_args(argv=None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--grids", type=int, nargs="+", default=[201, 401], help="nodes per axis")
    p.add_argument(
        "--modes",
        nargs="+",
        choices=["full", "symmetric"],
        default=["full"],
        help="full square, or the upper half with the mirror symmetry",
    )
    p.add_argument("--evader-speed", type=float, default=1.0, help="V_r in m/s")
    p.add_argument("--pursuer-speed", type=float, default=0.6, help="V_d in m/s")
    p.add_argument("--half-axle", type=float, default=1.0, help="b in m")
    p.add_argument("--detection-radius", type=float, default=2.0, help="r_d in m")
    p.add_argument("--accuracy", default="very_high", help="hj_reachability preset")
    return p.parse_args(argv)


def main(argv=None) -> None:
    args = _parse_args(argv)
    game = Game(args.evader_speed, args.pursuer_speed, args.half_axle, args.detection_radius)
    rd = game.detection_radius
    print(
        f"Vr={game.evader_speed} Vd={game.pursuer_speed} b={game.half_axle} r_d={rd}, "
        f"accuracy={args.accuracy}"
    )
    header = (
        f"{'grid':>9} {'mode':>9} {'hji s':>8} {'exact s':>8} {'ratio':>8} "
        f"{'max err':>9} {'mean err':>9} {'max*':>9} {'mean*':>9}"
    )
    print(header)
    print("-" * len(header))
    for mode in args.modes:
        for n in args.grids:
            if mode == "symmetric" and n % 2 == 0:
                print(f"{n:>4}x{n:<4} {mode:>9}  skipped (needs an odd grid)")
                continue
            t0 = time.perf_counter()
            xs, ys, v = hji_time_to_escape(
                game, n, accuracy=args.accuracy, symmetric=mode == "symmetric"
            )
            t_hji = time.perf_counter() - t0
            x, y = np.meshgrid(xs, ys, indexing="ij")
            t_exact = np.inf
            for _ in range(3):
                t0 = time.perf_counter()
                exact = game.value(x, y)
                t_exact = min(t_exact, time.perf_counter() - t0)
            r = np.hypot(x, y)
            inside = r < rd
            err = np.abs(v - exact)[inside]
            core = (r < rd - 2.5 * (xs[1] - xs[0]))[inside]
            print(
                f"{n:>4}x{n:<4} {mode:>9} {t_hji:8.2f} {t_exact:8.4f} {t_hji / t_exact:8.0f} "
                f"{err.max():9.2e} {err.mean():9.2e} {err[core].max():9.2e} "
                f"{err[core].mean():9.2e}",
                flush=True,
            )
    print("* without the nodes within 2.5 grid spacings of the circle")


if __name__ == "__main__":
    main()
