"""The optimal opponent's continuous-time reply to a control held for one period.

The learner holds its control for a control period T; the environment's built-in
optimal opponent does not: it plays its optimal *state feedback in continuous time*
inside the period. With that information structure the saddle point holds for every
policy of the learner (docs/environments.md, "Why the regret is never negative"):
escape time >= V(s_0) against the optimal pursuer, <= V(s_0) against the optimal
evader.

Two twins compute the same reply:

* :func:`reply_one`, one play: the play engine's continuous method
  (:func:`ddr_escape.sim.play`, ``method="continuous"``) with the learner as an
  open-loop constant strategy and the opponent "optimal" for one period;
* :func:`reply_many`, N plays in numpy (the vector environment), each with its own
  held control:

  - **held wheels, optimal pursuer** (:mod:`._held_wheels`): the robot's pose is the
    closed-form arc and only the reduced state (x, y) is integrated, by Dormand-Prince
    steps with a local error below :data:`~._held_wheels.RTOL` r_d, the escape and the
    crossings of the dispersal surface located, and Filippov sliding on that surface;
  - **held pursuer velocity, optimal evader.** The evader's optimal feedback is
    piecewise constant (a rotation in place or a full-speed translation), so the play
    is a chain of exact arcs (:mod:`ddr_escape.sim._arcs`): on each, the feedback is
    sampled on the arc's grid (a displacement <= r_d/100 and a turn <= 0.05 rad
    apart) and a change is located by bisection to a few ulps; the escape is that of
    :func:`ddr_escape.sim.escape_many`. A play that switches more than
    :data:`MAX_SWITCHES` times in one period (a sliding mode on the transition
    surface) finishes its period with :func:`reply_one`.

The tests check the twins against each other and the bound at every period.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from ..sim._arcs import escape_many, propagate_many
from ..sim._continuous import reduced_coordinates
from ..sim._engine import play
from ..sim._open_loop import ConstantPursuer, PiecewiseConstantEvader
from ..sim._pair import Pair
from ._held_wheels import RTOL, HeldWheels, solve_controls

if TYPE_CHECKING:
    from ..model._parameters import GameParameters as Game

__all__ = ["MAX_SWITCHES", "RTOL", "reply_many", "reply_one"]

MAX_SWITCHES = 32
"""Switches of the optimal evader in one period before :func:`reply_one` takes over."""
_LOCATE = 64  # bisection steps of a switch at most


# ---------------------------------------------------------------------------- one play
def reply_one(game: Game, state: tuple[float, ...], held: tuple[float, float], role: str,
              duration: float, dispersal: str = "upper"
              ) -> tuple[tuple[float, ...], float, bool]:
    """One period of the learner's held control against the optimal opponent's feedback.

    Parameters
    ----------
    game : Game
    state : tuple of 5 floats
        Realistic state (m, m, m, m, rad).
    held : (float, float)
        The learner's clipped control: wheel speeds (u1, u2) in m/s for ``role`` =
        "evader", (speed m/s, world heading rad) for "pursuer".
    role : {"evader", "pursuer"}
        The learner's role; the opponent is the other role's optimal feedback.
    duration : float
        The period, s.

    Returns
    -------
    (state, elapsed s, escaped)
    """
    if role == "evader":
        pair = Pair(game, PiecewiseConstantEvader([], [held]), "optimal", dispersal)
    else:
        pair = Pair(game, "optimal", ConstantPursuer(*held), dispersal)
    res = play(game, np.array([state], dtype=float), pair, max_time=duration,
               method="continuous")
    esc = float(res.escape_time[0])
    if math.isnan(esc):
        return tuple(float(v) for v in res.final[0]), duration, False
    return tuple(float(v) for v in res.final[0]), esc, True


# ---------------------------------------------------------------------------- many plays
def reply_many(game: Game, states: np.ndarray, held: np.ndarray, role: str,
               duration: np.ndarray, dispersal: str = "upper"
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`reply_one` for N plays: states (N, 5), held (N, 2), duration (N,) s.

    Returns (states (N, 5), elapsed (N,) s, escaped (N,) bool).
    """
    states = np.asarray(states, dtype=float)
    duration = np.broadcast_to(np.asarray(duration, dtype=float), (states.shape[0],)).copy()
    if role == "evader":
        return HeldWheels(game, states, held, duration).run()
    return _held_pursuer(game, states, held, duration, dispersal)


def _held_pursuer(game: Game, states: np.ndarray, held: np.ndarray, duration: np.ndarray,
                  dispersal: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Held pursuer velocity against the optimal evader: exact arcs between switches."""
    n = states.shape[0]
    s = states.copy()
    t = np.zeros(n)
    escaped = np.zeros(n, dtype=bool)
    switches = np.zeros(n, dtype=np.int64)
    vp, psi = held[:, 0], held[:, 1]
    vr, rd = game.evader_speed, game.detection_radius
    tol = 1e-12 * vr
    live = np.nonzero(duration > 0)[0]
    while live.size:
        live = live[(t[live] < duration[live]) & ~escaped[live]]
        slow = live[switches[live] > MAX_SWITCHES]
        for i in slow:  # a sliding mode: the engine finishes the period
            st, el, hit = reply_one(game, tuple(s[i]), (float(vp[i]), float(psi[i])),
                                    "pursuer", float(duration[i] - t[i]), dispersal)
            s[i], t[i], escaped[i] = st, t[i] + el, hit
            if not hit:
                t[i] = duration[i]
        live = live[switches[live] <= MAX_SWITCHES]
        if live.size == 0:
            break
        x, y = _xy(s[live])
        u1, u2, _, _ = solve_controls(game, x, y, dispersal)
        c = np.column_stack([u1, u2, vp[live], psi[live]])
        rest = duration[live] - t[live]
        # the grid on which the feedback is sampled along the arc
        speed = 0.5 * np.abs(u1 + u2) + vp[live]
        w = np.abs(u2 - u1) / (2.0 * game.half_axle)
        rate = np.maximum(speed / (0.01 * rd), w / 0.05)
        k = np.maximum(1, np.ceil(rest * rate)).astype(np.int64)
        kmax = int(k.max())
        end = rest.copy()  # the first switch on the arc (or the end of the period)
        found = np.zeros(live.size, dtype=bool)
        prev = np.zeros(live.size)
        for j in range(1, kmax + 1):
            todo = ~found & (j <= k)
            if not todo.any():
                break
            tj = np.where(j == k, rest, rest * j / k)[todo]
            sj = propagate_many(game, s[live[todo]], c[todo], tj)
            changed = _changed(game, sj, c[todo, :2], dispersal, tol)
            idx = np.nonzero(todo)[0]
            hit_rows = idx[changed]
            if hit_rows.size:
                a, b = prev[hit_rows], tj[changed]
                end[hit_rows] = _bisect(game, s[live[hit_rows]], c[hit_rows], a, b, dispersal,
                                        tol)
                found[hit_rows] = True
            prev[idx[~changed]] = tj[~changed]
        esc = escape_many(game, s[live], c, end)
        got = ~np.isnan(esc)
        length = np.where(got, esc, end)
        s[live] = propagate_many(game, s[live], c, length)
        t[live] = np.where(got | found, t[live] + length, duration[live])
        escaped[live[got]] = True
        switches[live[found & ~got]] += 1
    return s, np.where(escaped, t, duration), escaped


def _xy(states: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    z = reduced_coordinates(states)
    return z[:, 0], z[:, 1]


def _changed(game: Game, states: np.ndarray, wheels: np.ndarray, dispersal: str,
             tol: float) -> np.ndarray:
    """Whether the optimal evader's wheels at ``states`` differ from ``wheels``."""
    x, y = _xy(states)
    u1, u2, _, _ = solve_controls(game, x, y, dispersal)
    return (np.abs(u1 - wheels[:, 0]) > tol) | (np.abs(u2 - wheels[:, 1]) > tol)


def _bisect(game: Game, states, controls, a, b, dispersal, tol) -> np.ndarray:
    """The switch time in (a, b] along held arcs (unchanged at a, changed at b), to ulps."""
    for _ in range(_LOCATE):
        live = b - a > 4e-16 * b
        if not live.any():
            break
        mid = 0.5 * (a + b)
        ch = _changed(game, propagate_many(game, states, controls, mid), controls[:, :2],
                      dispersal, tol)
        a = np.where(live & ~ch, mid, a)
        b = np.where(live & ch, mid, b)
    return b
