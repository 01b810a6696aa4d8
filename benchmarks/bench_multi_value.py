"""Convergence of the numerical value of the two-region game (ddr_escape.multi.numerical).

Usage::

    .venv/bin/python benchmarks/bench_multi_value.py [--grid 17 33 65] [--out DIR]
    .venv/bin/python benchmarks/bench_multi_value.py --load DIR --grid 17 33 65   # no re-solve
    .venv/bin/python benchmarks/bench_multi_value.py --plane 41 81 161 321        # N = 1 only

Game: regions (0.5, 2) and (0.3, 2.5), V_r = b = 1. For each 4-D grid it solves twice:

* **scheme alone** (``use_bounds=False``, only the target data): its error against the exact
  value at the interior nodes where the certified bounds agree (the exact slices: the value
  is one region's single-region value there), and how far it lies outside the bounds;
* **with the bounds** (the default: Dirichlet data where they agree, projection elsewhere):
  the self-convergence |T_h - T_2h| at the nodes of the coarser grid (the grids must be
  nested, n = 2^k + 1), its observed order, and the Richardson estimate of the finer grid's
  error, |T_h - T_2h| / (2^p - 1).

Interior nodes: inside some region, more than 1.5 cells from both circles and off the box
faces (as in bench_multi_hji.py). "gap" columns: the interior nodes where the bounds differ.
Times are CPU seconds of this process (both cores count) and wall seconds, with the load.
With ``--plane`` it prints the N = 1 table instead: the 2-D scheme alone against the exact
single-region value (ddr_escape.solution.value) of the game (0.5, 2).
"""

from __future__ import annotations

import argparse
import itertools
import math
import os
import resource
import time
from pathlib import Path

import numpy as np

from ddr_escape.analysis.tables import format_table
from ddr_escape.multi import MultiGame
from ddr_escape.multi.numerical import grid_bounds, numerical_value
from ddr_escape.solution.value import value

REGIONS = [(0.5, 2.0), (0.3, 2.5)]


def interior(axis: np.ndarray, radii: np.ndarray) -> np.ndarray:
    """Interior nodes of the 4-D grid (inside some region, off circles and faces)."""
    h = axis[1] - axis[0]
    X, Y = np.meshgrid(axis, axis, indexing="ij")
    d = np.hypot(X, Y)
    face = (np.abs(X) >= axis[-1] - 1e-9) | (np.abs(Y) >= axis[-1] - 1e-9)
    ok = [~face & (np.abs(d - r) >= 1.5 * h) for r in radii]
    inside = [d <= r for r in radii]
    return (ok[0][:, :, None, None] & ok[1][None, None]) & (
        inside[0][:, :, None, None] | inside[1][None, None]
    )


def solve(mg: MultiGame, n: int, out: Path | None, load: Path | None) -> dict:
    """Both solves (or the stored ones) of grid n, with their times."""
    if load is not None:
        with np.load(load / f"value_{n}.npz") as f:
            return {k: f[k] for k in f.files}
    axis = np.linspace(-2.625, 2.625, n)
    c0, w0 = time.process_time(), time.perf_counter()
    lower, upper = grid_bounds(mg, axis)
    bounds_cpu, bounds_wall = time.process_time() - c0, time.perf_counter() - w0
    nv = numerical_value(mg, n, bounds=(lower, upper))
    pure = numerical_value(mg, n, bounds=(lower, upper), use_bounds=False)
    res = {
        "axis": axis, "values": nv.values, "pure": pure.values, "lower": lower,
        "upper": upper, "bounds_cpu": bounds_cpu, "bounds_wall": bounds_wall,
        "solve_cpu": nv.metadata["cpu_seconds"], "solve_wall": nv.metadata["wall_seconds"],
        "iterations": nv.metadata["iterations"], "pure_iterations": pure.metadata["iterations"],
        "peak_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
        "load": os.getloadavg()[0],
    }
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        np.savez(out / f"value_{n}.npz", **res)
    return res


def four_d(grids: list[int], out: Path | None, load: Path | None) -> None:
    mg = MultiGame(1.0, 1.0, REGIONS)
    sols = {n: solve(mg, n, out, load) for n in grids}
    diffs: dict[int, tuple[float, float, float]] = {}
    for coarse, fine in itertools.pairwise(grids):
        if fine - 1 != 2 * (coarse - 1):
            continue
        a, b = sols[coarse], sols[fine]
        m = interior(a["axis"], mg.radii)
        gap = m & (a["upper"] - a["lower"] > 1e-12)
        d = np.abs(a["values"] - b["values"][::2, ::2, ::2, ::2])
        diffs[coarse] = (float(d[m].mean()), float(d[gap].mean()), float(np.percentile(d[gap], 95)))
    rows = []
    for n in grids:
        s = sols[n]
        axis, lo, up, pure = s["axis"], s["lower"], s["upper"], s["pure"]
        h = axis[1] - axis[0]
        m = interior(axis, mg.radii)
        gap = up - lo > 1e-12
        exact = m & ~gap
        err = np.abs(pure - lo)[exact]
        outside = (np.maximum(lo - pure, 0) + np.maximum(pure - up, 0))[m]
        row = {
            "grid": f"{n}^4", "h (m)": f"{h:.4f}", "iterations": int(s["iterations"]),
            "bounds CPU (s)": f"{float(s['bounds_cpu']):.0f}",
            "solve CPU (s)": f"{float(s['solve_cpu']):.0f}",
            "wall (s)": f"{float(s['bounds_wall']) + float(s['solve_wall']):.0f}",
            "load": f"{float(s['load']):.1f}", "peak (MB)": f"{float(s['peak_mb']):.0f}",
            "alone: mean err exact (s)": f"{err.mean():.4f}",
            "alone: share in bounds ±0.05": f"{np.mean(outside <= 0.05):.3f}",
            "alone: mean outside (s)": f"{outside.mean():.4f}",
            "gap: at upper": f"{np.mean((up - s['values'])[m & gap] <= 1e-9):.2f}",
        }
        if n in diffs:
            row["|T_h - T_h/2| mean (s)"] = f"{diffs[n][0]:.4f}"
            row["gap: mean (s)"] = f"{diffs[n][1]:.4f}"
            row["gap: 95 % (s)"] = f"{diffs[n][2]:.4f}"
        rows.append(row)
    print(format_table(rows, markdown=True))
    keys = [n for n in grids if n in diffs]
    for a, b in itertools.pairwise(keys):
        p_all = math.log2(diffs[a][0] / diffs[b][0])
        p_gap = math.log2(diffs[a][1] / diffs[b][1])
        fine = 2 * b - 1
        print(
            f"order from {a}^4, {b}^4, {fine}^4: {p_all:.2f} (interior), {p_gap:.2f} (gap); "
            f"Richardson error "
            f"of {fine}^4: mean {diffs[b][0] / (2 ** p_all - 1):.4f} s (interior), "
            f"{diffs[b][1] / (2 ** p_gap - 1):.4f} s (gap)"
        )


def plane(grids: list[int]) -> None:
    mg = MultiGame(1.0, 1.0, [REGIONS[0]])
    rows, prev = [], None
    for n in grids:
        c0 = time.process_time()
        nv = numerical_value(mg, n, use_bounds=False)
        cpu = time.process_time() - c0
        axis = nv.axis
        h = axis[1] - axis[0]
        X, Y = np.meshgrid(axis, axis, indexing="ij")
        d = np.hypot(X, Y)
        m = d < REGIONS[0][1] - 1.5 * h
        e = np.abs(nv.values - value(mg.games[0], X, Y))[m]
        order = "" if prev is None else f"{math.log2(prev / e.mean()):.2f}"
        rows.append({"grid": f"{n}^2", "h (m)": f"{h:.4f}", "CPU (s)": f"{cpu:.2f}",
                     "mean err (s)": f"{e.mean():.5f}", "max err (s)": f"{e.max():.4f}",
                     "order": order})
        prev = e.mean()
    print(format_table(rows, markdown=True))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--grid", type=int, nargs="+", default=[17, 33])
    parser.add_argument("--plane", type=int, nargs="+")
    parser.add_argument("--out", type=Path)
    parser.add_argument("--load", type=Path, help="read DIR/value_<n>.npz instead of solving")
    args = parser.parse_args()
    if args.plane:
        plane(args.plane)
    else:
        four_d(args.grid, args.out, args.load)


if __name__ == "__main__":
    main()
