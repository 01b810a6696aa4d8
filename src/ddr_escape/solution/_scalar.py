"""Single-state fast path of :mod:`._value` and :mod:`._feedback`: one state, no numpy arrays.

A control loop asks for one state at a time, where numpy's per-call overhead
dominates. These functions run the value's per-state kernel
(:mod:`ddr_escape.solution._kernel`) on Python floats: compiled by numba once that kernel
is ready (:mod:`ddr_escape.solution._compiled`), by CPython until then. It is the
algorithm of the vectorised path, with the same tolerances (:mod:`ddr_escape.model._policy`);
the tests check that both paths agree to the last few ulps.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, NamedTuple

from . import _compiled as compiled
from . import _kernel as kernel
from ._folded import centre_value
from ._guess import game_constants, table_for

if TYPE_CHECKING:
    from ..model._parameters import GameParameters as Game

__all__ = ["OptimalPlay", "feedback", "play_at", "play_full", "wrap"]


class OptimalPlay(NamedTuple):
    """The optimal play at one reduced state, from one solve (:func:`play_full`).

    A tuple, so that positional reads of the 8-tuple of 0.2 keep working.
    """

    value: float
    """V, s: the time to escape under optimal play (0 where the game is over)."""
    region: int
    """The :class:`~ddr_escape.solution.Region` code of the state."""
    u1: float
    """Left wheel speed, m/s."""
    u2: float
    """Right wheel speed, m/s."""
    v1: float
    """Pursuer speed, m/s."""
    v2: float
    """Pursuer heading in the reduced frame, rad in [0, 2π) (eq. 13)."""
    rotation_time: float
    """The rotation in place still to come, s (0 in the primary region)."""
    terminal_angle: float
    """s, rad: where the optimal play leaves the disk (NaN where the game is over)."""

wrap = kernel.wrap
"""angle (rad) reduced to [0, 2π), as :func:`ddr_escape.model.wrap_angle`."""


def play_at(
    game: Game, x: float, y: float, dispersal: str = "upper"
) -> tuple[float, int, float, float, float, float]:
    """(value, region, u1, u2, v1, v2) at one reduced state, in one solve.

    ``value`` in s (0 where the game is over, NaN for non-finite input); ``region`` a
    :class:`~ddr_escape.solution.Region` code (the measure-zero primary side of
    the transition surface counts as primary); the controls as :func:`feedback`.
    """
    return play_full(game, x, y, dispersal)[:6]  # type: ignore[return-value]


def play_full(game: Game, x: float, y: float, dispersal: str = "upper") -> OptimalPlay:
    """:func:`play_at` and the phases, as an :class:`OptimalPlay`: (value, region, u1, u2,
    v1, v2, T, s).

    T is the rotation time still to come (s) and s the terminal angle (rad, NaN where
    the game is over). Runs :func:`ddr_escape.solution._kernel.play_one`, compiled once
    that kernel is ready.
    """
    _, rho, s_c, s_d = game_constants(game)
    play = compiled.play_one()
    if play is None:  # CPython; one state starts midway, as the compiled call does
        table = table_for(game, 1)
        out = OptimalPlay(*kernel.play_one(
            x, y, game.evader_speed, game.pursuer_speed, game.half_axle,
            game.detection_radius, rho, s_c, s_d, dispersal == "upper", table))
    else:  # compiled: passing no array saves more than the table would (_kernel.fold_one)
        out = OptimalPlay(*play(x, y, game.evader_speed, game.pursuer_speed, game.half_axle,
                                game.detection_radius, rho, s_c, s_d, dispersal == "upper",
                                None))
    if x == 0 and y == 0:  # the closed form r_d / (V_r - V_d), as value() gives
        return out._replace(value=centre_value(game))
    return out


def feedback(
    game: Game, x: float, y: float, dispersal: str = "upper"
) -> tuple[float, float, float, float]:
    """(u1, u2, v1, v2) at one reduced state; the scalar twin of ``_feedback.feedback``."""
    return play_full(game, x, y, dispersal)[2:6]  # type: ignore[return-value]
