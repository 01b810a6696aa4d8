"""Benchmark: peak memory of the exact value on many states (issue 7).

Run: ``.venv/bin/python benchmarks/bench_memory.py [--states N] [--game paper]``.

numpy reports its array allocations to ``tracemalloc`` (from every thread), so the
peak traced memory during ``game.value(x, y)``, minus what was traced before the
call (the inputs) and minus the output array, is the extra memory the solver
needs. It is reported in bytes per state; the target is at most 100. value()
works through the input in chunks of 65536 states on a thread pool, so the extra
memory is roughly (workers × chunk × temporaries), independent of N.
"""

from __future__ import annotations

import argparse
import os
import platform
import time
import tracemalloc

import numpy as np

from ddr_escape import Game, feedback
from ddr_escape.solution import _value as value_module

GAMES = {
    "paper": Game.paper(),
    "stationary": Game(1.0, 0.0, 1.0, 4.0),
    "large_l": Game(1.0, 0.5, 0.1, 20.0),
}
TARGET = 100.0  # bytes per state beyond the output


def states(game: Game, n: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """n states uniform by area in the disk of radius 1.1 r_d (some outside)."""
    rng = np.random.default_rng(seed)
    r = 1.1 * game.detection_radius * np.sqrt(rng.uniform(0, 1, n))
    th = rng.uniform(0, 2 * np.pi, n)
    return r * np.sin(th), r * np.cos(th)


CALLS = {
    "value": lambda game, x, y: game.value(x, y),
    "solve": lambda game, x, y: game.solve(x, y),
    "feedback": lambda game, x, y: feedback(game, x, y),
    "region": lambda game, x, y: game.region(x, y),
}


def nbytes(out) -> int:
    if isinstance(out, np.ndarray):
        return out.nbytes
    if isinstance(out, tuple):
        return sum(a.nbytes for a in out)
    return sum(a.nbytes for a in vars(out).values())  # a Solution


def measure(game: Game, n: int, call: str = "value", seed: int = 0) -> dict[str, float]:
    """Peak extra memory (bytes) and wall time of one call on n states."""
    x, y = states(game, n, seed)
    fn = CALLS[call]
    fn(game, x[:1000], y[:1000])  # warm up: rotation_range cache, thread pool imports
    tracemalloc.start()
    try:
        tracemalloc.reset_peak()
        base = tracemalloc.get_traced_memory()[0]
        t0 = time.perf_counter()
        out = fn(game, x, y)
        elapsed = time.perf_counter() - t0
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    extra = peak - base - nbytes(out)
    return {
        "states": n,
        "input_bytes": x.nbytes + y.nbytes,
        "output_bytes": nbytes(out),
        "peak_bytes": peak - base,
        "extra_bytes": extra,
        "extra_per_state": extra / n,
        "seconds": elapsed,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--states", type=int, default=10_000_000)
    parser.add_argument("--game", choices=sorted(GAMES), default=None,
                        help="one game (default: all)")
    parser.add_argument("--call", choices=sorted(CALLS), action="append",
                        help="what to measure (repeatable; default: all four)")
    args = parser.parse_args()
    names = [args.game] if args.game else list(GAMES)
    print(f"# {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
          f"Python {platform.python_version()}, numpy {np.__version__}; "
          f"chunk {value_module._CHUNK}, workers {value_module._WORKERS}; "
          "tracemalloc (time includes its overhead)")
    print("| call | game | states | inputs (MB) | output (MB) | peak beyond inputs (MB) "
          "| extra beyond output (MB) | extra (B/state) | target | time (s) |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    worst = 0.0
    for call, name in ((c, g) for c in (args.call or list(CALLS)) for g in names):
        m = measure(GAMES[name], args.states, call)
        worst = max(worst, m["extra_per_state"])
        mb = 1e-6
        print(f"| {call} | {name} | {m['states']:,} | {m['input_bytes'] * mb:.1f} | "
              f"{m['output_bytes'] * mb:.1f} | {m['peak_bytes'] * mb:.1f} | "
              f"{m['extra_bytes'] * mb:.1f} | {m['extra_per_state']:.2f} | "
              f"<= {TARGET:.0f} | {m['seconds']:.2f} |")
    print(f"\nworst: {worst:.2f} bytes/state beyond the output "
          f"({'meets' if worst <= TARGET else 'MISSES'} the target of {TARGET:.0f})")


if __name__ == "__main__":
    main()
