"""Timing of the exact solution: the numbers behind docs/benchmarks.md.

Measurements only: no test asserts a time. ``ddr-escape benchmark`` prints the table
that :func:`run_benchmarks` returns: for each row the target, the measured figure, the
verdict (``meets`` / ``misses``) and the kernel that ran it; :func:`conditions` says
under which load and with which kernel choice the figures were taken.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..model import _policy as policy
from ..model._parameters import GameParameters as Game
from ..sim._controllers import EvaderController
from ..solution import _compiled as compiled
from ..solution._feedback import feedback, realistic_feedback
from ..solution._value import Region, solve, value
from ._tables import format_number
from ._tables import format_table as _format_table

__all__ = [
    "BenchmarkRow",
    "conditions",
    "format_table",
    "load_average",
    "random_disk_states",
    "run_benchmarks",
    "table_rows",
]

#: The one-state targets: a control-loop call (feedback, controllers), µs.
ONE_STATE_TARGET_US = 50.0
#: The vectorised value: s per 10^6 states.
VALUE_TARGET_S_PER_MILLION = 0.5


@dataclass(frozen=True)
class BenchmarkRow:
    """One measured quantity: ``measured`` in ``unit``, best of the repeats.

    ``limit`` is the target in the same unit (None: no target), ``kernel`` the value
    kernel that ran the row (``numpy`` or ``compiled``, :func:`compiled.status`).
    """

    name: str
    measured: float
    unit: str
    target: str
    limit: float | None = None
    kernel: str = ""
    cpu: float | None = None

    @property
    def verdict(self) -> str:
        """``meets`` if the measured figure is at most the limit, ``misses`` if above it,
        ``no target`` without a limit."""
        if self.limit is None:
            return "no target"
        return "meets" if self.measured <= self.limit else "misses"


def load_average() -> float | None:
    """The 1-minute load average of the machine, or None where the OS does not give it."""
    try:
        return float(os.getloadavg()[0])
    except (AttributeError, OSError):
        return None


def conditions() -> dict[str, object]:
    """What the figures depend on besides the code: the kernel choice and the machine's load.

    ``kernel_choice`` (``DDR_ESCAPE_KERNEL``), ``kernel_active`` (what runs now),
    ``numba_installed``, ``load_average`` (1 min, None if unknown) and ``cpus``.
    """
    status = compiled.status()
    return {
        "kernel_choice": status["choice"],
        "kernel_active": status["active"],
        "numba_installed": status["numba_installed"],
        "load_average": load_average(),
        "cpus": os.cpu_count(),
    }


def _best_time(fn: Callable[[], object], repeats: int) -> tuple[float, float]:
    """(wall, CPU) seconds of the run with the least wall time among ``repeats``.

    CPU time is the process's (all threads): under load it stays near the quiet
    machine's figure while the wall time grows with the time spent waiting for a core.
    """
    best, cpu = np.inf, np.inf
    for _ in range(repeats):
        c0 = time.process_time()
        t0 = time.perf_counter()
        fn()
        wall = time.perf_counter() - t0
        if wall < best:
            best, cpu = wall, time.process_time() - c0
    return best, cpu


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
    progress: Callable[[str], object] | None = None,
    loop_hz: float | None = None,
) -> list[BenchmarkRow]:
    """Time the value on many states and the one-state calls of a control loop.

    Parameters
    ----------
    game : Game, optional
        Default: the paper's Section VII game.
    n_states : int
        States for the vectorised value (uniform over the disk, seed 0).
    latency_calls : int
        Back-to-back calls averaged for each single-state latency.
    repeats : int
        Best of this many runs.
    progress : callable(str), optional
        Called with a line before each row is measured (``ddr-escape benchmark``
        prints them on stderr).
    loop_hz : float, optional
        Also time ``EvaderController.wheels`` as a control loop at this rate calls it:
        ``latency_calls`` calls, one per period (the process sleeps in between, so the
        caches are cold at each call), median per call. Takes ``latency_calls / loop_hz`` s.

    Returns
    -------
    list of BenchmarkRow
        The value per state (wall time, all threads; target 500 ns, that is 0.5 s for
        10^6 states), the full solve per state (no target), the feedback latency of one
        primary and one rotation state, ``realistic_feedback`` and
        ``EvaderController.wheels`` from world poses (target 50 µs each).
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
    n = int(n_states)
    calls = int(latency_calls)

    def say(message: str) -> None:
        if progress is not None:
            progress(message)

    def kernel_now() -> str:
        return str(compiled.status()["active"])

    x, y = random_disk_states(game, n)
    value(game, x[:10], y[:10])  # warm the cached rotation range
    say(f"timing the value on {n:,} states, best of {repeats}")
    t_value, c_value = _best_time(lambda: value(game, x, y), repeats)
    rows = [BenchmarkRow(f"value on {n:,} states, per state", t_value / n * 1e9, "ns",
                         f"<= {VALUE_TARGET_S_PER_MILLION:g} s for 10^6 states",
                         VALUE_TARGET_S_PER_MILLION * 1e3, kernel_now(), c_value / n * 1e9)]
    say(f"timing solve (all outputs) on {n:,} states, best of {repeats}")
    t_solve, c_solve = _best_time(lambda: solve(game, x, y), repeats)
    rows.append(BenchmarkRow(f"solve (all outputs) on {n:,} states, per state",
                             t_solve / n * 1e9, "ns", "", None, kernel_now(), c_solve / n * 1e9))
    xs, ys = random_disk_states(game, 2000, seed=1)
    sol = solve(game, xs, ys)
    cases = [("primary", 0.0, 0.0)]  # the origin is always primary
    rot = np.nonzero(sol.region == Region.ROTATION)[0]
    if rot.size:
        cases.append(("rotation", float(xs[rot[0]]), float(ys[rot[0]])))
    target = f"<= {ONE_STATE_TARGET_US:g} µs"

    def latency(label: str, one: Callable[[], object]) -> None:
        say(f"timing {label}: {calls:,} calls, best of {repeats}")

        def loop() -> None:
            for _ in range(calls):
                one()

        t, c = _best_time(loop, repeats)
        rows.append(BenchmarkRow(label, t / calls * 1e6, "µs", target, ONE_STATE_TARGET_US,
                                 kernel_now(), c / calls * 1e6))

    for label, xc, yc in cases:
        latency(f"feedback latency, one {label} state",
                lambda xc=xc, yc=yc: feedback(game, xc, yc))
    latency("realistic_feedback latency (world poses)",
            lambda: realistic_feedback(game, 1.0, 2.0, 0.3, 0.1, 0.7))
    controller = EvaderController(game)
    latency("EvaderController.wheels (world poses)",
            lambda: controller.wheels((1.0, 2.0), (0.3, 0.1, 0.7)))
    if loop_hz is not None:
        if not loop_hz > 0:
            raise ValueError(f"loop_hz must be > 0, got {loop_hz!r}")
        label = f"EvaderController.wheels in a {loop_hz:g} Hz loop, median"
        say(f"timing {label}: {calls:,} calls, {calls / loop_hz:.0f} s")
        period = 1.0 / loop_hz
        walls, cpus = [], []
        next_call = time.perf_counter()
        for _ in range(calls):
            next_call += period
            c0 = time.process_time()
            t0 = time.perf_counter()
            controller.wheels((1.0, 2.0), (0.3, 0.1, 0.7))
            walls.append(time.perf_counter() - t0)
            cpus.append(time.process_time() - c0)
            time.sleep(max(0.0, next_call - time.perf_counter()))
        rows.append(BenchmarkRow(label, float(np.median(walls)) * 1e6, "µs", target,
                                 ONE_STATE_TARGET_US, kernel_now(),
                                 float(np.median(cpus)) * 1e6))
    return rows


def table_rows(rows: list[BenchmarkRow]) -> list[dict[str, str]]:
    """Benchmark rows as table rows: quantity, measured (wall, with its unit), target, verdict,
    kernel, CPU time (with its unit)."""
    return [
        {"quantity": r.name, "measured": f"{format_number(r.measured, 4)} {r.unit}",
         "target": r.target or "–", "verdict": r.verdict,
         "kernel": r.kernel or "–",
         "CPU": "–" if r.cpu is None else f"{format_number(r.cpu, 4)} {r.unit}"}
        for r in rows
    ]


def format_table(rows: list[BenchmarkRow], *, markdown: bool = True) -> str:
    """A table of benchmark rows (Markdown by default, for docs/benchmarks.md)."""
    return _format_table(table_rows(rows), markdown=markdown)
