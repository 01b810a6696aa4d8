"""Single-state fast path of :mod:`.value` and :mod:`.feedback`: one state, no numpy arrays.

A control loop asks for one state at a time, where numpy's per-call overhead
dominates. These functions repeat the vectorised algorithm with the ``math``
module: the same closed form in the primary region and the same safeguarded
Newton iteration on G(s) in the rotation region (see :mod:`.rotation`), with the
same tolerances (:mod:`ddr_escape.model.policy`). The tests check that both paths
agree to the last few ulps.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from ..model.parameters import unit_game
from ..model.policy import (
    CIRCLE_ULPS,
    EPS,
    NEAR_CIRCLE,
    NEWTON_ITERATIONS,
    NEWTON_ULPS,
    ROTATION_SNAP,
    TRANSITION_TOL,
)
from .compensated import circle_gap_one, product_difference_one
from .rotation import rotation_range

if TYPE_CHECKING:
    from ..model.parameters import GameParameters as Game

__all__ = ["feedback", "play_at", "solve_folded", "wrap"]

TWO_PI = 2.0 * math.pi


def wrap(angle: float) -> float:
    """angle (rad) reduced to [0, 2π), as :func:`ddr_escape.model.frames.wrap_angle`."""
    w = angle % TWO_PI
    return 0.0 if w >= TWO_PI else w


def _residual(game: Game, s: float, r: float, beta: float) -> tuple[float, float]:
    b, vd, vr, k = game.half_axle, game.pursuer_speed, game.evader_speed, game.turn_rate
    cs, sn = math.cos(s), math.sin(s)
    q = min(b * cs / r, 1.0)
    root = math.sqrt(1.0 - q * q)
    tau_s = b * cs / (vr * sn)
    big_r = game.detection_radius - tau_s * (vr * cs - vd)
    g = r * root - big_r - vd * (beta - math.asin(q) - s) / k
    if root == 0.0:
        return g, math.inf
    lean = b * sn / (r * root)
    slope = q * b * sn / root - b * (cs * (1.0 + sn * sn) - game.rho_v) / (sn * sn)
    return g, slope - vd * (lean - 1.0) / k


def solve_folded(game: Game, X: float, Y: float) -> tuple[float, float, float, float, float, bool]:
    """(value, s, rotation time, translation time, φ, primary) of a folded state X, Y >= 0.

    The state must satisfy hypot(X, Y) <= r_d. Solved in the units of
    :func:`ddr_escape.model.parameters.unit_game`, as the vectorised path.
    """
    b, time_unit = game.half_axle, game.half_axle / game.evader_speed
    value, s, rot_t, trans_t, phi, primary = _solve_folded_unit(unit_game(game), X / b, Y / b)
    return value * time_unit, s, rot_t * time_unit, trans_t * time_unit, phi, primary


def _solve_folded_unit(game: Game, X: float, Y: float):
    vr, vd, b, rd = game.evader_speed, game.pursuer_speed, game.half_axle, game.detection_radius
    r = float(np.hypot(X, Y))
    a_coef = (vr - vd) * (vr + vd)
    if r > NEAR_CIRCLE * rd:  # both cancel next to the circle (V_r = 1 here)
        half_b = product_difference_one(Y, rd, vd)
        c = min(circle_gap_one(X, Y, rd), 0.0)
    else:
        half_b = Y * vr - rd * vd
        c = min((r - rd) * (r + rd), 0.0)
    if c == 0.0 and half_b >= 0.0:
        return 0.0, math.atan2(X, Y), 0.0, 0.0, math.atan2(X, Y), True
    disc = math.sqrt(max(half_b * half_b - a_coef * c, 0.0))
    tau = -c / (half_b + disc) if half_b > 0 else (disc - half_b) / a_coef
    reach = rd + tau * vd
    sin_p, cos_p = X / reach, (Y + tau * vr) / reach
    slack = b * cos_p - tau * vr * sin_p
    if (cos_p > game.rho_v and slack >= -TRANSITION_TOL * (b + rd)) or tau == 0.0:
        s = math.atan2(sin_p, cos_p)
        return tau, s, 0.0, tau, s, True
    # rotation region
    s_c, s_d = rotation_range(game)
    beta = math.atan2(X, Y)
    lo = min(max(s_c, math.acos(min(r / b, 1.0))), s_d)
    hi = s_d
    rising = _residual(game, hi, r, beta)[0] >= _residual(game, lo, r, beta)[0]
    s = 0.5 * (lo + hi)
    for _ in range(NEWTON_ITERATIONS):
        g, slope = _residual(game, s, r, beta)
        if g == 0.0:
            break
        if (g < 0) == rising:
            lo = s
        else:
            hi = s
        newton = s - g / slope if math.isfinite(slope) and slope != 0.0 else math.nan
        tiny = NEWTON_ULPS * EPS * abs(s)
        if abs(newton - s) <= tiny or hi - lo <= tiny:
            break
        s = newton if lo < newton < hi else 0.5 * (lo + hi)
    k = game.turn_rate
    cs = math.cos(s)
    T = max((beta - math.asin(min(b * cs / r, 1.0)) - s) / k, 0.0)
    tau_s = b * cs / (vr * math.sin(s))
    if T <= ROTATION_SNAP * EPS * (1.0 + r / b):  # on the transition surface up to rounding
        T = 0.0
    return tau_s + T, s, T, tau_s, s + k * T, False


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
    # np.hypot, as the vectorised path (math.hypot may differ by 1 ulp); a coordinate
    # beyond 2 r_d is far outside, and skipping hypot there keeps huge states from overflowing
    r = math.inf if X > 2.0 * rd or Y > 2.0 * rd else float(np.hypot(X, Y))
    over = r > rd * (1 + CIRCLE_ULPS * EPS)
    if not over:
        if r > rd:  # within rounding outside: onto the circle, as folded.onto_circle
            X, Y = X * (rd / r), Y * (rd / r)
            if float(np.hypot(X, Y)) > rd:
                X = float(np.nextafter(X, 0.0))
        value, s, rot_t, _, phi, primary = solve_folded(game, X, Y)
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
