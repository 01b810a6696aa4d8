"""When a play ends: the escape rule, and the exact first exit from the disk on a segment.

The game ends at the first time the reduced distance reaches r_d on the usable part,
or when the state crosses the circle outward (see :mod:`ddr_escape.sim.simulator`). Under constant
controls the motion is exact (:func:`ddr_escape.model.dynamics.propagate`):
:func:`escape_in_segment` finds the first exit of such a segment in closed form for a
straight translation or a rotation in place, and by a chunked search otherwise.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from ..model.dynamics import propagate
from ..solution.value import value

if TYPE_CHECKING:
    from ..model.parameters import GameParameters as Game

__all__ = ["escape_in_segment", "escaped_at_start", "gap", "on_usable_part", "reduced_of"]


def reduced_of(state: np.ndarray) -> tuple[float, float]:
    """The reduced state (x, y) of eq. (2), m, of a realistic state (scalar, ``math`` only)."""
    xp, yp, xe, ye, th = state
    dx, dy = xp - xe, yp - ye
    s, c = math.sin(th), math.cos(th)
    return dx * s - dy * c, dx * c + dy * s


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


def _first_exit_of_quadratic(game: Game, state: np.ndarray, controls, duration: float):
    """First exit time for a segment on which the pursuer-evader offset moves on a line.

    With the robot translating (ω = 0) or rotating in place (v = 0) and the pursuer on a
    straight line, the offset is d0 + t w and x² + y² - r_d² = |w|² t² + 2 (d0·w) t + c
    is a quadratic: its larger root is the exit, found in closed form (no sampling, so
    even a segment of 1e9 s costs nothing).
    """
    u1, u2, vp, psi = controls
    xp, yp, xe, ye, th = state
    v = 0.5 * (u1 + u2)
    wx = vp * math.cos(psi) - v * math.cos(th)
    wy = vp * math.sin(psi) - v * math.sin(th)
    dx, dy = xp - xe, yp - ye
    a = wx * wx + wy * wy
    half_b = dx * wx + dy * wy
    c = float(gap(game, state))
    if a == 0.0:
        return None
    disc = half_b * half_b - a * c
    if c > 0 and (half_b > 0 or disc < 0):
        # outside (within rounding: the game is over otherwise) and moving out, or along
        # a line that never enters the disk: the crossing was at the start
        return 0.0
    if disc < 0.0:
        return None
    root = math.sqrt(disc)
    t_exit = (root - half_b) / a if half_b <= 0 else -c / (half_b + root)
    if not 0.0 <= t_exit <= duration:
        return 0.0 if 0.0 > t_exit > -1e-15 * (1.0 + duration) else None
    return t_exit


def escape_in_segment(
    game: Game, state: np.ndarray, controls: np.ndarray, duration: float
) -> float | None:
    """First dt in [0, duration] at which the state leaves the disk, or None.

    A straight translation or a rotation in place against a pursuer on a line has
    its exit in closed form (``_first_exit_of_quadratic``). Other arcs are
    sampled finely enough (relative displacement at most r_d/100 and turn at most
    0.05 rad per interval) that only a grazing chord shorter than that could be
    missed, in chunks of _CHUNK samples (memory does not grow with the segment);
    the first sign change of x² + y² - r_d² from <= 0 to > 0 is then located by
    brentq to about 1e-14 time units.
    """
    if duration <= 0:
        return None
    u1, u2, vp, _ = controls
    if u1 == u2 or u1 == -u2:
        return _first_exit_of_quadratic(game, state, controls, duration)
    speed = 0.5 * abs(u1 + u2) + vp
    w = abs(u2 - u1) / (2.0 * game.half_axle)
    h = math.inf
    if speed > 0:
        h = 0.01 * game.detection_radius / speed
    if w > 0:
        h = min(h, 0.05 / w)
    n = 1 if not math.isfinite(h) else max(1, math.ceil(duration / h))
    for start in range(0, n, _CHUNK):
        stop = min(n, start + _CHUNK)
        grid = duration * np.arange(start, stop + 1) / n
        g = gap(game, propagate(game, state, controls, grid))
        if start == 0 and g[0] > 0 and g[1] > g[0]:
            return 0.0  # outside within rounding and moving out: the crossing was at the start
        out = np.nonzero((g[:-1] <= 0) & (g[1:] > 0))[0]
        if out.size:
            k = int(out[0])
            break
    else:
        return None

    def f(dt: float) -> float:
        return float(gap(game, propagate(game, state, controls, dt)))

    a, b = float(grid[k]), float(grid[k + 1])
    if g[k] == 0:
        return a
    from scipy.optimize import brentq  # deferred: scipy.optimize is heavy to import

    unit = game.half_axle / game.evader_speed
    return brentq(f, a, b, xtol=1e-15 * unit, rtol=4 * np.finfo(float).eps, maxiter=200)


_CHUNK = 4096
