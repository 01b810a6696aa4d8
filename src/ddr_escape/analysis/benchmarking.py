"""Timing of the exact solution: the numbers behind docs/benchmarks.md.

Measurements only: no test asserts a time. ``benchmarks/bench_value.py`` and
``ddr-escape benchmark`` print the table that :func:`run_benchmarks` returns.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..model import policy
from ..model.parameters import GameParameters as Game
from ..solution.feedback import feedback, realistic_feedback
from ..solution.value import Region, solve, value
from .tables import format_number
from .tables import format_table as _format_table

__all__ = ["BenchmarkRow", "format_table", "random_disk_states", "run_benchmarks", "table_rows"]


@dataclass(frozen=True)
class BenchmarkRow:
    """One measured quantity: ``measured`` in ``unit``, best of the repeats."""

    name: str
    measured: float
    unit: str
    target: str


def _best_time(fn: Callable[[], object], repeats: int) -> float:
    best = np.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def random_disk_states(game: Game, n: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """n reduced states uniform over the disk of radius r_d (m)."""
    rng = np.random.default_rng(seed)
    r = game.detection_radius * np.sqrt(rng.uniform(0, 1, n))
    th = rng.uniform(0, 2 * np.pi, n)
    return r * np.sin(th), r * np.cos(th)


def run_benchmarks(
    game: Game | None = None,
    n_states: int = 1_000_000,
    latency_calls: int = 2000,
    repeats: int = 3,
) -> list[BenchmarkRow]:
    """Time the value on many states and the feedback latency for one state.

    Parameters
    ----------
    game : Game, optional
        Default: the paper's Section VII game.
    n_states : int
        States for the vectorised value (uniform over the disk).
    latency_calls : int
        Calls averaged for each single-state latency.
    repeats : int
        Best of this many runs.
    """
    if int(n_states) < 1:
        raise ValueError(f"n_states must be >= 1, got {n_states!r}")
    if int(latency_calls) < 1:
        raise ValueError(f"latency_calls must be >= 1, got {latency_calls!r}")
    if int(repeats) < 1:
        raise ValueError(f"repeats must be >= 1, got {repeats!r}")
    if int(n_states) * int(repeats) > policy.MAX_BENCHMARK_STATES:
        raise ValueError(f"n_states x repeats must be <= {policy.MAX_BENCHMARK_STATES} (the work "
                         f"limit), got {int(n_states)} x {int(repeats)}")
    if int(latency_calls) * int(repeats) > policy.MAX_BENCHMARK_CALLS:
        raise ValueError(f"latency_calls x repeats must be <= {policy.MAX_BENCHMARK_CALLS} (the "
                         f"work limit), got {int(latency_calls)} x {int(repeats)}")
    game = Game.paper() if game is None else game
    x, y = random_disk_states(game, int(n_states))
    value(game, x[:10], y[:10])  # warm the cached rotation range
    t_value = _best_time(lambda: value(game, x, y), repeats)
    t_solve = _best_time(lambda: solve(game, x, y), repeats)
    rows = [
        BenchmarkRow(f"value on {n_states:,} states", t_value, "s", "<= 0.5 s for 10^6"),
        BenchmarkRow(f"solve (all outputs) on {n_states:,} states", t_solve, "s", ""),
        BenchmarkRow("value per state", t_value / n_states * 1e9, "ns", ""),
    ]
    xs, ys = random_disk_states(game, 2000, seed=1)
    sol = solve(game, xs, ys)
    cases = [("primary", 0.0, 0.0)]  # the origin is always primary
    rot = np.nonzero(sol.region == Region.ROTATION)[0]
    if rot.size:
        cases.append(("rotation", float(xs[rot[0]]), float(ys[rot[0]])))
    for label, xs, ys in cases:
        def call(xs=xs, ys=ys):
            for _ in range(int(latency_calls)):
                feedback(game, xs, ys)

        t = _best_time(call, repeats) / int(latency_calls)
        rows.append(BenchmarkRow(f"feedback latency, one {label} state", t * 1e6, "µs", "<= 50 µs"))

    def call_world():
        for _ in range(int(latency_calls)):
            realistic_feedback(game, 1.0, 2.0, 0.3, 0.1, 0.7)

    t = _best_time(call_world, repeats) / int(latency_calls)
    rows.append(BenchmarkRow("realistic_feedback latency (world poses)", t * 1e6, "µs", "<= 50 µs"))
    return rows


def table_rows(rows: list[BenchmarkRow]) -> list[dict[str, str]]:
    """Benchmark rows as table rows: quantity, measured (with its unit), target."""
    return [
        {"quantity": r.name, "measured": f"{format_number(r.measured, 4)} {r.unit}",
         "target": r.target}
        for r in rows
    ]


def format_table(rows: list[BenchmarkRow], *, markdown: bool = True) -> str:
    """A table of benchmark rows (Markdown by default, for docs/benchmarks.md)."""
    return _format_table(table_rows(rows), markdown=markdown)
