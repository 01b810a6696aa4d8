"""Convergence of the numerical value of the two-region game (ddr_escape.multi._numerical).

Usage::

    .venv/bin/python benchmarks/bench_multi_value.py [--grid 17 33 65] [--step 1 2 3] [--out DIR]
        [--solves values robot split pure mixed puremixed] [--bounds DIR] [--regions 0.5,2 0.3,2.5]
        [--weights 0.5 0.7] [--mixed-weights 0.6 0.8]
    .venv/bin/python benchmarks/bench_multi_value.py --load DIR [--grid ...] [--step ...]
    .venv/bin/python benchmarks/bench_multi_value.py --plane 41 81 161 321 [--step 1 2]  # N = 1

Game: regions (0.5, 2) and (0.3, 2.5), V_r = b = 1. For each time step Δt = k h / V_r
(``--step k``) and each 4-D grid it runs the solves of ``--solves`` (default all four):

* **scheme alone** (``use_bounds=False``, only the target data): its error against the exact
  value at the interior nodes where the certified bounds agree (the exact slices: the value
  is one region's single-region value there), and how far it lies outside the bounds;
* **with the bounds**, regions informed (``informed="regions"``, the default before issue 24)
  and robot informed (``informed="robot"``): Dirichlet data where the bounds agree, projection
  elsewhere;
* **split** (``informed="split"``): the regions move by half before and half after the robot;
* **mixed** (``informed="mixed"``, w = 0.7: the default pattern, one monotone solve of
  0.7 S_regions + 0.3 S_robot; the library's default time step is Δt = 3 h);
* **puremixed**: the mixed scheme alone (``use_bounds=False``), as "scheme alone".

The blends w T_regions + (1 - w) T_robot of the regions- and robot-informed solutions
(``informed="blend"``, ``weight=w``; w = 0.5 is ``informed="both"``, the mean) are reported
for every ``--weights`` w, from those two solves (no further solve); the self-convergence
lines give the signed mean drift T_h - T_2h.

**Near and away from the jumps.** The self-convergence is also split between the fixed
nodes near a jump of the value and the others: a jump is a pair of axis neighbours of the
finest grid whose values (regions informed, smallest step) differ by more than
``JUMP`` s (about three times the largest difference of the smooth part), and a node is
near one when it lies within ``NEAR`` m (one cell of 17^4) of such a pair in every axis
(a box window). The sets are fixed, so each order is measured on the same nodes.

Self-convergence is measured **on fixed points**: the interior gap nodes of the coarsest grid,
where every finer grid has a node (the grids must be nested, n = 2^k + 1). (Measured on each
coarser grid's own interior nodes, the set moves towards the circles as h falls, and the
order comes out lower than it is.) The reference V_R is the Richardson extrapolation
2 T_h - T_2h of the two finest robot-informed solutions of one step, clipped into the
bounds (that sequence converges at order 1 from one side, see docs/multi.md); the error of
every finest solution is reported against it at the second-finest grid's interior gap nodes.

Interior nodes: inside some region, more than 1.5 cells from both circles and off the box
faces (as in bench_multi_hji.py). Times are CPU seconds of this process (both cores count) and
wall seconds, with the load. ``--bounds DIR`` reads the grid bounds from DIR/value_<n>.npz (a
previous ``--out``) instead of computing them; ``--out DIR`` also caches: a solve stored
there is read, not repeated. With ``--plane`` it prints the N = 1 table: the
2-D scheme alone (regions informed, as in docs/multi.md) against the exact single-region value
(ddr_escape.solution._value) of (0.5, 2).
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

from ddr_escape.analysis._tables import format_table
from ddr_escape.multi import MultiGame
from ddr_escape.multi._numerical import grid_bounds, numerical_value
from ddr_escape.solution._value import value

REGIONS = [(0.5, 2.0), (0.3, 2.5)]
INFORMED = (("values", "regions"), ("robot", "robot"), ("split", "split"),
            ("mixed", "mixed w = 0.7"))
JUMP = 0.4  # s between axis neighbours of the finest grid: a jump of the value
NEAR = 0.33  # m: a fixed node this close to a jump (box window) is "near" it


def half_width(regions) -> float:
    """1.05 max r_i, the box of numerical_value's default margin, m."""
    return 1.05 * max(r for _, r in regions)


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


def bounds_of(mg: MultiGame, n: int, reuse: Path | None) -> tuple[np.ndarray, np.ndarray, float]:
    """The grid bounds (computed, or read from a previous run) and their CPU seconds."""
    if reuse is not None and (reuse / f"value_{n}.npz").exists():
        with np.load(reuse / f"value_{n}.npz") as f:
            return f["lower"], f["upper"], float(f["bounds_cpu"])
    c0 = time.process_time()
    L = half_width(mg.regions)
    lower, upper = grid_bounds(mg, np.linspace(-L, L, n))
    return lower, upper, time.process_time() - c0


SOLVES = {"values": {"informed": "regions"}, "robot": {"informed": "robot"},
          "split": {"informed": "split"}, "pure": {"informed": "regions", "use_bounds": False},
          "mixed": {"informed": "mixed", "weight": 0.7},
          "puremixed": {"informed": "mixed", "weight": 0.7, "use_bounds": False}}
"""The solves of a grid: regions informed, robot informed, split, the regions-informed scheme
alone, mixed (the default pattern), the mixed scheme alone."""
PURE = (("pure", "alone"), ("puremixed", "mixed alone"))


def solve_kwargs(key: str) -> dict:
    """numerical_value's arguments of a solve key; "mixed<w>" is the mixed step of weight w."""
    if key.startswith("mixed") and key != "mixed":
        return {"informed": "mixed", "weight": float(key[5:])}
    return SOLVES[key]


def solve(mg: MultiGame, n: int, k: int, out: Path | None, load: Path | None,
          reuse: Path | None, keys: tuple[str, ...]) -> dict:
    """The solves ``keys`` (or the stored ones) of grid n, time step k, with their times."""
    name = f"value_k{k}_{n}.npz"
    res: dict = {}
    for stored in (load, out):  # --out is a cache too: a stored solve is not repeated
        if stored is not None and (stored / name).exists():
            with np.load(stored / name) as f:
                res = {key: f[key] for key in f.files}
            break
    missing = [key for key in keys if key not in res]
    if not missing:
        return res
    if load is not None:
        raise SystemExit(f"--load: {load / name} lacks {missing}")
    if "lower" in res:
        lower, upper = res["lower"], res["upper"]
    else:
        lower, upper, bounds_cpu = bounds_of(mg, n, reuse)
        L = half_width(mg.regions)
        res.update(axis=np.linspace(-L, L, n), lower=lower, upper=upper,
                   bounds_cpu=bounds_cpu)
    w0 = time.perf_counter()
    for key in missing:
        nv = numerical_value(mg, n, bounds=(lower, upper), step_cells=k, **solve_kwargs(key))
        res[key] = nv.values
        res[f"{key}_cpu"] = nv.metadata["cpu_seconds"]
        res[f"{key}_iterations"] = nv.metadata["iterations"]
    res["wall"] = float(res.get("wall", 0.0)) + time.perf_counter() - w0
    res["peak_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    res["load"] = os.getloadavg()[0]
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        np.savez(out / name, **res)
        if not (out / f"value_{n}.npz").exists():
            np.savez(out / f"value_{n}.npz", lower=lower, upper=upper,
                     bounds_cpu=res["bounds_cpu"])
    return res


def at(sol: dict, key: str, n: int) -> np.ndarray:
    """sol[key] at the nodes of the n-grid (a coarser nested grid); "w<w>": the blend."""
    if key.startswith("w"):
        w = float(key[1:])
        robot = at(sol, "robot", n)
        return robot + w * (at(sol, "values", n) - robot)  # as numerical_value's "blend"
    s = (sol["axis"].size - 1) // (n - 1)
    return sol[key][::s, ::s, ::s, ::s]


def near_jumps(sol: dict, n: int) -> np.ndarray:
    """Nodes of the n-grid within NEAR m (box window) of a jump of sol["values"] (JUMP s)."""
    from scipy import ndimage  # deferred, as in the library

    T = sol["values"]
    jump = np.zeros(T.shape, dtype=bool)
    for ax in range(T.ndim):
        big = np.abs(np.diff(T, axis=ax)) > JUMP
        lo = [slice(None)] * T.ndim
        hi = [slice(None)] * T.ndim
        lo[ax], hi[ax] = slice(0, -1), slice(1, None)
        jump[tuple(lo)] |= big
        jump[tuple(hi)] |= big
    h = sol["axis"][1] - sol["axis"][0]
    cells = int(round(NEAR / h))
    near = ndimage.maximum_filter(jump, size=2 * cells + 1, mode="nearest")
    s = (sol["axis"].size - 1) // (n - 1)
    return near[::s, ::s, ::s, ::s]


def four_d(grids: list[int], steps: list[int], out: Path | None, load: Path | None,
           reuse: Path | None, keys: tuple[str, ...], regions=REGIONS,
           weights: tuple[float, ...] = (0.5,), mixed_weights: tuple[float, ...] = ()) -> None:
    mg = MultiGame(1.0, 1.0, regions)
    grids = sorted(grids)
    for a, b in itertools.pairwise(grids):
        if b - 1 != 2 * (a - 1):
            raise SystemExit(f"--grid must be nested (n = 2^k + 1, each twice the last): {a}, {b}")
    steps = sorted(steps)
    extra = tuple(f"mixed{w:g}" for w in mixed_weights if w != 0.7)  # 0.7 is "mixed"
    keys = tuple(dict.fromkeys(("values", "robot", *keys, *extra)))  # the reference needs both
    sols = {(k, n): solve(mg, n, k, out, load, reuse, keys) for k in steps[::-1] for n in grids}
    informed = [(key, label) for key, label in INFORMED if key in keys]
    informed += [(key, f"mixed w = {key[5:]}") for key in extra]
    informed += [(f"w{w:g}", "mean of both" if w == 0.5 else f"blend w = {w:g}") for w in weights]
    c0 = grids[0]
    first = sols[(steps[0], c0)]
    fixed = interior(first["axis"], mg.radii) & (first["upper"] - first["lower"] > 1e-12)
    rows = []
    for k in steps:
        for n in grids:
            s = sols[(k, n)]
            axis = s["axis"]
            row = {
                "Δt / h": k, "grid": f"{n}^4", "h (m)": f"{axis[1] - axis[0]:.4f}",
                "bounds CPU (s)": f"{float(s['bounds_cpu']):.0f}",
                "load": f"{float(s['load']):.1f}", "peak (MB)": f"{float(s['peak_mb']):.0f}",
            }
            for key, label in informed:
                if f"{key}_cpu" in s:
                    row[f"{label}: iterations, CPU (s)"] = (
                        f"{int(s[f'{key}_iterations'])}, {float(s[f'{key}_cpu']):.0f}")
            for pkey, plabel in PURE:
                if pkey not in keys:
                    continue
                lo, up, pure = s["lower"], s["upper"], s[pkey]
                m = interior(axis, mg.radii)
                gap = up - lo > 1e-12
                err = np.abs(pure - lo)[m & ~gap]
                outside = (np.maximum(lo - pure, 0) + np.maximum(pure - up, 0))[m]
                row[f"{plabel}: iterations, CPU (s)"] = (
                    f"{int(s[f'{pkey}_iterations'])}, {float(s[f'{pkey}_cpu']):.0f}")
                row[f"{plabel}: mean err exact (s)"] = f"{err.mean():.4f}"
                row[f"{plabel}: within bounds ±0.05"] = f"{np.mean(outside <= 0.05):.3f}"
                row[f"{plabel}: within bounds ±0.045"] = f"{np.mean(outside <= 0.045):.3f}"
                row[f"{plabel}: mean outside (s)"] = f"{outside.mean():.4f}"
            if n != c0:
                prev = sols[(k, n // 2 + 1)]
                for key, label in informed:
                    d = np.abs(at(s, key, c0) - at(prev, key, c0))[fixed]
                    row[f"{label}: |T_h - T_2h| (s)"] = f"{d.mean():.4f}"
            rows.append(row)
    print(format_table(rows, markdown=True))
    print(f"\nself-convergence on the {fixed.sum()} interior gap nodes of the {c0}^4 grid")
    near = near_jumps(sols[(steps[0], grids[-1])], c0) & fixed
    parts = (("all", fixed), (f"away from jumps ({(fixed & ~near).sum()})", fixed & ~near),
             (f"near jumps ({near.sum()})", near))
    for k in steps:
        for key, label in informed:
            for part, sel in parts:
                diff = [(at(sols[(k, b)], key, c0) - at(sols[(k, a)], key, c0))[sel]
                        for a, b in itertools.pairwise(grids)]
                d = [np.abs(x).mean() for x in diff]
                orders = ", ".join(f"{math.log2(x / y):.2f}" for x, y in itertools.pairwise(d))
                print(f"  Δt = {k} h, {label}, {part}: mean |T_h - T_2h| "
                      f"{', '.join(f'{x:.4f}' for x in d)} s (signed "
                      f"{', '.join(f'{x.mean():+.4f}' for x in diff)} s); order {orders}")
    if len(grids) < 3:
        return
    # Richardson references at the second-finest grid's interior gap nodes
    fine, mid = grids[-1], grids[-2]
    base = sols[(steps[0], mid)]
    lo, up = base["lower"], base["upper"]
    mask = interior(base["axis"], mg.radii) & (up - lo > 1e-12)
    ref_steps = [k for k in steps if k <= 2] or steps[:1]  # robot-informed order ~1 (docs)
    refs = {k: np.clip(2 * at(sols[(k, fine)], "robot", mid) - sols[(k, mid)]["robot"], lo, up)
            for k in ref_steps}
    for a, b in itertools.combinations(ref_steps, 2):
        print(f"  Richardson references V_R, Δt = {a} h against {b} h: mean |diff| "
              f"{np.abs(refs[a] - refs[b])[mask].mean():.4f} s")
    print(f"\nerror of the {fine}^4 solutions against V_R = clip(2 T_{fine} - T_{mid}) of the "
          f"robot-informed solves, at the {mask.sum()} interior gap nodes of {mid}^4:")
    table = []
    for k in steps:
        for key, label in informed:
            row = {"Δt / h": k, "informed": label}
            for r in ref_steps:
                e = (refs[r] - at(sols[(k, fine)], key, mid))[mask]
                tag = f"V_R(Δt = {r} h)"
                row[f"{tag}: mean |e| (s)"] = f"{np.abs(e).mean():.4f}"
                row[f"{tag}: mean e (s)"] = f"{e.mean():.4f}"
                row[f"{tag}: 95 % (s)"] = f"{np.percentile(np.abs(e), 95):.4f}"
                row[f"{tag}: within 0.05 s"] = f"{np.mean(np.abs(e) <= 0.05):.3f}"
            table.append(row)
    print(format_table(table, markdown=True))
    print(f"\nerror of the {mid}^4 solutions against the same references (same nodes):")
    table = []
    for k in steps:
        for key, label in informed:
            row = {"Δt / h": k, "informed": label}
            for r in ref_steps:
                e = (refs[r] - at(sols[(k, mid)], key, mid))[mask]
                tag = f"V_R(Δt = {r} h)"
                row[f"{tag}: mean |e| (s)"] = f"{np.abs(e).mean():.4f}"
                row[f"{tag}: 95 % (s)"] = f"{np.percentile(np.abs(e), 95):.4f}"
                row[f"{tag}: within 0.05 s"] = f"{np.mean(np.abs(e) <= 0.05):.3f}"
            table.append(row)
    print(format_table(table, markdown=True))


def plane(grids: list[int], steps: list[int]) -> None:
    mg = MultiGame(1.0, 1.0, [REGIONS[0]])
    rows = []
    for k in steps:
        prev = None
        for n in grids:
            c0 = time.process_time()
            nv = numerical_value(mg, n, use_bounds=False, step_cells=k, informed="regions")
            cpu = time.process_time() - c0
            axis = nv.axis
            h = axis[1] - axis[0]
            X, Y = np.meshgrid(axis, axis, indexing="ij")
            m = np.hypot(X, Y) < REGIONS[0][1] - 1.5 * h
            e = (value(mg.games[0], X, Y) - nv.values)[m]
            order = "" if prev is None else f"{math.log2(prev / np.abs(e).mean()):.2f}"
            rows.append({"Δt / h": k, "grid": f"{n}^2", "h (m)": f"{h:.4f}",
                         "CPU (s)": f"{cpu:.2f}", "mean err (s)": f"{np.abs(e).mean():.5f}",
                         "mean signed (s)": f"{e.mean():.5f}",
                         "max err (s)": f"{np.abs(e).max():.4f}", "order": order})
            prev = np.abs(e).mean()
    print(format_table(rows, markdown=True))


def _step(text: str) -> float:
    """A --step value: an int when whole (the cache's file names stay value_k2_65.npz)."""
    k = float(text)
    return int(k) if k.is_integer() else k


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--grid", type=int, nargs="+", default=[17, 33])
    parser.add_argument("--step", type=_step, nargs="+", default=[2],
                        help="time steps Δt = k h / V_r (whole or fractional k)")
    parser.add_argument("--plane", type=int, nargs="+")
    parser.add_argument("--out", type=Path)
    parser.add_argument("--load", type=Path, help="read DIR/value_k<k>_<n>.npz instead of solving")
    parser.add_argument("--bounds", type=Path, help="read the grid bounds from DIR/value_<n>.npz")
    parser.add_argument("--regions", nargs="+", default=[f"{v:g},{r:g}" for v, r in REGIONS],
                        help="the game's regions, speed,radius each (default: the table's game)")
    parser.add_argument("--weights", type=float, nargs="+", default=[0.5],
                        help="blend weights w of the regions-informed solve (0.5: the mean)")
    parser.add_argument("--mixed-weights", type=float, nargs="+", default=[],
                        help="further weights w of the mixed step (one solve each; 0.7 is "
                             "'mixed' of --solves)")
    parser.add_argument("--solves", nargs="+", choices=sorted(SOLVES),
                        default=["values", "robot", "split", "pure"],
                        help="the solves of each grid (values: regions informed)")
    args = parser.parse_args()
    if args.plane:
        plane(args.plane, args.step)
    else:
        regions = [tuple(float(x) for x in r.split(",")) for r in args.regions]
        four_d(args.grid, args.step, args.out, args.load, args.bounds, tuple(args.solves),
               regions, tuple(args.weights), tuple(args.mixed_weights))


if __name__ == "__main__":
    main()
