"""The 0.2 names of the built-in strategies on arrays, now the ``many`` methods of their classes.

Each strategy of :mod:`ddr_escape.sim._strategies` has its many-play call beside its
one-play call; :class:`ManyController` is :class:`~ddr_escape.sim.Pair` (call it
for the clipped controls of M plays). Kept for code written against 0.2.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..model._frames import reduced_rows
from ._pair import Pair
from ._strategies import ChasePursuer, FleeEvader, StationaryPursuer
from ._strategies import optimal_many as optimal_controls

if TYPE_CHECKING:
    from ..model._parameters import GameParameters as Game

__all__ = ["ManyController", "chase_many", "flee_many", "optimal_controls", "reduced_many",
           "stationary_many", "straight_many"]

reduced_many = reduced_rows


def flee_many(game: Game, states: np.ndarray, band: float = 0.01) -> np.ndarray:
    """The ``many`` of :class:`~ddr_escape.sim._strategies.FleeEvader`: wheel speeds (M, 2)."""
    return FleeEvader(game, band).many(0.0, states)


def straight_many(game: Game, y: np.ndarray) -> np.ndarray:
    """The ``straight`` wheel speeds (M, 2) of plays with reduced ``y`` (m)."""
    u = np.where(np.asarray(y) > 0, -game.evader_speed, game.evader_speed)
    return np.column_stack([u, u])


def chase_many(game: Game, states: np.ndarray) -> np.ndarray:
    """The ``many`` of :class:`~ddr_escape.sim._strategies.ChasePursuer`: (M, 2)."""
    return ChasePursuer(game).many(0.0, states)


def stationary_many(game: Game, states: np.ndarray) -> np.ndarray:
    """The ``many`` of :class:`~ddr_escape.sim._strategies.StationaryPursuer`: zeros (M, 2)."""
    return StationaryPursuer(game).many(0.0, states)


class ManyController(Pair):
    """:class:`~ddr_escape.sim.Pair`, called as ``(t, states (M, 5)) -> (M, 4)``."""

    def __call__(self, t: float, states: np.ndarray) -> np.ndarray:  # type: ignore[override]
        return self.many(t, states)



