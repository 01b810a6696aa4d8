"""Benchmark: the exact value per state, the rotation solve's evaluations, the feedback latency.

Every path runs in its own fresh interpreter, in alternating rounds on the same seeded
states, so that all of them see the same machine load and the ratios mean something on
a shared machine:

* ``numpy`` and ``compiled``: this checkout's two kernels (``DDR_ESCAPE_KERNEL``);
* ``old``, with ``--compare SRC``: another checkout's ``src`` (for example 0.2.0 before
  the kernels, ``git worktree add /tmp/old15 5ee6060`` and ``--compare /tmp/old15/src``).

Reported: CPU time per state on one thread (``time.process_time``, the pool disabled),
wall time per state with the thread pool, residual evaluations per rotation state, and
the latency of ``feedback`` for one primary and one rotation state (median and p99).

Usage::

    .venv/bin/python benchmarks/bench_value.py [--states 1000000] [--rounds 3]
        [--compare /tmp/old15/src]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import time

GAMES = {
    "paper (ρ_v 0.6, ρ_l 2)": (1.0, 0.6, 1.0, 2.0),
    "ρ_v 0.95 (ρ_l 2)": (1.0, 0.95, 1.0, 2.0),
    "ρ_l 100 (ρ_v 0.6)": (1.0, 0.6, 1.0, 100.0),
}


def worker(params: tuple[float, float, float, float], states: int, repeats: int) -> dict:
    """Measure in this interpreter (whatever ``ddr_escape`` it imports); return numbers."""
    import numpy as np

    import ddr_escape.solution._value as value_module
    from ddr_escape import Game
    from ddr_escape.solution import _rotation as rotation
    from ddr_escape.solution._feedback import feedback

    game = Game(*params)
    rng = np.random.default_rng(0)
    r = game.detection_radius * np.sqrt(rng.uniform(0, 1, states))
    th = rng.uniform(0, 2 * np.pi, states)
    x, y = r * np.sin(th), r * np.cos(th)
    try:
        from ddr_escape.solution import _compiled as compiled
        from ddr_escape.solution import _folded as folded
        compiled.warm(wait=compiled.kernel_choice() == "compiled")
        counts = folded.evaluation_counts
    except ImportError:  # the old checkout: count the residual calls instead
        counts = _count_old_evaluations(rotation)
    value_module.value(game, x[:1000], y[:1000])  # caches (rotation range, table)

    workers = value_module._WORKERS
    value_module._WORKERS = 1
    cpu = min(_cpu(lambda: value_module.value(game, x, y)) for _ in range(repeats))
    value_module._WORKERS = workers
    wall = min(_wall(lambda: value_module.value(game, x, y)) for _ in range(repeats))
    counts(reset=True)
    sol = value_module.solve(game, x[:200_000], y[:200_000])
    counts(reset=True)
    value_module.value(game, x[:200_000], y[:200_000])
    rot_states, evaluations = counts(reset=True)

    lat = {}
    rot = np.nonzero(sol.region == 2)[0]
    for label, (xs, ys) in {"primary": (0.0, 0.5 * game.detection_radius),
                            "rotation": (float(x[rot[0]]), float(y[rot[0]]))}.items():
        feedback(game, xs, ys)
        samples = []
        for _ in range(3000):
            t0 = time.perf_counter_ns()
            feedback(game, xs, ys)
            samples.append(time.perf_counter_ns() - t0)
        samples.sort()
        lat[label] = (samples[len(samples) // 2] / 1e3, samples[int(0.99 * len(samples))] / 1e3)
    return {"cpu_ns": cpu / states * 1e9, "wall_ns": wall / states * 1e9,
            "evals": evaluations / max(rot_states, 1), "rot_frac": rot_states / 200_000,
            "latency": lat}


def _count_old_evaluations(rotation):
    """Wrap the old module's residual functions with counters (its solve calls them)."""
    state = {"states": 0, "evals": 0}
    residual, both, solve = (rotation.rotation_residual, rotation.rotation_residual_and_slope,
                             rotation.solve_rotation)

    def count_residual(s, *args):
        state["evals"] += getattr(s, "size", 1)
        return residual(s, *args)

    def count_both(s, *args):
        state["evals"] += getattr(s, "size", 1)
        return both(s, *args)

    def count_solve(game, lo, hi, r, beta, *args, **kw):
        state["states"] += r.size
        return solve(game, lo, hi, r, beta, *args, **kw)

    rotation.rotation_residual = count_residual
    rotation.rotation_residual_and_slope = count_both
    import ddr_escape.solution._folded as folded_old
    folded_old.solve_rotation = count_solve

    def counts(reset=False):
        out = (state["states"], state["evals"])
        if reset:
            state["states"] = state["evals"] = 0
        return out
    return counts


def _cpu(fn) -> float:
    t0 = time.process_time()
    fn()
    return time.process_time() - t0


def _wall(fn) -> float:
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


def run_path(name: str, src: str | None, params, states: int, repeats: int) -> dict:
    env = dict(os.environ)
    if src:
        env["PYTHONPATH"] = src
    env["DDR_ESCAPE_KERNEL"] = "compiled" if name == "compiled" else "numpy"
    out = subprocess.run(
        [sys.executable, __file__, "--worker", json.dumps([params, states, repeats])],
        check=True, env=env, capture_output=True, text=True)
    return json.loads(out.stdout)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--states", type=int, default=1_000_000)
    parser.add_argument("--rounds", type=int, default=3, help="alternating rounds (best kept)")
    parser.add_argument("--repeats", type=int, default=3, help="timings per round")
    parser.add_argument("--compare", help="another checkout's src directory (the old path)")
    parser.add_argument("--worker", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.worker:
        params, states, repeats = json.loads(args.worker)
        print(json.dumps(worker(tuple(params), states, repeats)))
        return
    paths = {"compiled": None, "numpy": None}
    if args.compare:
        paths = {"old": args.compare, **paths}
    load0 = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"# {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}, "
          f"{args.states:,} states uniform over the disk, best of {args.rounds} rounds; "
          f"load average {load0:.2f} at the start")
    best: dict[tuple[str, str], dict] = {}
    for _ in range(args.rounds):
        for game, params in GAMES.items():
            for name, src in paths.items():
                got = run_path(name, src, params, args.states, args.repeats)
                key = (game, name)
                if key not in best:
                    best[key] = got
                else:
                    for field in ("cpu_ns", "wall_ns"):
                        best[key][field] = min(best[key][field], got[field])
                    for label, (med, p99) in got["latency"].items():
                        old_med, old_p99 = best[key]["latency"][label]
                        best[key]["latency"][label] = (min(med, old_med), min(p99, old_p99))
    base = "old" if args.compare else "numpy"
    print()
    print("| game | path | CPU ns/state, 1 thread | states/s, 1 thread | × vs "
          f"{base} | wall ns/state, {os.cpu_count()} threads | evaluations per rotation state |")
    print("|---|---|---:|---:|---:|---:|---:|")
    for game in GAMES:
        for name in paths:
            got = best[(game, name)]
            ratio = best[(game, base)]["cpu_ns"] / got["cpu_ns"]
            print(f"| {game} | {name} | {got['cpu_ns']:.1f} | {1e9 / got['cpu_ns']:.3g} | "
                  f"{ratio:.2f} | {got['wall_ns']:.1f} | {got['evals']:.2f} |")
    print()
    print("| path | feedback, primary state: median / p99 (µs) | "
          "feedback, rotation state: median / p99 (µs) |")
    print("|---|---:|---:|")
    game = next(iter(GAMES))
    for name in paths:
        lat = best[(game, name)]["latency"]
        print(f"| {name} | {lat['primary'][0]:.2f} / {lat['primary'][1]:.2f} | "
              f"{lat['rotation'][0]:.2f} / {lat['rotation'][1]:.2f} |")
    load1 = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"\n# load average {load1:.2f} at the end, on {os.cpu_count()} CPUs")


if __name__ == "__main__":
    main()
