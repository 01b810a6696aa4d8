"""When a play ends: the escape rule, and the exact first exit from the disk on a segment.

The game ends at the first time the reduced distance reaches r_d on the usable part,
or when the state crosses the circle outward (see :mod:`ddr_escape.sim._simulator`). Under constant
controls the motion is exact (:mod:`._arcs`): :func:`escape_in_segment` finds the
first exit of such a segment by the rule of :func:`ddr_escape.sim.escape_many`.
In continuous time the escape is refined on the integrator's steps (:mod:`._events`).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from ..model._frames import reduced_one
from ..solution._value import value
from ._arcs import escape_many

if TYPE_CHECKING:
    from ..model._parameters import GameParameters as Game

__all__ = ["escape_in_segment", "escaped_at_start", "gap", "on_usable_part", "reduced_of"]


reduced_of = reduced_one
"""(x, y) of eq. (2) of one realistic state (:func:`ddr_escape.model._frames.reduced_one`)."""


def gap(game: Game, states: np.ndarray) -> np.ndarray:
    """x² + y² - r_d² (m²) of realistic states: < 0 inside the detection disk."""
    states = np.asarray(states, dtype=float)
    d2 = (states[..., 0] - states[..., 2]) ** 2 + (states[..., 1] - states[..., 3]) ** 2
    return d2 - game.detection_radius**2


def on_usable_part(game: Game, state: np.ndarray) -> bool:
    x, y = reduced_of(state)
    return abs(y) > game.rho_v * math.hypot(x, y)


def escaped_at_start(game: Game, state: np.ndarray) -> bool:
    """Over before it starts: the same rule as ``game.value`` (V = 0), so that states
    within rounding of the non-usable arc are still in play."""
    return not float(value(game, *reduced_of(state))) > 0


def escape_in_segment(
    game: Game, state: np.ndarray, controls: np.ndarray, duration: float
) -> float | None:
    """First dt in [0, duration] (s) at which held ``controls`` take ``state`` out, or None.

    One row of :func:`ddr_escape.sim.escape_many`, the one exit rule of held
    controls (closed form on a translation or a rotation in place, a bracket refined by
    Newton's method on other arcs).
    """
    if duration <= 0:
        return None
    hit = float(escape_many(game, np.asarray(state, dtype=float)[None, :],
                            np.asarray(controls, dtype=float)[None, :], duration)[0])
    return None if math.isnan(hit) else hit
