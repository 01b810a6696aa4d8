"""Baselines, Section VI: closed-form escape times of simple evader strategies.

:func:`straight_time` and :func:`flee_time` are the escape times of two simple
evader strategies against the pursuer's best response, :func:`time_saved`
compares them with the value V of optimal play, and :func:`disk_samples` gives
equal-area states of the disk to average over.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from ..model._parameters import GameParameters as Game
from ..model._validation import as_real_array, broadcast
from ..solution._value import value

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

__all__ = ["disk_samples", "flee_time", "straight_time", "time_saved"]


def straight_time(game: Game, x: ArrayLike, y: ArrayLike) -> np.ndarray:
    """Escape time, s, of the evader that translates straight along its heading.

    The evader drives at full speed V_r^max along its current heading: backward
    if the centre of the region is ahead (y > 0), forward if it is behind (y < 0;
    either at y = 0). The time is that of the pursuer's *best response* to this
    open-loop path: the largest exit time any admissible pursuer can force. For a
    straight evader path e(t) the pursuer cannot do better than the distance
    |e(t) - p_0| - V_d t from its start p_0, and heading straight at the exit
    point achieves it (the distance is convex in t), so T is the positive root of

        (V_r² - V_d²) T² + 2 (V_r |y| - r_d V_d) T + (x² + y² - r_d²) = 0,

    the same quadratic as the primary solution (eq. 18): in the primary region
    this strategy is optimal and T = V.

    Parameters
    ----------
    game : Game
    x, y : array_like
        Reduced state, m; broadcast. 0 outside the disk; NaN for non-finite input.

    Returns
    -------
    ndarray
        T, s.
    """
    x, y = broadcast(x=as_real_array("x", x), y=as_real_array("y", y))
    vr, vd, rd = game.evader_speed, game.pursuer_speed, game.detection_radius
    a = vr * vr - vd * vd
    with np.errstate(invalid="ignore"):
        r = np.hypot(x, y)
        half_b = vr * np.abs(y) - rd * vd
        c = (r - rd) * (r + rd)
        disc = np.sqrt(np.maximum(half_b * half_b - a * c, 0.0))
        with np.errstate(divide="ignore"):
            t = np.where(half_b > 0, -c / (half_b + disc), (disc - half_b) / a)
        t = np.where(r >= rd, 0.0, np.maximum(t, 0.0))
    return np.where(np.isfinite(x) & np.isfinite(y), t, np.nan)


def flee_time(game: Game, x: ArrayLike, y: ArrayLike, *, allow_reverse: bool = False) -> np.ndarray:
    """Escape time, s, of the evader that turns its back on the centre and flees.

    The evader rotates in place at full rate V_r^max / b, the shorter way, until
    the region's centre is straight behind it (angle α = π - |β| with
    β = atan2(x, y) the centre's bearing clockwise from the heading, so for
    t_r = α b / V_r), then drives forward at V_r^max. With ``allow_reverse`` it
    instead turns by the smaller of α and π - α, until the centre is straight
    behind or straight ahead, and drives away forward or backward.

    The time is that of the pursuer's *best response* to this open-loop path.
    The evader then moves on the ray from the centre's start p_0 through its own
    start, so the problem is one-dimensional: with q(t) the centre's progress
    along that ray (|q̇| <= V_d), the gap is g(t) = r + V_r (t - t_r)^+ - q(t) and
    the game ends when |g| reaches r_d. The best response runs along the ray at
    full speed; during the rotation it may pass the evader but not by r_d or
    more, so at the end of the rotation the gap is g_r = r - min(V_d t_r, r + r_d)
    and

        T = t_r + (r_d - g_r) / (V_r - V_d),

    which is (r_d - r + V_r t_r) / (V_r - V_d) unless the centre could pass the
    evader by r_d during the rotation (then it stops just short of that; T is the
    supremum). If r = 0 the evader flees at once: T = r_d / (V_r - V_d).

    Parameters
    ----------
    game : Game
    x, y : array_like
        Reduced state, m; broadcast. 0 outside the disk; NaN for non-finite input.
    allow_reverse : bool
        Whether the evader may flee backward (see above). Default False.

    Returns
    -------
    ndarray
        T, s.
    """
    x, y = broadcast(x=as_real_array("x", x), y=as_real_array("y", y))
    vr, vd, rd, b = (
        game.evader_speed,
        game.pursuer_speed,
        game.detection_radius,
        game.half_axle,
    )
    with np.errstate(invalid="ignore"):
        r = np.hypot(x, y)
        alpha = np.pi - np.abs(np.arctan2(x, y))
        if allow_reverse:
            alpha = np.minimum(alpha, np.pi - alpha)
        alpha = np.where(r > 0, alpha, 0.0)
        t_r = alpha * b / vr
        gap = r - np.minimum(vd * t_r, r + rd)
        t = t_r + (rd - gap) / (vr - vd)
        t = np.where(r >= rd, 0.0, t)
    return np.where(np.isfinite(x) & np.isfinite(y), t, np.nan)


def time_saved(game: Game, x: ArrayLike, y: ArrayLike) -> dict[str, np.ndarray]:
    """Time saved by optimal play over the baselines, s, at reduced states (x, y) in m.

    Returns
    -------
    dict
        ``"value"``: V(x, y); ``"flee"``: :func:`flee_time` - V;
        ``"straight"``: :func:`straight_time` - V. Both differences are >= 0: the
        baselines' times are against the pursuer's best response, which is at
        least what the optimal pursuer guarantees against any evader, V.
    """
    v = value(game, x, y)
    return {
        "value": v,
        "flee": flee_time(game, x, y) - v,
        "straight": straight_time(game, x, y) - v,
    }


def disk_samples(game: Game, n_states: int) -> tuple[np.ndarray, np.ndarray]:
    """Equal-area midpoint samples of the half-disk x >= 0, about n_states of them.

    The half-disk is cut into n_r rings of equal area (uniform in r²) and n_β
    sectors (uniform in β, the clockwise angle from +y, over [0, π]), with
    n_β ≈ 2 n_r; each cell contributes its midpoint. Every sample stands for the
    same area, so plain means over them are area means over the disk (all the
    quantities used here are mirror symmetric in x). Deterministic.

    Returns
    -------
    x, y : ndarray
        1-D, m.
    """
    n_states = int(n_states)
    if n_states < 2:
        raise ValueError(f"n_states must be >= 2, got {n_states!r}")
    n_r = max(1, round(math.sqrt(n_states / 2)))
    n_b = max(2, round(n_states / n_r))
    rd = game.detection_radius
    r = rd * np.sqrt((np.arange(n_r) + 0.5) / n_r)
    beta = np.pi * (np.arange(n_b) + 0.5) / n_b
    rr, bb = np.meshgrid(r, beta, indexing="ij")
    return (rr * np.sin(bb)).ravel(), (rr * np.cos(bb)).ravel()
