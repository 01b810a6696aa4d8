"""The 0.2 names of the one-play controller and breakpoints, now in :mod:`._pair`.

:class:`Controller` is :class:`~ddr_escape.sim.Pair` (call it for one play's
clipped controls). The integrators themselves are the play engine's
(:mod:`ddr_escape.sim._engine`). Kept for code written against 0.2.
"""

from __future__ import annotations

from ._pair import Pair, breakpoints
from ._strategy import _name_of

__all__ = ["Controller", "breakpoints", "name_of"]

Controller = Pair
"""One play's controls of both strategies, clipped: :class:`~ddr_escape.sim.Pair`."""


def name_of(strategy: object) -> str:
    """A strategy's label: its ``name`` attribute, else its ``__name__`` or its type's."""
    return _name_of(strategy)
