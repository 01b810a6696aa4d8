"""What the command line prints: the error line, numbers, key-value tables, progress lines."""

from __future__ import annotations

import math
import sys
import time
from collections.abc import Sequence
from typing import Any

import numpy as np

from ..analysis._tables import format_number as fmt
from ..model._parameters import GameParameters
from ..model._terminal import usable_part
from ..sim._result import SimulationResult

__all__ = [
    "PROG",
    "Progress",
    "error_line",
    "escaped_text",
    "fmt",
    "game_rows",
    "json_number",
    "key_value_table",
    "phase_durations",
    "usable_part_text",
]

PROG = "ddr-escape"


def error_line(message: str) -> None:
    """Print ``ddr-escape: error: MESSAGE`` on stderr as exactly one line."""
    text = " ".join(str(message).split())
    print(f"{PROG}: error: {text}", file=sys.stderr, flush=True)


def json_number(value: Any) -> float | None:
    """A float for JSON: NaN and infinities become null."""
    value = float(np.asarray(value))
    return value if math.isfinite(value) else None


def key_value_table(rows: Sequence[tuple[str, str]], indent: str = "  ") -> str:
    """Two aligned columns: a name and its value with units."""
    width = max(len(key) for key, _ in rows)
    return "\n".join(f"{indent}{key.ljust(width)}  {val}" for key, val in rows)


class Progress:
    """Progress lines ``[k/N] message (elapsed s)`` on stderr (silent with ``--quiet``)."""

    def __init__(self, total: int, enabled: bool = True) -> None:
        self.total = total
        self.count = 0
        self.enabled = enabled
        self.start = time.perf_counter()

    def step(self, message: str) -> None:
        """Count one step and print it."""
        self.count += 1
        self.total = max(self.total, self.count)
        if self.enabled:
            elapsed = time.perf_counter() - self.start
            print(
                f"[{self.count}/{self.total}] {message} ({elapsed:.1f} s)",
                file=sys.stderr,
                flush=True,
            )

    def note(self, message: str) -> None:
        """Print a line that is not a step."""
        if self.enabled:
            print(f"      {message}", file=sys.stderr, flush=True)

    def figure_callback(self, message: str) -> None:
        """Progress of :func:`ddr_escape.viz.write_paper_figures`.

        "drawing ..." and "computing ..." are steps (that is where the time goes);
        "writing ..." follows its drawing at once and is not shown.
        """
        if message.startswith(("drawing", "computing")):
            self.step(message)
        elif not message.startswith("writing"):
            self.note(message)


def game_rows(game: GameParameters) -> list[tuple[str, str]]:
    """The parameters and ratios of a game, with units."""
    return [
        ("evader speed V_r^max", f"{fmt(game.evader_speed)} m/s"),
        ("pursuer speed V_d^max", f"{fmt(game.pursuer_speed)} m/s"),
        ("half-axle b", f"{fmt(game.half_axle)} m"),
        ("detection radius r_d", f"{fmt(game.detection_radius)} m"),
        ("rho_v = V_d^max / V_r^max", fmt(game.rho_v)),
        ("rho_l = r_d / b", fmt(game.rho_l)),
    ]


def usable_part_text(game: GameParameters) -> str:
    """The usable part as a union of intervals of s, rad."""
    return " U ".join(f"[{a:.6f}, {b:.6f}]" for a, b in usable_part(game)) + " rad"


def escaped_text(game: GameParameters, x: float, y: float) -> str:
    """Why a reduced state (x, y), m, has escaped: outside the disk, or on its usable part."""
    r = math.hypot(x, y)
    rd = game.detection_radius
    if r > rd:
        return (f"the robot is outside the detection region (distance {fmt(r)} m > "
                f"r_d = {fmt(rd)} m)")
    return (f"the robot is on the usable part of the region's boundary (distance {fmt(r)} m, "
            f"|y|/r_d = {fmt(abs(y) / rd)} > rho_v = {fmt(game.rho_v)})")


def phase_durations(game: GameParameters, result: SimulationResult) -> str:
    """'rotation 0.604 s, translation 3.233 s': how long the evader did what during a play.

    Each interval between two samples is labelled by the phase of its first sample
    (``SimulationResult.phases``, read off the controls in force from that
    sample on), so a robot that never turns never shows a rotation, whatever the
    optimal partition's region of its states (``result.regions``).
    """
    times = np.asarray(result.times, dtype=float)
    if times.size < 2:
        return ""
    durations: dict[str, float] = {}
    for label, dt in zip(result.phases[:-1], np.diff(times), strict=True):
        durations[label] = durations.get(label, 0.0) + float(dt)
    return ", ".join(f"{name} {fmt(d, 4)} s" for name, d in durations.items() if d > 0)
