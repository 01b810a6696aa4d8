"""The optimal pursuer's one-period reply to held wheels: a constant velocity, certified.

The rule (the proof is in docs/environments.md, "Why the regret is never negative"): the
evader agent holds its wheels (u1, u2) for the period T, so the robot's arc over the period
is fixed, whatever the pursuer does. The region's centre moves at most V_d, so its net
displacement over the period is any vector of the disk of radius D = V_d T, each reached by
one constant velocity, and the reduced state at the period's end is the zero-displacement
end state z_0' plus that displacement in the end frame (eq. 2 is a rigid map). The pursuer,
knowing the held wheels (what the continuous feedback uses too), plays the constant velocity
of heading α (reduced end frame) whose end state z_0' + D (sin α, cos α) has the largest V
it finds:

1. α_0: the held optimal heading (the feedback at the period's start, its world heading
   kept), then :data:`~ddr_escape.model._policy.REPLY_ITERATIONS` fixed-point steps
   α_(j+1) = v2*(z_0' + D (sin α_j, cos α_j)) (the direction of ∇V there, eq. 13: the
   stationarity condition of V on the disk's boundary) with a cheap heading
   (:func:`~._period_kernel.direction_guess`); where the disk meets the dispersal surface
   (a ridge of V) the ends of its chord, and where it holds the centre (the maximum of V)
   the centre, are candidates too; the best of them;
2. **the certificate**: with c_k = V(z_k) + t_k - V(s_0), the reply is kept only if
   c_(k+1) >= min(c_k, -:data:`~ddr_escape.model._policy.REPLY_CERTIFICATE_TOL`) and the
   play does not leave the disk inside the period (a bound first, exact arcs next to the
   circle: :func:`ddr_escape.sim.escape_many`);
3. otherwise that play's period is the continuous-time reply of
   :func:`ddr_escape.envs._reply.reply_many` (theorem 1), which a constant velocity may not
   match inside the period where the game ends.

The per-play rule is :func:`reply_one`, in plain floats and ``math``: run by CPython for
one play (:class:`ddr_escape.envs._core.Play`) and compiled by numba into the fused loop
:func:`reply_rows` (the ``fast`` extra, :func:`ddr_escape.solution._compiled.function`),
which also returns the optimal play at the new states (the ``info`` of the step); without
numba, CPython runs the same loop (the same bits, about 40,000 plays a second).
:func:`reply_many` runs it, then the continuous reply for the rows it flags. The per-play
math it calls (the optimal play with the pursuer's heading as a vector, the arc, the exit
instant) is :mod:`._period_kernel`.

**The escape bound.** Along the period the offset f(t) = p(t) - e(t) has |f''| = |v| |ω|
(the pursuer's velocity is constant, the robot turns at ω with speed |v|), so f lies within
|v| |ω| T²/8 of the chord between f(0) and f(T), and |f(t)| <= max(|f(0)|, |f(T)|) +
|v| |ω| T²/8. A play whose bound is below r_d (1 - 1e-12) cannot escape in the period; the
others search the exact arcs (:func:`~._period_kernel.exit_time`).

The module is a little over 400 lines because it is one rule in its three forms, kept side
by side so that their bits can be read against each other: the per-play function and its
stages (which the fused step inlines), the compiled loop over N plays, and the numpy driver
with the continuous-time fallback.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from ..model._frames import reduced_rows
from ..model._parameters import GameParameters
from ..model._policy import REPLY_CERTIFICATE_TOL, REPLY_ITERATIONS
from ..solution import _compiled as compiled
from ..solution._feedback import solution_controls
from ..solution._guess import game_constants, guess_table
from ..solution._value import solve
from ._period_kernel import arc_at, arc_frame, direction_guess, evaluate, exit_time
from ._reply import reply_many as continuous_many

if TYPE_CHECKING:
    from ..model._parameters import GameParameters as Game

__all__ = ["ACCEPTED", "DEFERRED", "ESCAPED", "FALLBACK", "build", "held_candidate",
           "held_directions", "play_at", "play_rows", "reply_arc", "reply_direction",
           "reply_finish", "reply_many", "reply_one", "reply_rows", "reply_settle",
           "reply_single"]

ACCEPTED, ESCAPED, FALLBACK = 0, 1, 2
"""Status of a row after the kernel: kept; kept, and the play escaped inside the period (at
the exact instant); played by the continuous reply."""
_MARGIN = 1e-12  # relative margin of the escape bound (module docstring)
_PLAY = np.array([0, 1, 3, 4, 5, 6, 7, 8])  # the rows of reply_rows's out_play but elapsed
_MORE = 4  # exact fixed-point steps of a reply that the first does not certify
DEFERRED = 3
"""Status of :func:`reply_settle` called without the guess table (``table`` None, the fused
step's common path): the play needs the rare branches, which take the table; nothing else of
the result is meaningful, and the caller settles the play again with the table."""
_DEFERRED = (math.nan, math.nan, math.nan, math.nan, math.nan, math.nan, math.nan, math.nan,
             math.nan, 0, math.nan, math.nan, math.nan, math.nan, DEFERRED)


# ---------------------------------------------------------------------------- the kernel
def _candidate(xp, yp, step, dx, dy, sn, cs, ex, ey):
    """The pursuer's world direction (wx, wy) for the end-frame direction (dx, dy), its end
    position and the reduced end state: (wx, wy, x_p, y_p, x, y)."""
    wx = dx * sn + dy * cs  # a unit vector to rounding (the pursuer's speed V_d to rounding)
    wy = -dx * cs + dy * sn
    pxw = xp + step * wx
    pyw = yp + step * wy
    return (wx, wy, pxw, pyw, (pxw - ex) * sn - (pyw - ey) * cs,
            (pxw - ex) * cs + (pyw - ey) * sn)


def reply_one(xp: float, yp: float, xe: float, ye: float, th: float, u1: float, u2: float,
              dur: float, cx: float, cy: float, value: float, time: float, optimal: float,
              vr: float, vd: float, b: float, rd: float, rho: float, s_c: float, s_d: float,
              upper: bool, table, iterations: int, tol: float):
    """One play's one-period reply (module docstring): the new state, the play there, status.

    Parameters: the realistic state (m, m, m, m, rad), the held wheels (m/s), the period
    ``dur`` (s), the optimal pursuer's world direction (cx, cy) at the state (a unit
    vector: the held direction), V there, the clock and V(s_0) (s); the game as
    :func:`~._period_kernel.evaluate` takes it; the fixed-point steps and the
    certificate's tolerance (s).

    Returns ``(xp, yp, xe, ye, θ, x, y, elapsed, value, region, u1*, u2*, cx*, cy*,
    status)``: the state at the period's end (or at the escape) and its reduced (x, y), the
    time elapsed (s), the optimal play there (:func:`~._period_kernel.evaluate`, the
    pursuer's direction in the world frame) and :data:`ACCEPTED`, :data:`ESCAPED` or
    :data:`FALLBACK`.
    """
    e = reply_arc(xp, yp, xe, ye, th, u1, u2, dur, b)
    c = reply_direction(xp, yp, dur, cx, cy, e[0], e[1], e[3], e[4], vd, b, rd, rho, s_c,
                        s_d, upper, table, iterations)
    play = evaluate(c[4], c[5], vr, vd, b, rd, rho, s_c, s_d, upper, table)
    return reply_finish(xp, yp, xe, ye, th, u1, u2, dur, cx, cy, value, time, optimal, vr,
                        vd, b, rd, rho, s_c, s_d, upper, table, tol, e, c, play)


def reply_arc(xp: float, yp: float, xe: float, ye: float, th: float, u1: float, u2: float,
              dur: float, b: float):
    """:func:`reply_one`'s first stage: the robot's end (x_e, y_e, θ) and (sin θ, cos θ) (the
    end frame, by :func:`~._period_kernel.arc_frame`: a few ulps from libm's sin θ, cos θ;
    every later stage, the reduced end state and the ``info`` included, uses this frame)."""
    return arc_frame(xe, ye, th, u1, u2, b, dur)


def reply_direction(xp: float, yp: float, dur: float, cx: float, cy: float, ex: float,
                    ey: float, sn: float, cs: float, vd: float, b: float, rd: float,
                    rho: float, s_c: float, s_d: float, upper: bool, table, iterations: int):
    """:func:`reply_one`'s second stage: the candidate of the held direction (cx, cy) and
    its fixed-point steps (module docstring, step 1), as ``_candidate`` gives it."""
    step = vd * dur
    c = held_candidate(xp, yp, dur, cx, cy, ex, ey, sn, cs, vd)
    for _ in range(iterations):  # fixed-point steps from the cheap direction
        if c[4] * c[4] + c[5] * c[5] >= rd * rd:
            break  # out of the disk: the held direction, the optimal straight line there
        dx, dy = direction_guess(c[4], c[5], b, rd, rho, s_c, s_d, upper, table)
        c = _candidate(xp, yp, step, dx, dy, sn, cs, ex, ey)
    return c


def held_candidate(xp: float, yp: float, dur: float, cx: float, cy: float, ex: float,
                   ey: float, sn: float, cs: float, vd: float):
    """:func:`reply_direction`'s start: the candidate of the held world direction (cx, cy)
    (no guess table: the fused step calls it for every play)."""
    # the held direction in the end frame
    dx = cx * sn - cy * cs
    dy = cx * cs + cy * sn
    return _candidate(xp, yp, vd * dur, dx, dy, sn, cs, ex, ey)


def reply_finish(xp: float, yp: float, xe: float, ye: float, th: float, u1: float, u2: float,
                 dur: float, cx: float, cy: float, value: float, time: float, optimal: float,
                 vr: float, vd: float, b: float, rd: float, rho: float, s_c: float,
                 s_d: float, upper: bool, table, tol: float, e, c, play):
    """:func:`reply_one`'s last stage, from the stages before it: ``e`` of
    :func:`reply_arc`, ``c`` of :func:`reply_direction` and ``play`` the
    :func:`~._period_kernel.evaluate` at its end state: the other candidates, the
    certificate and the exit (module docstring, steps 1-3)."""
    ex = e[0]
    ey = e[1]
    sn = e[3]
    cs = e[4]
    step = vd * dur
    y0 = (xp - ex) * cs + (yp - ey) * sn  # the zero-displacement end state's y
    speed = vd  # the pursuer's speed (less only if it ends on the robot)
    if abs(y0) < step:  # the disk meets the dispersal surface, a ridge of V: its chord's ends
        half_chord = math.sqrt((step - y0) * (step + y0))
        for side in (1.0, -1.0):
            cand = _candidate(xp, yp, step, side * half_chord / step, -y0 / step, sn, cs, ex,
                              ey)
            more = evaluate(cand[4], cand[5], vr, vd, b, rd, rho, s_c, s_d, upper, table)
            if more[0] > play[0]:
                play = more
                c = cand
    x0 = (xp - ex) * sn - (yp - ey) * cs
    if x0 * x0 + y0 * y0 < step * step:  # the disk holds the centre, where V is largest
        gap = math.sqrt((ex - xp) * (ex - xp) + (ey - yp) * (ey - yp))
        more = evaluate(0.0, 0.0, vr, vd, b, rd, rho, s_c, s_d, upper, table)
        if more[0] > play[0] and gap > 0.0:
            play = more  # the pursuer ends on the robot: at the speed gap / T <= V_d
            c = ((ex - xp) / gap, (ey - yp) / gap, ex, ey, 0.0, 0.0)
            speed = gap / dur
    return reply_settle(xp, yp, xe, ye, th, u1, u2, dur, cx, cy, value, time, optimal, vr, vd,
                        b, rd, rho, s_c, s_d, upper, table, tol, e, c, play, speed)


def reply_settle(xp: float, yp: float, xe: float, ye: float, th: float, u1: float, u2: float,
                 dur: float, cx: float, cy: float, value: float, time: float, optimal: float,
                 vr: float, vd: float, b: float, rd: float, rho: float, s_c: float,
                 s_d: float, upper: bool, table, tol: float, e, c, play, speed: float):
    """:func:`reply_finish`'s tail, once the candidate ``c`` (its play ``play``, the pursuer's
    ``speed``) is chosen: the certificate, the exit and the direction at the new state (module
    docstring, steps 2-3); the fused step (:mod:`ddr_escape.envs._fused`) calls it after
    choosing among the candidates it evaluated in batches, first with ``table`` None: then
    a play that needs the guess table (the certificate refuses its candidate, or it leaves
    the disk inside the period) returns the status :data:`DEFERRED` at once, and the caller
    calls again with the table (so that the common path passes no array: numba counts an
    array's references at each call, with atomic operations)."""
    ex = e[0]
    ey = e[1]
    sn = e[3]
    cs = e[4]
    step = vd * dur
    floor = min(value + time - optimal, -tol)
    status = ACCEPTED
    if not (play[0] + time + dur - optimal >= floor):  # rare: more steps, exact
        if table is None:
            return _DEFERRED
        play, c, speed, status = _recertify(xp, yp, step, cx, cy, sn, cs, ex, ey, vr, vd, b, rd,
                                            rho, s_c, s_d, upper, table, c, play, speed,
                                            time, dur, optimal, floor)
    elapsed = dur
    out = (c[2], c[3], ex, ey, e[2])
    x1 = c[4]
    y1 = c[5]
    if status == ACCEPTED:
        reach = rd * (1.0 - _MARGIN) - abs(0.5 * (u1 + u2)) * abs(u2 - u1) / (
            2.0 * b) * dur * dur / 8.0  # the escape bound, squared below
        far = max((xp - xe) * (xp - xe) + (yp - ye) * (yp - ye), x1 * x1 + y1 * y1)
        if not (reach > 0.0 and far < reach * reach):  # next to the circle: the exact arcs
            hit = exit_time(xp, yp, xe, ye, th, u1, u2, c[0], c[1], speed, b, rd, dur)
            if hit >= 0.0:
                if table is None:
                    return _DEFERRED
                elapsed = hit
                out, sn, cs, x1, y1, play, status = _escape(
                    xp, yp, xe, ye, th, u1, u2, c[0], c[1], speed, hit,
                    time + hit - optimal >= floor, vr, vd, b, rd, rho, s_c, s_d, upper, table)
    # the optimal pursuer's direction at the new state, in the world frame
    pcx = play[4] * sn + play[5] * cs
    pcy = -play[4] * cs + play[5] * sn
    return (out[0], out[1], out[2], out[3], out[4], x1, y1, elapsed, play[0], play[1],
            play[2], play[3], pcx, pcy, status)


def _recertify(xp: float, yp: float, step: float, cx: float, cy: float, sn: float, cs: float,
               ex: float, ey: float, vr: float, vd: float, b: float, rd: float, rho: float,
               s_c: float, s_d: float, upper: bool, table, c, play, speed: float,
               time: float, dur: float, optimal: float, floor: float):
    """:func:`reply_settle`'s rare branch, a candidate the certificate refuses: the held
    direction and more fixed-point steps, exact; the best. Returns ``(play, c, speed,
    status)``, status :data:`FALLBACK` if still refused (the clock ``time``, the period
    ``dur`` and V(s_0) ``optimal``, s, as :func:`reply_settle` takes them).
    A function of its own: the fused step inlines :func:`reply_settle`, not its rare
    branches."""
    dx = cx * sn - cy * cs
    dy = cx * cs + cy * sn
    for _ in range(_MORE):
        cand = _candidate(xp, yp, step, dx, dy, sn, cs, ex, ey)
        more = evaluate(cand[4], cand[5], vr, vd, b, rd, rho, s_c, s_d, upper, table)
        if more[0] > play[0]:
            play = more
            c = cand
            speed = vd
        if not math.isfinite(more[4]):
            break
        dx = more[4]
        dy = more[5]
    status = ACCEPTED if play[0] + time + dur - optimal >= floor else FALLBACK
    return play, c, speed, status


def _escape(xp: float, yp: float, xe: float, ye: float, th: float, u1: float, u2: float,
            wx: float, wy: float, speed: float, hit: float, certified: bool, vr: float,
            vd: float, b: float, rd: float, rho: float, s_c: float, s_d: float, upper: bool,
            table):
    """:func:`reply_settle`'s exit inside the period at ``hit`` s: the state there, its end
    frame (sin, cos), reduced (x, y), the play (value 0: the game is over) and the status
    (:data:`ESCAPED`, or :data:`FALLBACK` if not ``certified``)."""
    out = arc_at(xp, yp, xe, ye, th, u1, u2, wx, wy, speed, b, hit)
    status = ESCAPED if certified else FALLBACK
    sn = math.sin(out[4])
    cs = math.cos(out[4])
    x1 = (out[0] - out[2]) * sn - (out[1] - out[3]) * cs
    y1 = (out[0] - out[2]) * cs + (out[1] - out[3]) * sn
    play = evaluate(x1, y1, vr, vd, b, rd, rho, s_c, s_d, upper, table)
    # the game is over, whatever the rounding of the state on the circle
    play = (0.0, 0, play[2], play[3], play[4], play[5])
    return out, sn, cs, x1, y1, play, status


def reply_rows(states, wheels, dur, held, value, times, optimal, vr: float, vd: float,
               b: float, rd: float, rho: float, s_c: float, s_d: float, upper: bool, table,
               iterations: int, tol: float, out_states, out_play, status):
    """:func:`reply_one` over N rows, written into the outputs (the compiled loop).

    ``states`` (N, 5), ``wheels`` (N, 2), ``held`` (the held world directions) (2, N), the
    rest (N,); ``out_play`` (9, N) gets (x, y, elapsed, value, region, u1*, u2*, cx*,
    cy*) (one contiguous row each), ``status`` (N,) int8 the row's status.
    """
    for n in range(states.shape[0]):
        if not dur[n] > 0.0:  # not played (a sub-environment about to reset): as it is
            for j in range(5):
                out_states[n, j] = states[n, j]
            for j in range(9):
                out_play[j, n] = 0.0
            status[n] = ACCEPTED
            continue
        r = reply_one(states[n, 0], states[n, 1], states[n, 2], states[n, 3], states[n, 4],
                      wheels[n, 0], wheels[n, 1], dur[n], held[0, n], held[1, n], value[n],
                      times[n], optimal[n], vr, vd, b, rd, rho, s_c, s_d, upper, table,
                      iterations, tol)
        out_states[n, 0] = r[0]
        out_states[n, 1] = r[1]
        out_states[n, 2] = r[2]
        out_states[n, 3] = r[3]
        out_states[n, 4] = r[4]
        out_play[0, n] = r[5]
        out_play[1, n] = r[6]
        out_play[2, n] = r[7]
        out_play[3, n] = r[8]
        out_play[4, n] = r[9]
        out_play[5, n] = r[10]
        out_play[6, n] = r[11]
        out_play[7, n] = r[12]
        out_play[8, n] = r[13]
        status[n] = r[14]


# ---------------------------------------------------------------------------- the drivers
def _constants(game: Game):
    _, rho, s_c, s_d = game_constants(game)
    return (game.evader_speed, game.pursuer_speed, game.half_axle, game.detection_radius,
            rho, s_c, s_d)


def held_directions(states: np.ndarray, v2: np.ndarray) -> np.ndarray:
    """World unit vectors (2, N) of reduced headings v2 (rad, eq. 13) at realistic states."""
    psi = states[:, 4] - v2
    return np.array([np.cos(psi), np.sin(psi)])


def reply_many(game: Game, states: np.ndarray, wheels: np.ndarray, duration: np.ndarray,
               held: np.ndarray, value: np.ndarray, times: np.ndarray,
               optimal: np.ndarray, dispersal: str = "upper"):
    """N plays of held wheels (m/s) against the optimal pursuer's certified one-period reply.

    ``states`` (N, 5) realistic; ``held`` (2, N) the optimal pursuer's world direction at
    them (:func:`held_directions`), ``value`` V there, ``times`` the clocks and ``optimal``
    V(s_0) (s), all (N,).

    Returns ``(states (N, 5), elapsed (N,) s, escaped (N,) bool, play (9, N), status (N,)
    int8)`` with ``play`` the reduced new state and the optimal play there, a row each:
    (x m, y m, elapsed s, value s, region code, u1* m/s, u2* m/s, the pursuer's world
    direction cx*, cy*), value and region 0 at an escape.
    """
    states = np.ascontiguousarray(states, dtype=float)
    n = states.shape[0]
    dur = np.array(np.broadcast_to(np.asarray(duration, dtype=float), (n,)), dtype=float)
    wheels, held = (np.ascontiguousarray(a, dtype=float) for a in (wheels, held))
    value, times, optimal = (np.ascontiguousarray(a, dtype=float)
                             for a in (value, times, optimal))
    new, out, status = np.empty((n, 5)), np.empty((9, n)), np.empty(n, dtype=np.int8)
    args = (*_constants(game), dispersal == "upper", guess_table(game), REPLY_ITERATIONS,
            REPLY_CERTIFICATE_TOL, new, out, status)
    fused = compiled.function(reply_rows)
    (fused or reply_rows)(states, wheels, dur, held, value, times, optimal, *args)
    escaped = status == ESCAPED
    back = np.nonzero(status == FALLBACK)[0]
    if back.size:  # the continuous-time reply (theorem 1)
        new[back], out[2, back], escaped[back] = continuous_many(
            game, states[back], wheels[back], "evader", dur[back], dispersal)
        out[_PLAY[:, None], back] = play_at(game, new[back], dispersal)
        out[3:5, back[escaped[back]]] = 0.0
    return new, out[2], escaped, out, status


def play_rows(states, vr: float, vd: float, b: float, rd: float, rho: float, s_c: float,
              s_d: float, upper: bool, table, out):
    """:func:`play_at`'s rows by :func:`~._period_kernel.evaluate`, into ``out`` (8, M)."""
    for n in range(states.shape[0]):
        sn = math.sin(states[n, 4])
        cs = math.cos(states[n, 4])
        dx = states[n, 0] - states[n, 2]
        dy = states[n, 1] - states[n, 3]
        x = dx * sn - dy * cs
        y = dx * cs + dy * sn
        p = evaluate(x, y, vr, vd, b, rd, rho, s_c, s_d, upper, table)
        out[0, n] = x
        out[1, n] = y
        out[2, n] = p[0]
        out[3, n] = p[1]
        out[4, n] = p[2]
        out[5, n] = p[3]
        out[6, n] = p[4] * sn + p[5] * cs
        out[7, n] = -p[4] * cs + p[5] * sn


def play_at(game: Game, states: np.ndarray, dispersal: str = "upper") -> np.ndarray:
    """(x, y, value, region, u1*, u2*, cx*, cy*) (8, M) at realistic states (M, 5).

    The optimal play (value s, region code, both wheels m/s) and the optimal pursuer's world
    direction: by the compiled :func:`play_rows` when the compiled kernel runs (a few
    microseconds for a few rows), else by the vectorised solve.
    """
    states = np.ascontiguousarray(states, dtype=float)
    fused = compiled.function(play_rows)
    if fused is not None:
        out = np.empty((8, states.shape[0]))
        fused(states, *_constants(game), dispersal == "upper", guess_table(game), out)
        return out
    x, y = reduced_rows(states)
    sol = solve(game, x, y, dispersal=dispersal)
    u1, u2, _, v2 = solution_controls(game, sol, x, y)
    region = np.array([0, 1, 2, 3, 4, 0])[sol.region]
    return np.vstack([x, y, sol.value, region, u1, u2, held_directions(states, v2)])


def build() -> bool:
    """Compile the fused loop and the one-play kernel now (or load them from numba's cache),
    on one play of the paper's game, with the argument types the environments pass; for
    ``ddr-escape kernel --build``. Returns whether they are compiled (False: numpy runs)."""
    if compiled.function(reply_rows) is None:
        return False
    game = GameParameters.paper()
    state = np.array([[0.5, 1.0, 0.0, 0.0, 0.3]])
    play = play_at(game, state)
    reply_many(game, state, np.array([[1.0, 0.5]]), 0.05, play[6:], play[2], np.zeros(1),
               play[2])
    reply_single(game, tuple(state[0]), (1.0, 0.5), 0.05, (1.0, 0.0), float(play[2, 0]), 0.0,
                 float(play[2, 0]))
    return True


def reply_single(game: Game, state: tuple[float, ...], wheels: tuple[float, float],
                 duration: float, held: tuple[float, float], value: float, time: float,
                 optimal: float, dispersal: str = "upper"):
    """:func:`reply_many` for one play in floats: (state, elapsed s, escaped, direction, xy).

    ``direction`` is the optimal pursuer's world direction at the new state (the next
    period's ``held``) and ``xy`` the reduced new state (m) in the reply's end frame (as the
    vector environment observes it: :func:`reply_arc`), both None where the continuous reply
    played the period (the caller takes them from the state and its solve then).
    :func:`reply_one`, compiled once the kernel is ready, by CPython until then.
    """
    one = compiled.function(reply_one)
    r = (one or reply_one)(*state, *wheels, duration, *held, value, time, optimal,
                           *_constants(game), dispersal == "upper", guess_table(game),
                           REPLY_ITERATIONS, REPLY_CERTIFICATE_TOL)
    status = int(r[14])
    if status == FALLBACK:
        new, elapsed, hit = continuous_many(game, np.array([state], dtype=float),
                                            np.array([wheels], dtype=float), "evader",
                                            np.array([duration]), dispersal)
        return tuple(new[0].tolist()), float(elapsed[0]), bool(hit[0]), None, None
    return (tuple(float(c) for c in r[:5]), float(r[7]), status == ESCAPED,
            (float(r[12]), float(r[13])), (float(r[5]), float(r[6])))
