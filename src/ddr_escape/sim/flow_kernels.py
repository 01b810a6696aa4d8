"""The compiled hot path of the continuous-time loop (the ``fast`` extra): built-in pairs.

:class:`~ddr_escape.sim.flow.Flow` tries one Dormand-Prince step for every running play
per loop iteration, each stage a few numpy operations on all of them. For a pair of
strategies that both have a compiled twin (:meth:`~ddr_escape.sim.strategy.Strategy.kernel_form`:
the built-ins), :func:`advance` runs the same loop *row by row* in one compiled call:
each play is stepped, its error and switch tests made, a switch bracketed and bisected,
the escape looked for on the step's continuous extension and refined by Newton's
method, until the play escapes, reaches its horizon, or has located a switch. The
located switch (crossing, sliding, holds) and every sliding or held play stay with the
numpy methods of :class:`~.flow.Flow`, which remain the reference: the formulas here are
theirs, operation for operation (:func:`.continuous.rk_step`, :func:`.events.change`,
:func:`.events.smooth_cap`, :func:`.events.escape_in_step`,
:meth:`.record.Out.phases`), and the tests check that both paths give the same plays
(tests/sim/test_flow_kernels.py).

The plays of a chunk are independent (each has its own step size and state), so
running them one after the other instead of side by side changes nothing but the order
of the work. :func:`stepper` gives the compiled loop for a flow, or None: without
numba (or with ``DDR_ESCAPE_KERNEL=numpy``), for strategies without a compiled twin, for
a recorded or watched play (``record=True``, a ``progress`` callback), the numpy loop
runs alone.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from ..model.controls import clip_values, dispersal_surface
from ..model.frames import world_of_reduced
from ..solution import compiled
from ..solution.guess import guess_table
from . import events
from .continuous import _A, _E, _P
from .sliding import SIDE
from .strategies import (
    KERNEL_CHASE,
    KERNEL_FLEE,
    KERNEL_OPTIMAL,
    chase_controls,
    flee_controls,
    optimal_controls,
    straight_controls,
)

if TYPE_CHECKING:
    from .flow import Flow

__all__ = ["CROSS", "DONE", "MAX_STEPS", "advance", "stepper"]

DONE, CROSS, MAX_STEPS = 0, 1, 2
"""What stopped a row in :func:`advance`: its escape or horizon; a located switch (to
cross, :meth:`~.flow.Flow._cross`); the work limit (the caller raises)."""

_STAGE_A = np.zeros((7, 7))
for _i, _row in enumerate(_A):
    _STAGE_A[_i, :len(_row)] = _row
_ERR = np.array(_E)
_DENSE = np.array(_P)
_INSIDE = np.array([0.25, 0.5, 0.75, 1.0])
_JUMP = events.JUMP
_SMOOTH_SHARE = events.SMOOTH_SHARE
_NEWTON = events._NEWTON
_INF = math.inf
_TWO_PI = 2.0 * math.pi


def _strategies(ev: int, pe, pu: int, pp, table, xp: float, yp: float, xe: float,
                ye: float, th: float):
    """The pair's clipped controls (u1, u2, v_p, ψ_p) at one realistic state (floats).

    ``ev``, ``pu`` the strategies' codes and ``pe``, ``pp`` their parameters
    (:meth:`~ddr_escape.sim.strategy.Strategy.kernel_form`), the clip's speed limits at
    the end of ``pe``; ``table`` the optimal strategy's guess table.
    """
    if ev == KERNEL_OPTIMAL:
        u1, u2, _, _ = optimal_controls(pe[0], pe[1], pe[2], pe[3], pe[4], pe[5], pe[6],
                                        pe[7], table, xp, yp, xe, ye, th)
    elif ev == KERNEL_FLEE:
        u1, u2 = flee_controls(pe[0], pe[1], pe[2], xp, yp, xe, ye, th)
    else:
        u1, u2 = straight_controls(pe[0], xp, yp, xe, ye, th)
    if pu == KERNEL_OPTIMAL:
        _, _, vp, psi = optimal_controls(pp[0], pp[1], pp[2], pp[3], pp[4], pp[5], pp[6],
                                         pp[7], table, xp, yp, xe, ye, th)
    elif pu == KERNEL_CHASE:
        vp, psi = chase_controls(pp[0], pp[1], xp, yp, xe, ye, th)
    else:
        vp, psi = 0.0, 0.0
    return clip_values(pe[-2], pe[-1], u1, u2, vp, psi)


def controls(ev: int, pe, pu: int, pp, table, x: float, y: float, th: float, xe: float,
             ye: float):
    """The pair's clipped controls at reduced coordinates z = (x, y, θ_e, x_e, y_e)."""
    xp, yp, xe, ye, th = world_of_reduced(x, y, xe, ye, th)
    return _strategies(ev, pe, pu, pp, table, xp, yp, xe, ye, th)


def _at(ev, pe, pu, pp, table, s: float, c: float, x: float, y: float, th: float,
        xe: float, ye: float):
    """:func:`controls` with sin θ_e, cos θ_e given (world_of_reduced's formula)."""
    return _strategies(ev, pe, pu, pp, table, xe + x * s + y * c, ye - x * c + y * s, xe,
                       ye, th)


def _surface(code: int, param: float, x: float, y: float):
    """(σ, ∂σ/∂x, ∂σ/∂y) of a declared surface: the dispersal surface σ = y (code 0) or
    the circle σ = x² + y² - param² (code 1, :func:`~.strategies.on_top_surface`)."""
    if code == 0:
        return y, 0.0, 1.0
    return x * x + y * y - param * param, 2.0 * x, 2.0 * y


def _eval(j: int, ev, pe, pu, pp, table, scode, sparam, b: float, eps: float, z, cout,
          kout) -> float:
    """The controls into ``cout`` (4,) and the rate into ``kout`` (5,) at reduced z (5,):
    the pair's, or Filippov's on surface ``j`` >= 0 (:meth:`.sliding.Sliding._filippov`,
    its weight α returned; NaN off a surface). :func:`.continuous.rate`'s formulas."""
    s = math.sin(z[2])
    c = math.cos(z[2])
    alpha = math.nan
    if j < 0:
        u = _at(ev, pe, pu, pp, table, s, c, z[0], z[1], z[2], z[3], z[4])
        u0, u1, u2, u3 = u[0], u[1], u[2], u[3]
    else:
        sig, gx, gy = _surface(scode[j], sparam[j], z[0], z[1])
        norm = math.hypot(gx, gy)
        nx = gx / norm
        ny = gy / norm
        d = sig / norm
        lo = _at(ev, pe, pu, pp, table, s, c, z[0] - (d + eps) * nx, z[1] - (d + eps) * ny,
                 z[2], z[3], z[4])
        hi = _at(ev, pe, pu, pp, table, s, c, z[0] - (d - eps) * nx, z[1] - (d - eps) * ny,
                 z[2], z[3], z[4])
        w = (lo[1] - lo[0]) / (2.0 * b)
        v2 = z[2] - lo[3]
        f0 = w * z[1] + lo[2] * math.sin(v2)
        f1 = -w * z[0] - 0.5 * (lo[0] + lo[1]) + lo[2] * math.cos(v2)
        a = nx * f0 + ny * f1
        w = (hi[1] - hi[0]) / (2.0 * b)
        v2 = z[2] - hi[3]
        f0 = w * z[1] + hi[2] * math.sin(v2)
        f1 = -w * z[0] - 0.5 * (hi[0] + hi[1]) + hi[2] * math.cos(v2)
        bb = nx * f0 + ny * f1
        if a > 0 and bb < 0:
            alpha = bb / (bb - a)
        elif bb < 0:
            alpha = 1.0
        elif a > 0:
            alpha = 0.0
        else:
            alpha = 1.0 if d <= 0 else 0.0
        u0 = alpha * lo[0] + (1 - alpha) * hi[0]
        u1 = alpha * lo[1] + (1 - alpha) * hi[1]
        vx = alpha * lo[2] * math.cos(lo[3]) + (1 - alpha) * hi[2] * math.cos(hi[3])
        vy = alpha * lo[2] * math.sin(lo[3]) + (1 - alpha) * hi[2] * math.sin(hi[3])
        u2 = math.hypot(vx, vy)
        u3 = math.atan2(vy, vx) % _TWO_PI
    cout[0], cout[1], cout[2], cout[3] = u0, u1, u2, u3
    v = 0.5 * (u0 + u1)
    w = (u1 - u0) / (2.0 * b)
    v2 = z[2] - u3
    kout[0] = w * z[1] + u2 * math.sin(v2)
    kout[1] = -w * z[0] - v + u2 * math.cos(v2)
    kout[2] = w
    kout[3] = v * c
    kout[4] = v * s
    return alpha


def _project(code: int, param: float, z) -> None:
    """Put a sliding play back on its surface (:meth:`.sliding.Sliding._project`)."""
    sig, gx, gy = _surface(code, param, z[0], z[1])
    g2 = gx * gx + gy * gy
    z[0] -= sig * gx / g2
    z[1] -= sig * gy / g2


def _gap(rd: float, z) -> float:
    return z[0] * z[0] + z[1] * z[1] - rd ** 2


def _dense_into(z0, k, h: float, theta: float, out) -> None:
    """:func:`.continuous.dense` of one step at the fraction ``theta`` into ``out`` (5,)."""
    p1, p2, p3, p4 = theta, theta ** 2, theta ** 3, theta ** 4
    for c in range(5):
        acc = 0.0
        for i in range(7):
            w = _DENSE[i, 0] * p1 + _DENSE[i, 1] * p2 + _DENSE[i, 2] * p3 + _DENSE[i, 3] * p4
            acc += w * k[i, c]
        out[c] = z0[c] + h * acc


def _dense_rate_into(k, theta: float, out) -> None:
    """:func:`.continuous.dense_rate` of one step at the fraction ``theta`` into ``out``."""
    q1, q2, q3, q4 = 1.0, 2 * theta, 3 * theta ** 2, 4 * theta ** 3
    for c in range(5):
        acc = 0.0
        for i in range(7):
            w = _DENSE[i, 0] * q1 + _DENSE[i, 1] * q2 + _DENSE[i, 2] * q3 + _DENSE[i, 3] * q4
            acc += w * k[i, c]
        out[c] = acc


def escape_one(rd: float, reach_speed: float, unit: float, t: float, z0, z1, k, h: float,
               zesc, zt, ft) -> float:
    """:func:`.events.escape_in_step` for one accepted step: dt (s) or NaN; the state at
    the escape into ``zesc`` (5,) (``zt``, ``ft`` work rows)."""
    for c in range(5):
        zesc[c] = z1[c]
    g0 = _gap(rd, z0)
    g1 = _gap(rd, z1)
    reach = 0.5 * h * reach_speed
    if not math.sqrt(max(max(g0, g1) + rd * rd, 0.0)) + reach >= rd:
        return math.nan
    gs0 = gs1 = gs2 = 0.0
    for j in range(3):
        _dense_into(z0, k, h, _INSIDE[j], zt)
        g = _gap(rd, zt)
        if j == 0:
            gs0 = g
        elif j == 1:
            gs1 = g
        else:
            gs2 = g
    if g0 > 0.0 and gs0 > g0:  # outward at the start
        for c in range(5):
            zesc[c] = z0[c]
        return 0.0
    prev = (g0, gs0, gs1, gs2)
    gs = (gs0, gs1, gs2, g1)
    kk = -1
    for j in range(4):
        if prev[j] <= 0.0 and gs[j] > 0.0:
            kk = j
            break
    if kk < 0:
        return math.nan
    lo = _INSIDE[kk - 1] if kk > 0 else 0.0
    hi = _INSIDE[kk]
    glo = prev[kk]
    ghi = gs[kk]
    th = lo + (hi - lo) * (-glo) / (ghi - glo)
    for _ in range(_NEWTON):
        _dense_into(z0, k, h, th, zt)
        _dense_rate_into(k, th, ft)
        g = _gap(rd, zt)
        slope = 2.0 * h * (zt[0] * ft[0] + zt[1] * ft[1])
        if g <= 0.0:
            lo = th
        if g > 0.0:
            hi = th
        new = th - g / slope
        if not (new >= lo and new <= hi):
            new = 0.5 * (lo + hi)
        tol = 2e-15 * max(t + th * h, unit)
        done = abs(new - th) * h <= tol or (hi - lo) * h <= tol
        th = new
        if done:
            break
    _dense_into(z0, k, h, th, zesc)
    return th * h


def advance(rows, t, z, f0, c0, h, horizon, work, max_steps, loc, lo, hi, z_lo, f_lo,
            c_lo, k_lo, slide, alpha, escape, steps, rot, trans, other, breaks, status, vr,
            vd, b, rd, unit, tol_t, err_scale, max_move, max_turn, ev, pe, pu, pp, table,
            scode, sparam, eps) -> None:
    """Step each play of ``rows`` to its escape, its horizon, or a located switch.

    The arrays are :class:`~.flow.Flow`'s and :class:`~.record.Out`'s, updated in place
    (``h`` and ``work`` the loop's step sizes and work counts); ``status`` (rows.size,)
    receives :data:`DONE`, :data:`CROSS` or :data:`MAX_STEPS` (module docstring).
    ``err_scale`` (5,) is RTOL times the error scale; ``max_move`` MAX_MOVE r_d (m) and
    ``max_turn`` MAX_TURN (rad). A play that slides (``slide`` >= 0) follows Filippov's
    field on that surface (codes ``scode``, parameters ``sparam``: :func:`_surface`),
    read ``eps`` = SIDE r_d off it, and is projected back after each step.
    """
    k = np.empty((7, 5))
    cs = np.empty((7, 4))
    zi = np.empty(5)
    err = np.empty(5)
    zesc = np.empty(5)
    zt = np.empty(5)
    ft = np.empty(5)
    vr2 = 2 * _JUMP * vr
    vdj = _JUMP * vd
    phase_tol = 1e-9 * vr
    for n in range(rows.size):
        r = rows[n]
        status[n] = DONE
        while math.isnan(escape[r]):
            tr = t[r]
            if not tr < horizon[r] * (1 - 4e-16):
                break
            if work[r] >= max_steps:
                status[n] = MAX_STEPS
                break
            work[r] += 1
            # the longest step: a bounded move and turn, the next breakpoint (Flow._cap)
            speed = math.hypot(f0[r, 0], f0[r, 1])
            turn = abs(f0[r, 2])
            cap = min(max_move / speed if speed > 0 else _INF,
                      max_turn / turn if turn > 0 else _INF)
            nxt = breaks[np.searchsorted(breaks, tr, side="right")]
            cap = min(cap, nxt - tr)
            room = horizon[r] - tr
            locating = loc[r]
            h_try = 0.5 * (lo[r] + hi[r]) if locating else h[r]
            h_try = min(h_try, min(cap, room))
            at_break = h_try >= nxt - tr
            # the Dormand-Prince step (continuous.rk_step, the same operations)
            for c in range(5):
                k[0, c] = f0[r, c]
            for i in range(1, 7):
                for c in range(5):
                    acc = z[r, c]
                    for j in range(i):
                        a = _STAGE_A[i, j]
                        if a != 0.0:
                            acc += (h_try * a) * k[j, c]
                    zi[c] = acc
                # (the built-ins are timeless: no stage time is needed)
                weight = _eval(slide[r], ev, pe, pu, pp, table, scode, sparam, b, eps, zi,
                               cs[i], k[i])
                if slide[r] >= 0:
                    alpha[r] = weight
            # zi is now z_new, k[6] the rate there
            enorm = 0.0
            for c in range(5):
                acc = 0.0
                for j in range(7):
                    e = _ERR[j]
                    if e != 0.0:
                        acc = acc + e * k[j, c]
                err[c] = h_try * acc
                q = abs(err[c]) / err_scale[c]
                if math.isnan(q):
                    enorm = _INF
                elif q > enorm:
                    enorm = q
            if not math.isfinite(enorm):
                enorm = _INF
            # the controls' move over the stages (events.change)
            wheel = 0.0
            vel = 0.0
            bx = c0[r, 2] * math.cos(c0[r, 3])
            by = c0[r, 2] * math.sin(c0[r, 3])
            for i in range(1, 7):
                wheel = max(wheel, abs(cs[i, 0] - c0[r, 0]), abs(cs[i, 1] - c0[r, 1]))
                dvx = cs[i, 2] * math.cos(cs[i, 3]) - bx
                dvy = cs[i, 2] * math.sin(cs[i, 3]) - by
                vel = max(vel, dvx * dvx + dvy * dvy)
            moved = wheel / vr2
            if vd > 0:
                moved = max(moved, math.sqrt(vel) / vdj)
            jump = moved > 1.0
            ok = enorm <= 1.0
            if locating:  # one bisection of the bracket (Flow._bisect)
                if ok and not jump:
                    lo[r] = h_try
                    for c in range(5):
                        z_lo[r, c] = zi[c]
                        f_lo[r, c] = k[6, c]
                    for c in range(4):
                        c_lo[r, c] = cs[6, c]
                    for i in range(7):
                        for c in range(5):
                            k_lo[r, i, c] = k[i, c]
                else:
                    hi[r] = h_try
                if hi[r] - lo[r] <= tol_t:
                    status[n] = CROSS
                    break
                continue
            if ok and jump:  # a switch in the step: bracket it
                loc[r] = True
                lo[r] = 0.0
                hi[r] = h_try
                for c in range(5):
                    z_lo[r, c] = z[r, c]
                    f_lo[r, c] = f0[r, c]
                for c in range(4):
                    c_lo[r, c] = c0[r, c]
                continue
            fac = min(max(0.9 * (enorm if enorm > 0 else 1e-10) ** -0.2, 0.2), 5.0)
            h_new = h_try * fac
            if ok:  # accept (Flow._accept): the escape inside the step, the phases
                dt = escape_one(rd, vr + vd, unit, tr, z[r], zi, k, h_try, zesc, zt, ft)
                esc = not math.isnan(dt)
                length = dt if esc else h_try
                u1, u2 = c0[r, 0], c0[r, 1]
                still = abs(u1 + u2) <= phase_tol
                straight = abs(u1 - u2) <= phase_tol
                if still and not straight:
                    rot[r] += length
                elif straight and not still:
                    trans[r] += length
                else:
                    other[r] += length
                steps[r] += 1
                t[r] = tr + length
                if at_break and not esc:
                    t[r] = nxt
                for c in range(5):
                    z[r, c] = zesc[c]
                if esc:
                    escape[r] = t[r]
                else:
                    for c in range(4):
                        c0[r, c] = cs[6, c]
                    for c in range(5):
                        f0[r, c] = k[6, c]
                    was = slide[r] >= 0
                    if was:  # on the surface still, or off it: a side stopped pushing in
                        if alpha[r] > 0 and alpha[r] < 1:
                            _project(scode[slide[r]], sparam[slide[r]], z[r])
                        else:
                            slide[r] = -1
                    if at_break or was:  # the controls anew (right of a breakpoint)
                        weight = _eval(slide[r], ev, pe, pu, pp, table, scode, sparam, b,
                                       eps, z[r], c0[r], f0[r])
                        if slide[r] >= 0:
                            alpha[r] = weight
                if moved > 0:
                    h_new = min(h_new, h_try * (_SMOOTH_SHARE / moved))
            h[r] = h_new


def _pair_forms(pair):
    """(ev, pe, pu, pp, table, surface codes, their parameters) of a pair with compiled
    twins (both strategies and their surfaces), or None."""
    fe, fp = pair.evader.kernel_form(), pair.pursuer.kernel_form()
    if fe is None or fp is None or pair._joint is not None or not pair.timeless:
        return None
    games = [s.game for s, f in ((pair.evader, fe), (pair.pursuer, fp))
             if f[0] == KERNEL_OPTIMAL]
    if len(games) == 2 and games[0] != games[1]:
        return None
    codes, params = [], []
    for fn in pair.surfaces:
        form = (0, 0.0) if fn is dispersal_surface else getattr(fn, "kernel_form", None)
        if form is None:
            return None
        codes.append(form[0])
        params.append(form[1])
    table = guess_table(games[0]) if games else guess_table(pair.game)
    limits = (pair.game.evader_speed, pair.game.pursuer_speed)
    pe = np.array((*fe[1], *limits))  # the clip's limits ride at the end of pe
    pp = np.array((*fp[1], *limits))
    return (fe[0], pe, fp[0], pp, table, np.array(codes + [0], dtype=np.int64),
            np.array(params + [0.0]))


def stepper(flow: Flow):
    """The compiled :func:`advance` bound to ``flow``, or None (module docstring).

    The returned ``run(rows, h, work) -> status`` steps the plain plays ``rows`` (neither
    sliding nor held) of the flow.
    """
    if flow.out.tracks is not None or flow.progress is not None:
        return None
    forms = _pair_forms(flow.pair)
    if forms is None:
        return None
    fused = compiled.function(advance)
    if fused is None:
        return None
    from .flow import MAX_MOVE, MAX_TURN, RTOL  # deferred: flow imports this module

    game, out = flow.game, flow.out
    ev, pe, pu, pp, table, scode, sparam = forms
    err_scale = RTOL * flow.scale
    rd = game.detection_radius

    def run(rows: np.ndarray, h: np.ndarray, work: np.ndarray) -> np.ndarray:
        status = np.empty(rows.size, dtype=np.int64)
        fused(rows.astype(np.int64), out.t, flow.z, flow.f0, flow.c0, h, flow.horizon, work,
              flow.max_steps, flow.loc, flow.lo, flow.hi, flow.z_lo, flow.f_lo, flow.c_lo,
              flow.k_lo, flow.slide, flow.alpha, out.escape, out.steps, out.rot, out.trans,
              out.other, flow.breaks, status, game.evader_speed, game.pursuer_speed,
              game.half_axle, rd, flow.unit, flow.tol_t, err_scale, MAX_MOVE * rd, MAX_TURN,
              ev, pe, pu, pp, table, scode, sparam, SIDE * rd)
        return status

    return run
