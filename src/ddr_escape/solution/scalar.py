"""Single-state fast path of :mod:`.value` and :mod:`.feedback`: one state, no numpy arrays.

A control loop asks for one state at a time, where numpy's per-call overhead
dominates. These functions run the value's per-state kernel (:mod:`.kernel`) on Python
floats: compiled by numba once that kernel is ready (:mod:`.compiled`), by CPython until
then. It is the algorithm of the vectorised path, with the same tolerances
(:mod:`ddr_escape.model.policy`); the tests check that both paths agree to the last
few ulps.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from ..model.policy import CIRCLE_ULPS, EPS
from . import compiled, kernel
from .guess import game_constants

if TYPE_CHECKING:
    from ..model.parameters import GameParameters as Game

__all__ = ["feedback", "play_at", "solve_folded", "wrap"]

TWO_PI = 2.0 * math.pi


def wrap(angle: float) -> float:
    """angle (rad) reduced to [0, 2π), as :func:`ddr_escape.model.frames.wrap_angle`."""
    w = angle % TWO_PI
    return 0.0 if w >= TWO_PI else w


def solve_folded(game: Game, X: float, Y: float, r: float | None = None):
    """(value, s, rotation time, translation time, φ, primary) of a folded state X, Y >= 0.

    The state must satisfy r = √(X² + Y²) <= r_d. Solved by
    :func:`ddr_escape.solution.kernel.fold_one` (compiled, if that kernel is ready) in
    the units of :func:`ddr_escape.model.parameters.unit_game`, as the vectorised path.
    """
    b, time_unit = game.half_axle, game.half_axle / game.evader_speed
    rd, rho, s_c, s_d, table = game_constants(game)
    fold = compiled.fold_one() or kernel.fold_one
    r = kernel.radius(X, Y) if r is None else r
    value, s, rot_t, trans_t, _, flags, _ = fold(X / b, Y / b, r / b, rd, rho, s_c, s_d, table)
    return (value * time_unit, s, rot_t * time_unit, trans_t * time_unit, s + rot_t,
            bool(flags & 1))


def play_at(
    game: Game, x: float, y: float, dispersal: str = "upper"
) -> tuple[float, int, float, float, float, float]:
    """(value, region, u1, u2, v1, v2) at one reduced state, in one solve.

    ``value`` in s (0 where the game is over, NaN for non-finite input); ``region`` a
    :class:`~ddr_escape.solution.value.Region` code (the measure-zero primary side of
    the transition surface counts as primary); the controls as :func:`feedback`.
    """
    vr, vd, rd = game.evader_speed, game.pursuer_speed, game.detection_radius
    if not (math.isfinite(x) and math.isfinite(y)):
        return math.nan, -1, math.nan, math.nan, math.nan, math.nan
    X, Y = abs(x), abs(y)
    # the radius as the vectorised path computes it; a coordinate beyond 2 r_d is far
    # outside, and skipping the radius there keeps huge states from overflowing
    r = math.inf if X > 2.0 * rd or Y > 2.0 * rd else kernel.radius(X, Y)
    over = r > rd * (1 + CIRCLE_ULPS * EPS)
    if not over:
        if r > rd:  # within rounding outside: onto the circle, as folded.onto_circle
            X, Y, r = kernel.onto_circle_one(X, Y, r, rd)
        value, s, rot_t, _, phi, primary = solve_folded(game, X, Y, r)
        over = value <= 0.0
    if over:
        u = -vr if y > 0 else vr
        return 0.0, 0, u, u, vd, wrap(math.atan2(-x, -y))
    region = 4 if y == 0.0 else (1 if primary else (2 if rot_t > 0 else 3))
    sx = -1.0 if x < 0 else 1.0
    if dispersal == "upper":
        sy = -1.0 if y < 0 else 1.0
    else:
        sy = 1.0 if y > 0 else -1.0
    s_un = math.atan2(sx * math.sin(s), sy * math.cos(s))
    v2 = wrap(math.atan2(sx * math.sin(phi), sy * math.cos(phi)) + math.pi)
    if rot_t > 0:
        w = -game.turn_rate * math.copysign(1.0, math.sin(2 * s_un))
        return value, region, -w * game.half_axle, w * game.half_axle, vd, v2
    u = -math.copysign(vr, math.cos(s_un))
    return value, region, u, u, vd, v2


def feedback(
    game: Game, x: float, y: float, dispersal: str = "upper"
) -> tuple[float, float, float, float]:
    """(u1, u2, v1, v2) at one reduced state; the scalar twin of ``feedback.feedback``."""
    return play_at(game, x, y, dispersal)[2:]  # type: ignore[return-value]
