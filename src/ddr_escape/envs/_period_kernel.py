"""The one-period reply's per-play math, in plain floats for numba: the play, the arc, the exit.

Used by :func:`ddr_escape.envs._period_reply.reply_one` (compiled with it, or run by CPython):

* :func:`evaluate`: the optimal play at a reduced state, as the value kernel's
  :func:`~ddr_escape.solution._kernel.play_one` computes it, with the pursuer's heading as a
  unit vector (no trigonometry in the primary region);
* :func:`direction_guess`: that heading cheaply, for the fixed-point step;
* :func:`arc_at`: the held controls' closed-form motion, :func:`ddr_escape.sim._arcs.arc_at`
  (:func:`~ddr_escape.sim._arcs.propagate_one` in plain floats), re-exported;
* :func:`arc_frame`: the robot's end of that arc with the end frame's (sin θ, cos θ) by the
  sum rule from the arc's own sine and cosine (one sincos fewer), that sine and cosine by
  :func:`sincos` (within an ulp of libm's, in plain arithmetic: no libm call);
* :func:`arc_poly`: :func:`arc_frame` without a branch where its polynomials hold (for the
  fused step's batched pass, :func:`ddr_escape.envs._period_batch.arc_pass`);
* :func:`exit_time`: the first exit of held controls from the disk, by the rule of
  :func:`ddr_escape.sim._arcs.escape_one`: its grid here, its Newton refine
  :func:`ddr_escape.sim._arcs.refine_exit` itself (the tests check it against the original).
"""

from __future__ import annotations

import math

from ..model._policy import CIRCLE_ULPS, EPS, ROTATION_SNAP
from ..sim._arcs import _SINC, _SMALL_HALF, arc_at, gap_and_slope_at, refine_exit, sinc_one
from ..solution._kernel import (
    excess_of,
    guess_at,
    onto_circle_one,
    primary_one,
    radius,
    unfold,
)
from ._period_rotation import solve_rotation_poly
from ._trig import SINCOS_LIMIT, acos_poly, atan2_pos, sincos, sincos_poly

__all__ = ["SINCOS_LIMIT", "arc_at", "arc_frame", "arc_poly", "direction_guess",
           "direction_heading", "direction_rotation", "direction_start", "evaluate",
           "evaluate_rotation", "evaluate_start", "exit_time", "rotation_angles",
           "rotation_inputs", "sincos", "sincos_poly", "turn", "turn_poly"]

_SMALL_TURN = 0.125
"""|r| (rad) up to which :func:`turn` takes sin r and cos r from their Taylor polynomials
(the terms left out are below 1e-20 there); beyond it, from libm."""
_SIN = (-1.0 / 6.0, 1.0 / 120.0, -1.0 / 5040.0, 1.0 / 362880.0, -1.0 / 39916800.0)
_COS = (-0.5, 1.0 / 24.0, -1.0 / 720.0, 1.0 / 40320.0, -1.0 / 3628800.0)


def evaluate(x: float, y: float, vr: float, vd: float, b: float, rd: float, rho: float,
             s_c: float, s_d: float, upper: bool, table):
    """(value s, region, u1, u2, p_x, p_y) at one reduced state (x, y), m: the optimal play.

    :func:`ddr_escape.solution._kernel.play_one`'s value, region and wheels (the same
    operations; at the centre the closed form of
    :func:`ddr_escape.solution._folded.centre_value`, as the solve gives it; in the rotation
    region its solve by :mod:`._period_rotation`, within a few ulps of it), with the
    pursuer's optimal heading v2* as its reduced unit vector (p_x, p_y) = (sin v2*, cos v2*)
    instead of an angle: the primary region (the closed form) then needs no trigonometry.
    :func:`evaluate_start`, then in the rotation region the solve and
    :func:`evaluate_rotation` (the fused step runs the solves of many plays at once between
    the two: :func:`ddr_escape.envs._period_batch.rotation_pass`).
    """
    pre = evaluate_start(x, y, vr, vd, b, rd, rho, s_c, s_d, upper, table)
    if pre[0]:
        beta, lo, s0 = rotation_inputs(pre[8], pre[9], pre[7], s_c, s_d, table)
        s, rot_t, tau_s, _ = solve_rotation_poly(pre[7], beta, lo, s_d, s0, rd / b, rho,
                                                 pre[10])
        return evaluate_rotation(x, y, pre[7], s, rot_t, tau_s, vr, b, upper)
    return pre[1], pre[2], pre[3], pre[4], pre[5], pre[6]


def evaluate_start(x: float, y: float, vr: float, vd: float, b: float, rd: float,
                   rho: float, s_c: float, s_d: float, upper: bool, table):
    """:func:`evaluate` up to the rotation solve: ``(rotation, value, region, u1, u2, p_x,
    p_y, r, X, Y, excess)``. Where ``rotation`` is False the play (value .. p_y) is
    :func:`evaluate`'s answer; where True the state is in the rotation region and the rest
    is the solve's input (unit game: the radius, the folded state, r² − r_d²; then
    :func:`rotation_inputs`)."""
    if not (math.isfinite(x) and math.isfinite(y)):
        return False, math.nan, -1, math.nan, math.nan, math.nan, math.nan, 0.0, 0.0, 0.0, 0.0
    X = abs(x)
    Y = abs(y)
    r = math.inf if X > 2.0 * rd or Y > 2.0 * rd else radius(X, Y)
    over = r > rd * (1.0 + CIRCLE_ULPS * EPS)
    value = 0.0
    sin_p = cos_p = 0.0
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
        if flags < 0:  # the rotation region: the solve's input
            return True, math.nan, 0, math.nan, math.nan, math.nan, math.nan, ru, X, Y, \
                excess_of(X, Y, ru, rdu)
        value = out[0]
        along = Y + value
        norm = math.sqrt(X * X + along * along)
        if norm > 0.0:
            sin_p = X / norm
            cos_p = along / norm
        value *= b / vr
        over = value <= 0.0
    if over:
        u = -vr if y > 0 else vr
        d = math.sqrt(x * x + y * y)
        return False, 0.0, 0, u, u, -x / d, -y / d, 0.0, 0.0, 0.0, 0.0
    if x == 0.0 and y == 0.0:  # the closed form r_d / (V_r - V_d), as solve and play_at
        value = rd / (vr - vd)
    region, sx, sy = unfold(x, y, flags, 0.0, upper)
    # primary: cos s > 0, so play_one's -copysign(V_r, cos s_un) is -sy V_r
    u = -sy * vr
    return False, value, region, u, u, -sx * sin_p, -sy * cos_p, 0.0, 0.0, 0.0, 0.0


def evaluate_rotation(x: float, y: float, ru: float, s: float, rot_t: float, tau_s: float,
                      vr: float, b: float, upper: bool):
    """:func:`evaluate`'s answer at a rotation-region state (x, y), m, from its solve: the
    radius ``ru`` (b) and the solve's s (rad), T and τ_s (b/V_r), as
    :func:`ddr_escape.solution._kernel.rotation_one` and :func:`evaluate` finish them."""
    rot_t = max(rot_t, 0.0)
    value = tau_s + rot_t
    flags = 0
    if rot_t <= ROTATION_SNAP * EPS * (1.0 + ru):  # on the surface: the play translates at
        rot_t = 0.0  # once; V keeps T
        flags = 2
    sin_p, cos_p = sincos_poly(s + rot_t)  # the costate angle φ (eq. 21)
    value *= b / vr
    rot_t *= b / vr
    if value <= 0.0:
        u = -vr if y > 0 else vr
        d = math.sqrt(x * x + y * y)
        return 0.0, 0, u, u, -x / d, -y / d
    region, sx, sy = unfold(x, y, flags, rot_t, upper)
    px = -sx * sin_p
    py = -sy * cos_p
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


def turn_poly(sa: float, ca: float, r: float):
    """:func:`turn` for |r| <= 1/8 (its Taylor polynomials: no branch)."""
    r2 = r * r
    sr = r + r * r2 * (_SIN[0] + r2 * (_SIN[1] + r2 * (_SIN[2] + r2 * (_SIN[3]
                                                                     + r2 * _SIN[4]))))
    cr = 1.0 + r2 * (_COS[0] + r2 * (_COS[1] + r2 * (_COS[2] + r2 * (_COS[3]
                                                                    + r2 * _COS[4]))))
    return sa * cr + ca * sr, ca * cr - sa * sr


def turn(sa: float, ca: float, r: float):
    """(sin, cos) of a + r (rad) from (sin a, cos a) and the turn r, by the sum rule: within
    about 2 ulps of libm's sin and cos of a + r."""
    if abs(r) <= _SMALL_TURN:
        return turn_poly(sa, ca, r)
    sr = math.sin(r)
    cr = math.cos(r)
    return sa * cr + ca * sr, ca * cr - sa * sr


def arc_frame(xe: float, ye: float, th: float, u1: float, u2: float, b: float, t: float):
    """The robot's end (x_e, y_e, θ) of :func:`arc_at` (the same operations, its sinc by
    :func:`ddr_escape.sim._arcs.sinc_one`, the mid-heading's sine and cosine by
    :func:`sincos`: within an ulp of libm's, so the end point within an ulp or two of
    :func:`arc_at`'s) and (sin θ, cos θ) of that end heading, m, m, rad.

    The arc already takes sin and cos of its mid-heading θ_0 + ω t/2; the end heading θ
    (as :func:`arc_at` rounds it) is that mid-heading plus r = θ - mid (exact: the two are
    within a factor 2 of each other, or both small), so (sin θ, cos θ) is :func:`turn` of
    it: a few ulps from libm's sin θ and cos θ, without their call (a fifth of the fused
    step's time).
    """
    v = 0.5 * (u1 + u2)
    half = 0.25 * (u2 - u1) / b * t
    chord = v * t * sinc_one(half)
    mid = th + half
    sm, cm = sincos(mid)
    end = th + 2.0 * half
    sn, cs = turn(sm, cm, end - mid)
    return xe + chord * cm, ye + chord * sm, end, sn, cs


def arc_poly(xe: float, ye: float, th: float, u1: float, u2: float, b: float, t: float):
    """:func:`arc_frame` without a branch, and whether its polynomials hold: ``(x_e, y_e, θ,
    sin θ, cos θ, exact)``, the same bits as :func:`arc_frame` where ``exact`` (the half-turn
    and the turn to the end within 1/8, the mid-heading within ``SINCOS_LIMIT``), to be
    recomputed by it where not."""
    v = 0.5 * (u1 + u2)
    half = 0.25 * (u2 - u1) / b * t
    a2 = half * half
    sinc = 1.0 + a2 * (_SINC[0] + a2 * (_SINC[1] + a2 * (_SINC[2] + a2 * (_SINC[3]
                                                                       + a2 * _SINC[4]))))
    chord = v * t * sinc
    mid = th + half
    sm, cm = sincos_poly(mid if abs(mid) <= SINCOS_LIMIT else 0.0)
    end = th + 2.0 * half
    r = end - mid
    sn, cs = turn_poly(sm, cm, r)
    exact = (abs(half) <= _SMALL_HALF) & (abs(mid) <= SINCOS_LIMIT) & (abs(r) <= _SMALL_TURN)
    return xe + chord * cm, ye + chord * sm, end, sn, cs, exact


def direction_guess(x: float, y: float, b: float, rd: float, rho: float, s_c: float,
                    s_d: float, upper: bool, table):
    """The optimal pursuer's reduced unit direction at (x, y), m, cheaply: (p_x, p_y).

    Exact (as :func:`evaluate`) in the primary region and outside the disk; in the rotation
    region from the table's s (:mod:`ddr_escape.solution._guess`) without Newton's method,
    good to the table's error (a direction for the fixed-point step, never a value: a
    Newton step more changes the reply's end value by about 1e-14 of it).
    :func:`direction_start`, then in the rotation region :func:`direction_rotation` (the
    fused step runs the latter for many plays at once).
    """
    pre = direction_start(x, y, b, rd, rho, upper)
    if pre[0]:
        return direction_rotation(pre[3], pre[4], pre[5], pre[6], pre[7], s_c, s_d, table)
    return pre[1], pre[2]


def direction_start(x: float, y: float, b: float, rd: float, rho: float, upper: bool):
    """:func:`direction_guess` but in the rotation region: ``(rotation, p_x, p_y, X, Y, r,
    sx, sy)``, the direction where ``rotation`` is False, else the input of
    :func:`direction_rotation` (the folded state and its radius in the unit game, the
    signs of x and y)."""
    X = abs(x)
    Y = abs(y)
    r = math.inf if X > 2.0 * rd or Y > 2.0 * rd else radius(X, Y)
    if not r <= rd * (1.0 + CIRCLE_ULPS * EPS):  # outside (or not finite), as evaluate
        d = math.sqrt(x * x + y * y)
        return False, -x / d, -y / d, 0.0, 0.0, 0.0, 0.0, 0.0
    if r > rd:
        X, Y, r = onto_circle_one(X, Y, r, rd)
    if b != 1.0:
        X = X / b
        Y = Y / b
        r = radius(X, Y)
    ru = r
    out = primary_one(X, Y, ru, rd / b, rho, False)
    sx = -1.0 if x < 0 else 1.0
    if upper:
        sy = -1.0 if y < 0 else 1.0
    else:
        sy = 1.0 if y > 0 else -1.0
    if out[5] < 0:
        return True, 0.0, 0.0, X, Y, ru, sx, sy
    along = Y + out[0]
    norm = math.sqrt(X * X + along * along)
    return False, -sx * (X / norm), -sy * (along / norm), 0.0, 0.0, 0.0, 0.0, 0.0


def direction_rotation(X: float, Y: float, ru: float, sx: float, sy: float, s_c: float,
                       s_d: float, table):
    """:func:`direction_guess` at a rotation-region state, folded (X, Y) of radius ``ru``
    (unit game), the signs (sx, sy) of its x and y: the heading of the table's s, by
    :func:`rotation_inputs`; without a branch but the table's look-up."""
    return direction_heading(X, Y, ru, sx, sy, rotation_inputs(X, Y, ru, s_c, s_d, table)[2])


def direction_heading(X: float, Y: float, ru: float, sx: float, sy: float, s: float):
    """:func:`direction_rotation`'s heading from the terminal angle s (rad): the costate
    angle φ = s + T = β - asin(cos s / r) (eq. 21), by the sum rule, unfolded by the signs;
    without a branch."""
    q = min(sincos_poly(s)[1] / ru, 1.0)
    root = math.sqrt((1.0 - q) * (1.0 + q))
    sin_p = (X * root - Y * q) / ru
    cos_p = (Y * root + X * q) / ru
    return -sx * sin_p, -sy * cos_p


def rotation_inputs(X: float, Y: float, ru: float, s_c: float, s_d: float, table):
    """(β, lo, s0) of a rotation-region state, folded (X, Y) of radius ``ru`` (unit game):
    its polar angle, the lower end of the solve's bracket [lo, s_d] and Newton's start, the
    table's (:func:`~ddr_escape.solution._kernel.guess_at`), or the bracket's midpoint
    without a table."""
    beta, lo = rotation_angles(X, Y, ru, s_c, s_d)
    s0 = 0.5 * (lo + s_d) if table is None else guess_at(table, ru, beta, lo, s_d)
    return beta, lo, s0


def rotation_angles(X: float, Y: float, ru: float, s_c: float, s_d: float):
    """:func:`rotation_inputs`'s (β, lo), without a branch (the table's look-up apart: a loop
    of this alone vectorises)."""
    beta = atan2_pos(X, Y)
    lo = s_c if ru >= 1.0 else min(max(s_c, acos_poly(ru)), s_d)
    return beta, lo


def exit_time(xp: float, yp: float, xe: float, ye: float, th: float, u1: float, u2: float,
              cx: float, cy: float, vp: float, b: float, rd: float, dur: float) -> float:
    """The first t in [0, dur] s at which the held controls take the play out, or -1.

    The escape rule of :func:`ddr_escape.sim._arcs.escape_one` (the first sign change of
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
    g0 = gap_and_slope_at(xp, yp, xe, ye, th, u1, u2, cx, cy, vp, b, rd, 0.0)[0]
    lift = max(g0, 0.0)
    g_old = g0 - lift
    t_old = 0.0
    for k in range(1, n + 1):
        t = dur if k == n else dur * k / n
        g = gap_and_slope_at(xp, yp, xe, ye, th, u1, u2, cx, cy, vp, b, rd, t)[0] - lift
        if g_old <= 0.0 < g:
            if g_old == 0.0:
                return t_old
            return refine_exit(xp, yp, xe, ye, th, u1, u2, cx, cy, vp, b, rd, lift, t_old, t)
        g_old = g
        t_old = t
    return -1.0
