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
   kept), then :data:`~ddr_escape.model.policy.REPLY_ITERATIONS` fixed-point steps
   α_(j+1) = v2*(z_0' + D (sin α_j, cos α_j)) (the direction of ∇V there, eq. 13: the
   stationarity condition of V on the disk's boundary); the best of these end states;
2. **the certificate**: with c_k = V(z_k) + t_k - V(s_0), the reply is kept only if
   c_(k+1) >= min(c_k, -:data:`~ddr_escape.model.policy.REPLY_CERTIFICATE_TOL`) and the
   play does not leave the disk inside the period (a bound first, exact arcs next to the
   circle: :func:`ddr_escape.sim.arcs.escape_many`);
3. otherwise that play's period is the continuous-time reply of
   :func:`ddr_escape.envs.reply.reply_many` (theorem 1), which a constant velocity may not
   match inside the period where the game ends.

The per-play rule is :func:`reply_one`, in plain floats and ``math``: run by CPython for
one play (:class:`ddr_escape.envs.core.Play`) and compiled by numba into the fused loop
:func:`reply_rows` (the ``fast`` extra, :func:`ddr_escape.solution.compiled.function`),
which also returns the optimal play at the new states (the ``info`` of the step). Without
the compiled kernel, :func:`reply_rows_numpy` is its numpy twin (the tests check they
agree). :func:`reply_many` runs either, then steps 2-3 for the flagged rows.

**The escape bound.** Along the period the offset f(t) = p(t) - e(t) has |f''| = |v| |ω|
(the pursuer's velocity is constant, the robot turns at ω with speed |v|), so f lies within
|v| |ω| T²/8 of the chord between f(0) and f(T), and |f(t)| <= max(|f(0)|, |f(T)|) +
|v| |ω| T²/8. A play whose bound is below r_d (1 - 1e-12) cannot escape in the period.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from ..model.frames import reduced_rows
from ..model.policy import CIRCLE_ULPS, EPS, REPLY_CERTIFICATE_TOL, REPLY_ITERATIONS
from ..solution import compiled
from ..solution.feedback import solution_controls
from ..solution.guess import game_constants, guess_table
from ..solution.kernel import (
    guess_at,
    onto_circle_one,
    primary_one,
    radius,
    rotation_one,
)
from ..solution.value import solve
from .reply import reply_many as continuous_many

if TYPE_CHECKING:
    from ..model.parameters import GameParameters as Game

__all__ = ["ACCEPTED", "ESCAPED", "FALLBACK", "evaluate", "exit_time", "held_directions",
           "reply_many", "reply_one", "reply_rows", "reply_single"]

ACCEPTED, ESCAPED, FALLBACK = 0, 1, 2
"""Status of a row after the kernel: kept; kept, and the play escaped inside the period (at
the exact instant); played by the continuous reply."""
_MARGIN = 1e-12  # relative margin of the escape bound (module docstring)
_PLAY = np.array([0, 1, 3, 4, 5, 6, 7, 8])  # the rows of reply_rows's out_play but elapsed
_MORE = 4  # exact fixed-point steps of a reply that the first does not certify


# ---------------------------------------------------------------------------- the kernel
def evaluate(x: float, y: float, vr: float, vd: float, b: float, rd: float, rho: float,
             s_c: float, s_d: float, upper: bool, table):
    """(value s, region, u1, u2, p_x, p_y) at one reduced state (x, y), m: the optimal play.

    :func:`ddr_escape.solution.kernel.play_one`'s value, region and wheels (the same
    operations), with the pursuer's optimal heading v2* as its reduced unit vector
    (p_x, p_y) = (sin v2*, cos v2*) instead of an angle: the primary region (the closed
    form) then needs no trigonometry.
    """
    if not (math.isfinite(x) and math.isfinite(y)):
        return math.nan, -1, math.nan, math.nan, math.nan, math.nan
    X = abs(x)
    Y = abs(y)
    r = math.inf if X > 2.0 * rd or Y > 2.0 * rd else radius(X, Y)
    over = r > rd * (1.0 + CIRCLE_ULPS * EPS)
    value = 0.0
    sin_p = cos_p = 0.0
    rot_t = 0.0
    s = 0.0
    flags = 0
    if not over:
        if r > rd:
            X, Y, r = onto_circle_one(X, Y, r, rd)
        if b != 1.0:  # (the unit game's radius is the same bits when b = 1)
            X = X / b
            Y = Y / b
            r = radius(X, Y)
        ru = r
        rdu = rd / b
        out = primary_one(X, Y, ru, rdu, rho, False)
        flags = out[5]
        if flags >= 0:
            value = out[0]
            along = Y + value
            norm = math.sqrt(X * X + along * along)
            if norm > 0.0:
                sin_p = X / norm
                cos_p = along / norm
        else:
            beta = math.atan2(X, Y)
            lo = s_c if ru >= 1.0 else min(max(s_c, math.acos(ru)), s_d)
            s0 = 0.5 * (lo + s_d) if table is None else guess_at(table, ru, beta, lo, s_d)
            value, s, rot_t, _, _, flags, _ = rotation_one(ru, beta, lo, s_d, s0, rdu, rho)
            phi = s + rot_t
            sin_p = math.sin(phi)
            cos_p = math.cos(phi)
        value *= b / vr
        rot_t *= b / vr
        over = value <= 0.0
    if over:
        u = -vr if y > 0 else vr
        d = math.sqrt(x * x + y * y)
        return 0.0, 0, u, u, -x / d, -y / d
    region = 4 if y == 0.0 else (1 if flags & 1 else (2 if rot_t > 0 else 3))
    sx = -1.0 if x < 0 else 1.0
    if upper:
        sy = -1.0 if y < 0 else 1.0
    else:
        sy = 1.0 if y > 0 else -1.0
    px = -sx * sin_p
    py = -sy * cos_p
    if flags & 1:  # primary: cos s > 0, so play_one's -copysign(V_r, cos s_un) is -sy V_r
        u = -sy * vr
        return value, region, u, u, px, py
    if 0.0 < s < 0.5 * math.pi:  # sin s, cos s > 0: the signs of play_one's sin 2s_un, cos s_un
        sign_sin2 = sx * sy
        sign_cos = sy
    else:
        s_un = math.atan2(sx * math.sin(s), sy * math.cos(s))
        sign_sin2 = math.copysign(1.0, math.sin(2 * s_un))
        sign_cos = math.copysign(1.0, math.cos(s_un))
    if rot_t > 0:
        w = -(vr / b) * sign_sin2
        return value, region, -w * b, w * b, px, py
    u = -sign_cos * vr
    return value, region, u, u, px, py


def direction_guess(x: float, y: float, b: float, rd: float, rho: float, s_c: float,
                    s_d: float, upper: bool, table):
    """The optimal pursuer's reduced unit direction at (x, y), m, cheaply: (p_x, p_y).

    Exact (as :func:`evaluate`) in the primary region and outside the disk; in the rotation
    region from the table's s (:mod:`ddr_escape.solution.guess`) without Newton's method,
    good to the table's error (a direction for the fixed-point step, never a value: a
    Newton step more changes the reply's end value by about 1e-14 of it).
    """
    X = abs(x)
    Y = abs(y)
    r = math.inf if X > 2.0 * rd or Y > 2.0 * rd else radius(X, Y)
    if not r <= rd * (1.0 + CIRCLE_ULPS * EPS):  # outside (or not finite), as evaluate
        d = math.sqrt(x * x + y * y)
        return -x / d, -y / d
    if r > rd:
        X, Y, r = onto_circle_one(X, Y, r, rd)
    if b != 1.0:
        X = X / b
        Y = Y / b
        r = radius(X, Y)
    ru = r
    out = primary_one(X, Y, ru, rd / b, rho, False)
    if out[5] >= 0:
        along = Y + out[0]
        norm = math.sqrt(X * X + along * along)
        sin_p = X / norm
        cos_p = along / norm
    else:
        beta = math.atan2(X, Y)
        lo = s_c if ru >= 1.0 else min(max(s_c, math.acos(ru)), s_d)
        q = min(math.cos(guess_at(table, ru, beta, lo, s_d)) / ru, 1.0)
        # φ = s + T = β - asin(cos s / r) (eq. 21), by the sum rule
        root = math.sqrt((1.0 - q) * (1.0 + q))
        sin_p = (X * root - Y * q) / ru
        cos_p = (Y * root + X * q) / ru
    sx = -1.0 if x < 0 else 1.0
    if upper:
        sy = -1.0 if y < 0 else 1.0
    else:
        sy = 1.0 if y > 0 else -1.0
    return -sx * sin_p, -sy * cos_p


def arc_at(xp: float, yp: float, xe: float, ye: float, th: float, u1: float, u2: float,
           cx: float, cy: float, vp: float, b: float, t: float):
    """The realistic state t s later, as :func:`ddr_escape.sim.arcs.propagate_one` (the
    pursuer's world velocity vp (cx, cy), m/s, with (cx, cy) a unit vector)."""
    v = 0.5 * (u1 + u2)
    half = 0.25 * (u2 - u1) / b * t
    chord = v * t * (math.sin(half) / half if half != 0.0 else 1.0)
    mid = th + half
    return (xp + vp * t * cx, yp + vp * t * cy, xe + chord * math.cos(mid),
            ye + chord * math.sin(mid), th + 2.0 * half)


def _gap(xp, yp, xe, ye, th, u1, u2, cx, cy, vp, b, rd, t):
    """g(t) = |p - e|² - r_d² (m²) and dg/dt (m²/s) along the held controls."""
    s = arc_at(xp, yp, xe, ye, th, u1, u2, cx, cy, vp, b, t)
    v = 0.5 * (u1 + u2)
    dx = s[0] - s[2]
    dy = s[1] - s[3]
    rx = vp * cx - v * math.cos(s[4])
    ry = vp * cy - v * math.sin(s[4])
    return dx * dx + dy * dy - rd * rd, 2.0 * (dx * rx + dy * ry)


def exit_time(xp: float, yp: float, xe: float, ye: float, th: float, u1: float, u2: float,
              cx: float, cy: float, vp: float, b: float, rd: float, dur: float) -> float:
    """The first t in [0, dur] s at which the held controls take the play out, or -1.

    The escape rule of :func:`ddr_escape.sim.arcs.escape_one` (the first sign change of
    g from <= 0 to > 0, counted from g(0) for a play outside by rounding), found as it
    finds it on arcs: a grid with a displacement <= r_d/100 and a turn <= 0.05 rad per
    interval, then Newton's method kept in the bracket, to g's rounding level.
    """
    speed = 0.5 * abs(u1 + u2) + vp
    w = abs(u2 - u1) / (2.0 * b)
    h = math.inf
    if speed > 0:
        h = 0.01 * rd / speed
    if w > 0:
        h = min(h, 0.05 / w)
    n = 1 if not math.isfinite(h) else max(1, math.ceil(dur / h))
    g0 = _gap(xp, yp, xe, ye, th, u1, u2, cx, cy, vp, b, rd, 0.0)[0]
    lift = max(g0, 0.0)
    g_old = g0 - lift
    t_old = 0.0
    floor = 4.0 * EPS * rd * rd
    for k in range(1, n + 1):
        t = dur if k == n else dur * k / n
        g = _gap(xp, yp, xe, ye, th, u1, u2, cx, cy, vp, b, rd, t)[0] - lift
        if g_old <= 0.0 < g:
            if g_old == 0.0:
                return t_old
            lo = t_old
            hi = t
            tt = 0.5 * (lo + hi)
            for _ in range(100):
                gg, slope = _gap(xp, yp, xe, ye, th, u1, u2, cx, cy, vp, b, rd, tt)
                gg -= lift
                if gg < 0.0:
                    lo = tt
                elif gg > 0.0:
                    hi = tt
                nt = tt - gg / slope if slope != 0.0 else math.nan
                if abs(gg) <= floor:
                    return nt if lo <= nt <= hi else tt
                if not lo < nt < hi:
                    nt = 0.5 * (lo + hi)
                if abs(nt - tt) <= 2.0 * EPS * abs(tt) or hi - lo <= 2.0 * EPS * hi:
                    return nt
                tt = nt
            return tt
        g_old = g
        t_old = t
    return -1.0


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
    :func:`evaluate` takes it; the fixed-point steps and the certificate's tolerance (s).

    Returns ``(xp, yp, xe, ye, θ, x, y, elapsed, value, region, u1*, u2*, cx*, cy*,
    status)``: the state at the period's end (or at the escape) and its reduced (x, y), the
    time elapsed (s), the optimal play there (:func:`evaluate`, the pursuer's direction in
    the world frame) and :data:`ACCEPTED`, :data:`ESCAPED` or :data:`FALLBACK`.
    """
    e = arc_at(xp, yp, xe, ye, th, u1, u2, 0.0, 0.0, 0.0, b, dur)
    ex = e[2]
    ey = e[3]
    sn = math.sin(e[4])
    cs = math.cos(e[4])
    step = vd * dur
    # the held direction in the end frame; the zero-displacement end state's y
    dx = cx * sn - cy * cs
    dy = cx * cs + cy * sn
    y0 = (xp - ex) * cs + (yp - ey) * sn
    c = _candidate(xp, yp, step, dx, dy, sn, cs, ex, ey)
    speed = vd  # the pursuer's speed (less only if it ends on the robot)
    for _ in range(iterations):  # fixed-point steps from the cheap direction
        if c[4] * c[4] + c[5] * c[5] >= rd * rd:
            break  # out of the disk: the held direction, the optimal straight line there
        dx, dy = direction_guess(c[4], c[5], b, rd, rho, s_c, s_d, upper, table)
        c = _candidate(xp, yp, step, dx, dy, sn, cs, ex, ey)
    play = evaluate(c[4], c[5], vr, vd, b, rd, rho, s_c, s_d, upper, table)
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
    floor = min(value + time - optimal, -tol)
    status = ACCEPTED
    if not (play[0] + time + dur - optimal >= floor):
        # not certified: the held direction and more fixed-point steps, exact; the best
        dx = cx * sn - cy * cs
        dy = cx * cs + cy * sn
        for _ in range(_MORE):
            cand = _candidate(xp, yp, step, dx, dy, sn, cs, ex, ey)
            more = evaluate(cand[4], cand[5], vr, vd, b, rd, rho, s_c, s_d, upper, table)
            if more[0] > play[0]:
                play = more
                c = cand
            if not math.isfinite(more[4]):
                break
            dx = more[4]
            dy = more[5]
        if not (play[0] + time + dur - optimal >= floor):
            status = FALLBACK
    elapsed = dur
    out = (c[2], c[3], ex, ey, e[4])
    x1 = c[4]
    y1 = c[5]
    if status == ACCEPTED:
        reach = rd * (1.0 - _MARGIN) - abs(0.5 * (u1 + u2)) * abs(u2 - u1) / (
            2.0 * b) * dur * dur / 8.0  # the escape bound, squared below
        far = max((xp - xe) * (xp - xe) + (yp - ye) * (yp - ye), x1 * x1 + y1 * y1)
        if not (reach > 0.0 and far < reach * reach):  # next to the circle: the exact arcs
            hit = exit_time(xp, yp, xe, ye, th, u1, u2, c[0], c[1], speed, b, rd, dur)
            if hit >= 0.0:
                elapsed = hit
                out = arc_at(xp, yp, xe, ye, th, u1, u2, c[0], c[1], speed, b, hit)
                status = ESCAPED if time + hit - optimal >= floor else FALLBACK
                sn = math.sin(out[4])
                cs = math.cos(out[4])
                x1 = (out[0] - out[2]) * sn - (out[1] - out[3]) * cs
                y1 = (out[0] - out[2]) * cs + (out[1] - out[3]) * sn
                play = evaluate(x1, y1, vr, vd, b, rd, rho, s_c, s_d, upper, table)
                # the game is over, whatever the rounding of the state on the circle
                play = (0.0, 0, play[2], play[3], play[4], play[5])
    # the optimal pursuer's direction at the new state, in the world frame
    pcx = play[4] * sn + play[5] * cs
    pcy = -play[4] * cs + play[5] * sn
    return (out[0], out[1], out[2], out[3], out[4], x1, y1, elapsed, play[0], play[1],
            play[2], play[3], pcx, pcy, status)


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


def play_at(game: Game, states: np.ndarray, dispersal: str = "upper") -> np.ndarray:
    """(x, y, value, region, u1*, u2*, cx*, cy*) (8, M) at realistic states, by the solve."""
    x, y = reduced_rows(states)
    sol = solve(game, x, y, dispersal=dispersal)
    u1, u2, _, v2 = solution_controls(game, sol, x, y)
    region = np.array([0, 1, 2, 3, 4, 0])[sol.region]
    return np.vstack([x, y, sol.value, region, u1, u2, held_directions(states, v2)])


def reply_single(game: Game, state: tuple[float, ...], wheels: tuple[float, float],
                 duration: float, held: tuple[float, float], value: float, time: float,
                 optimal: float, dispersal: str = "upper"):
    """:func:`reply_many` for one play in floats: (state, elapsed s, escaped, direction).

    ``direction`` is the optimal pursuer's world direction at the new state (the next
    period's ``held``), None where the continuous reply played the period (the caller
    takes it from its solve then). :func:`reply_one`, compiled once the kernel is ready,
    by CPython until then.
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
        return tuple(new[0].tolist()), float(elapsed[0]), bool(hit[0]), None
    return (tuple(float(c) for c in r[:5]), float(r[7]), status == ESCAPED,
            (float(r[12]), float(r[13])))
