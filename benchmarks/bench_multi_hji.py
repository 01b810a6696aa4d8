"""Time of the 4-D two-region HJI solve (ddr_escape.multi._hji) and its distance to the bounds.

Usage::

    .venv/bin/python benchmarks/bench_multi_hji.py [--grid 11 15 17] [--out DIR]
    .venv/bin/python benchmarks/bench_multi_hji.py --load DIR/hji_31.npz ...   # no re-solve

For each grid it prints the nodes, the solve time (JIT compilation included), and how far
the solution lies outside the certified bounds at interior nodes (more than 1.5 cells from
both circles, off the box faces). With --out it stores each solution as DIR/hji_<n>.npz.
Progress goes to stderr: a line per grid, and during each solve (a 31^4 solve takes about
10 minutes on 2 cores) the retro-time stepped and the share of nodes reached, every 10 s;
--quiet turns it off.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

from ddr_escape.analysis._tables import format_table
from ddr_escape.multi import MultiGame
from ddr_escape.multi._hji import hji_two_regions, load_solution, save_solution

REGIONS = [(0.5, 2.0), (0.3, 2.5)]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--grid", type=int, nargs="+", default=[11, 15])
    parser.add_argument("--out", type=Path)
    parser.add_argument("--load", type=Path, nargs="+",
                        help="compare stored solutions with the bounds instead of solving")
    parser.add_argument("--quiet", "-q", action="store_true", help="no progress lines on stderr")
    args = parser.parse_args()
    mg = MultiGame(1.0, 1.0, REGIONS)
    rows = []
    items = args.load or args.grid
    start = time.perf_counter()

    def say(message: str) -> None:
        if not args.quiet:
            print(f"{message} ({time.perf_counter() - start:.0f} s)", file=sys.stderr, flush=True)

    shown = [0.0]

    def progress(tau: float, horizon: float, unreached: int, nodes: int) -> None:
        now = time.perf_counter()
        if now - shown[0] >= 10.0 or unreached == 0:
            shown[0] = now
            say(f"      retro-time {tau:.2f} of at most {horizon:.2f} s, "
                f"{1 - unreached / max(nodes, 1):.1%} of the {nodes:,} inner nodes reached")

    for k, item in enumerate(items, 1):
        say(f"[{k}/{len(items)}] {'comparing ' + str(item) if args.load else f'solving {item}^4'}"
            f"{'' if args.load else f' = {item**4:,} nodes'}")
        if args.load:
            sol = load_solution(item)
            n, wall = sol["metadata"]["grid_points"], float("nan")
            if sol["metadata"]["game"] != mg.as_dict():
                raise SystemExit(f"{item}: not a solution of the game {REGIONS}")
        else:
            n = item
            t0 = time.perf_counter()
            sol = hji_two_regions(mg, n, progress=None if args.quiet else progress)
            wall = time.perf_counter() - t0
        axis, v = sol["axis"], sol["values"]
        h = sol["metadata"]["spacing"]
        X1, Y1, X2, Y2 = np.meshgrid(axis, axis, axis, axis, indexing="ij")
        c = np.stack([np.stack([X1, Y1], -1), np.stack([X2, Y2], -1)], axis=-2)
        lo, up = mg.bounds(c)
        d = np.linalg.norm(c, axis=-1)
        near = (np.abs(d - mg.radii) < 1.5 * h).any(axis=-1)
        face = (np.abs(c) >= axis[-1] - 1e-9).any(axis=(-1, -2))
        m = ~near & ~face
        below = np.maximum(lo - v, 0)[m]
        above = np.maximum(v - up, 0)[m]
        rows.append({
            "grid": f"{n}^4", "nodes": n**4, "h (m)": f"{h:.3f}",
            "solve (s)": f"{sol['metadata']['solve_seconds']:.1f}", "total (s)": f"{wall:.1f}",
            "max below lower (s)": f"{below.max():.3f}",
            "max above upper (s)": f"{above.max():.3f}",
            "mean outside (s)": f"{(below + above).mean():.3f}",
            "inside bounds": f"{np.mean((below == 0) & (above == 0)):.2f}",
        })
        if args.out and not args.load:
            args.out.mkdir(parents=True, exist_ok=True)
            save_solution(args.out / f"hji_{n}.npz", sol)
    print(format_table(rows, markdown=True))


if __name__ == "__main__":
    main()
