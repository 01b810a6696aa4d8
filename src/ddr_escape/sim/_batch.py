"""The 0.2 name of :mod:`ddr_escape.sim._arcs` (held controls: exact arcs and their exits)."""

from ._arcs import (
    escape_many,
    escape_one,
    exit_on_line_many,
    gap_many,
    propagate_many,
    propagate_one,
    step_many,
    step_one,
)

__all__ = [
    "escape_many",
    "escape_one",
    "exit_on_line_many",
    "gap_many",
    "propagate_many",
    "propagate_one",
    "step_many",
    "step_one",
]
