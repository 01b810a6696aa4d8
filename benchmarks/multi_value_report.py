"""The numerical value at the standard configurations, and a slice figure beside the bounds.

Usage::

    .venv/bin/python benchmarks/multi_value_report.py [--grid 65] [--store DIR] [--out docs/multi]

Solves (or, with ``--store DIR``, reads and writes DIR/<game>_<n>.npz) the numerical value
(ddr_escape.multi._numerical) of two games on the same grid: two identical regions (0.5, 2)
and regions of different speeds (0.5, 2), (0.3, 2.5), V_r = b = 1. It prints V with its
error bar, [max(lower, V - e), min(upper, V + e)] for the stated error e, and the certified
bounds, at centres `separation` m apart with the robot at their midpoint: side by side (on
the x axis) and one ahead of the other (on the y axis). Three regions in a triangle are
beyond the 4-D grid: their row holds the bounds only. The figure is a slice with region 2
fixed (default (0, -1.5) m, behind the robot): lower bound, numerical value, upper bound.
"""

from __future__ import annotations

import argparse
import math
import time
from pathlib import Path

import numpy as np

from ddr_escape.analysis._tables import format_table
from ddr_escape.multi import MultiGame
from ddr_escape.multi._figures import save, slice_figure
from ddr_escape.multi._numerical import load_numerical, numerical_value

GAMES = {
    "(0.5, 2) x 2": MultiGame(1.0, 1.0, [(0.5, 2.0)] * 2),
    "(0.5, 2), (0.3, 2.5)": MultiGame(1.0, 1.0, [(0.5, 2.0), (0.3, 2.5)]),
}
TRIANGLE = MultiGame(1.0, 1.0, [(0.5, 2.0)] * 3)
SEPARATIONS = (0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 3.5)


def solution(name: str, game: MultiGame, n: int, store: Path | None):
    path = None if store is None else store / f"{name.replace(' ', '')}_{n}.npz"
    if path is not None and path.exists():
        return load_numerical(game, path)
    nv = numerical_value(game, n)
    if path is not None:
        store.mkdir(parents=True, exist_ok=True)
        nv.save(path)
    return nv


def fmt(x: float) -> str:
    return f"{x:.3f}"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--grid", type=int, default=None)
    parser.add_argument("--store", type=Path)
    parser.add_argument("--out", type=Path, default=Path("docs/multi"))
    parser.add_argument("--second", type=float, nargs=2, default=[0.0, -1.5],
                        help="region 2's fixed centre in the slice figure, m")
    args = parser.parse_args()
    t0 = time.process_time()
    rows = []
    sols = {}
    for name, game in GAMES.items():
        nv = sols[name] = solution(name, game, args.grid, args.store)
        for placement in ("side by side", "ahead / behind"):
            for s in SEPARATIONS:
                if placement == "side by side":
                    c = np.array([[-s / 2, 0.0], [s / 2, 0.0]])
                else:
                    c = np.array([[0.0, s / 2], [0.0, -s / 2]])
                lo, up = (float(v) for v in game.bounds(c))
                v = float(nv.value(c))
                e = nv.error
                rows.append({
                    "game": name, "placement": placement, "separation (m)": s,
                    "lower (s)": fmt(lo), "V (s)": fmt(v),
                    "error bar (s)": f"[{fmt(max(lo, v - e))}, {fmt(min(up, v + e))}]",
                    "upper (s)": fmt(up), "gap (s)": fmt(up - lo),
                })
    for s in SEPARATIONS[:-1]:  # at 3.5 m the robot is outside all three
        rad = s / math.sqrt(3.0)
        ang = np.deg2rad([0.0, 120.0, 240.0])
        c = np.stack([rad * np.sin(ang), rad * np.cos(ang)], axis=-1)
        lo, up = (float(v) for v in TRIANGLE.bounds(c))
        rows.append({
            "game": "(0.5, 2) x 3", "placement": "triangle", "separation (m)": s,
            "lower (s)": fmt(lo), "V (s)": "(6-D)", "error bar (s)": f"[{fmt(lo)}, {fmt(up)}]",
            "upper (s)": fmt(up), "gap (s)": fmt(up - lo),
        })
    print(format_table(rows, markdown=True))
    nv = sols["(0.5, 2), (0.3, 2.5)"]
    args.out.mkdir(parents=True, exist_ok=True)
    fig = slice_figure(nv.game, args.second, hji=nv,
                       label=f"numerical value ({nv.axis.size}^4, ± {nv.error:.3f} s)")
    save(fig, args.out / "value_slice.png")
    print(f"\ngrid {nv.axis.size}^4, stated error {nv.error:.4f} s; "
          f"{time.process_time() - t0:.0f} CPU s")


if __name__ == "__main__":
    main()
