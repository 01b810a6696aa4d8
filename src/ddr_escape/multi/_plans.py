"""Two-turn open-loop plans: turn, straight, turn, straight, and their guaranteed escape time.

A larger plan class than the upper bound's "turn, then drive straight" (:mod:`._bounds`):

1. turn in place by α1 (|α1| b / V_r s), then drive for s1 seconds at V_r, forward
   (d1 = +1) or backward (d1 = -1) along the heading α1;
2. turn in place by α2 (relative, |α2| b / V_r s), then drive at V_r in direction d2 along
   the heading α1 + α2, until escaped.

The guarantee is that of the one-turn plans (docs/multi.md, "Two-turn plans"): region i
may be anywhere in the disc of radius V_i t around its start, so the plan has surely
escaped once its robot is farther than r_i + V_i t from every p_i. During a turn the robot
stands still while every disc grows, so the plan escapes on one of its two straight runs;
on each run the condition for region i is one quadratic in the time on the run.
:func:`two_turn_times` is that closed form, and :class:`TwoTurnPlanEvader` plays a plan in
:func:`ddr_escape.multi.play`. The search in ``benchmarks/multi_plan_classes.py``
found no two-turn plan better than the best one-turn plan on the standard games.

Angles are the paper's: clockwise from the robot's initial heading +y.
"""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["TwoTurnPlanEvader", "two_turn_times"]


def _first_free(A, B, C, n: int) -> np.ndarray:
    """The smallest σ >= 0 outside every interval {A σ² - 2 B σ + C <= 0}; arrays (..., N).

    As :func:`ddr_escape.multi.plan_times`: start at the largest right end of the
    intervals that contain 0, then jump over any later interval that holds the point.
    """
    D = B * B - A * C
    real = D > 0
    q = B + np.copysign(np.sqrt(np.maximum(D, 0.0)), B)
    with np.errstate(divide="ignore", invalid="ignore"):
        r1 = q / A
        r2 = np.divide(C, q, out=np.zeros_like(C), where=q != 0)
    hi, lo = np.maximum(r1, r2), np.minimum(r1, r2)
    blocking = C <= 0
    start = np.maximum(np.max(np.where(blocking, hi, 0.0), axis=-1), 0.0)
    ahead = (~blocking) & (B > 0) & real
    for _ in range(n):
        trapped = ahead & (lo <= start[..., None]) & (start[..., None] < hi)
        if not trapped.any():
            break
        start = np.maximum(start, np.max(np.where(trapped, hi, -np.inf), axis=-1))
    return start


def _run(game: Any, px, py, ux, uy, t0):
    """First free σ >= 0 of a straight run from (px, py)-relative centres, started at t0."""
    vr, V, r = game.evader_speed, game.speeds, game.radii
    a = r + V * t0[..., None]
    B = vr * (px * ux[..., None] + py * uy[..., None]) + a * V
    C = (px * px + py * py) - a * a
    return _first_free((vr - V) * (vr + V), B, C, game.n_regions)


def two_turn_times(game: Any, centres, first_turn, first_direction, first_run, second_turn,
                   second_direction) -> np.ndarray:
    """Guaranteed escape time of two-turn plans from reduced states, s.

    Parameters
    ----------
    game : MultiGame
    centres : ndarray, shape (S, N, 2)
        Reduced centres, m (robot at the origin heading +y).
    first_turn, first_direction, first_run, second_turn, second_direction : ndarray
        Broadcastable to (S, K): α1 (rad, |α1| <= π), d1 (±1), s1 (s, >= 0), α2 (rad,
        relative to the heading α1) and d2 (±1).

    Returns
    -------
    ndarray, shape (S, K)
        inf{t : |R(t) - p_i| > r_i + V_i t for every i}, R(t) the plan's position.
    """
    P = np.asarray(centres, dtype=float)
    vr, w = game.evader_speed, game.half_axle / game.evader_speed
    a1, d1, s1, a2, d2 = np.broadcast_arrays(
        *(np.asarray(v, dtype=float) for v in (first_turn, first_direction, first_run,
                                                second_turn, second_direction)))
    px, py = P[:, None, :, 0], P[:, None, :, 1]
    tau1 = np.abs(a1) * w
    u1x, u1y = d1 * np.sin(a1), d1 * np.cos(a1)
    sigma1 = _run(game, px, py, u1x, u1y, tau1)
    t2 = tau1 + s1 + np.abs(a2) * w
    qx, qy = vr * s1 * u1x, vr * s1 * u1y
    heading = a1 + a2
    sigma2 = _run(game, px - qx[..., None], py - qy[..., None],
                  d2 * np.sin(heading), d2 * np.cos(heading), t2)
    return np.where(sigma1 <= s1, tau1 + sigma1, t2 + sigma2)


class TwoTurnPlanEvader:
    """Play one two-turn plan open-loop: ``(t, robot, centres) -> (u1, u2, hold)``.

    Each phase (turn, run, turn, run) is held to its end exactly, so the robot follows
    the plan's path; the simulator's escape is then at most :func:`two_turn_times`.
    """

    def __init__(self, game: Any, first_turn: float, first_direction: float,
                 first_run: float, second_turn: float, second_direction: float) -> None:
        vr, w = game.evader_speed, game.half_axle / game.evader_speed
        self.vr = vr
        t1 = abs(first_turn) * w
        t2 = t1 + first_run
        t3 = t2 + abs(second_turn) * w
        self.phases = [
            (t1, np.sign(first_turn) * vr, -np.sign(first_turn) * vr),
            (t2, first_direction * vr, first_direction * vr),
            (t3, np.sign(second_turn) * vr, -np.sign(second_turn) * vr),
            (np.inf, second_direction * vr, second_direction * vr),
        ]

    def __call__(self, t: float, robot: Any, centres: Any):
        for end, u1, u2 in self.phases:
            if t < end:
                hold = end - t if np.isfinite(end) else None
                return (u1, u2, hold) if hold is not None else (u1, u2)
        return self.phases[-1][1], self.phases[-1][2]
