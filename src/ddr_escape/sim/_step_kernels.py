"""Compiled twins of one Runge-Kutta stage and of the escape test (the ``fast`` extra).

Plain-float functions for numba, used by the compiled loop of
:mod:`ddr_escape.sim._flow_kernels`; each repeats the formulas of its numpy original, which
stays the reference (tests/sim/test_flow_kernels.py):

* :func:`evaluate`: the controls and the rate at one stage: the pair of built-in
  strategies (:mod:`._stage_controls`: their plain-float functions of
  :mod:`ddr_escape.sim._strategies` taken in the reduced frame, clipped by
  :func:`ddr_escape.model._controls.clip_values`) and :func:`._continuous.rate`'s
  formulas, or Filippov's combination on a declared surface (``Sliding._filippov``);
  :func:`project` puts a sliding play back on its surface;
* :func:`escape_poly`: :func:`._events.escape_in_step` for one accepted step, explicit or
  implicit, on the step's continuous extension given by its coefficients (:func:`poly_into`,
  :func:`._continuous.dense_poly`);
* :func:`locate_on_extension`: the last bisections of a switch's bracket on the continuous
  extension of the last switch-free trial step, extended past its end (one evaluation of
  the strategies per bisection instead of a step; see the function).
"""

from __future__ import annotations

import math

import numpy as np

from ..model._constants import TWO_PI
from . import _events as events
from ._continuous import _P
from ._stage_controls import _reduced_at, controls
from ._turning import turn

__all__ = ["coefficients_into", "controls", "dense_into", "dense_rate_into", "escape_poly",
           "evaluate", "evaluate_values", "gap", "locate_on_extension", "moved_by", "poly_into",
           "poly_rate_into", "project", "rescale"]

_DENSE = np.array(_P)
_INSIDE = np.array([0.25, 0.5, 0.75, 1.0])
_NEWTON = events._NEWTON


def _surface(code: int, param: float, x: float, y: float):
    """(σ, ∂σ/∂x, ∂σ/∂y) of a declared surface: the dispersal surface σ = y (code 0) or
    the circle σ = x² + y² - param² (code 1, :func:`~._strategies.on_top_surface`)."""
    if code == 0:
        return y, 0.0, 1.0
    return x * x + y * y - param * param, 2.0 * x, 2.0 * y


def evaluate(j: int, ev, pe, pu, pp, table, scode, sparam, b: float, eps: float, z, cout,
             kout) -> float:
    """The controls into ``cout`` (4,) and the rate into ``kout`` (5,) at reduced z (5,):
    the pair's, or Filippov's on surface ``j`` >= 0 (``Sliding._filippov``,
    its weight α returned; NaN off a surface). :func:`._continuous.rate`'s formulas
    (:func:`evaluate_values`)."""
    (alpha, cout[0], cout[1], cout[2], cout[3], kout[0], kout[1], kout[2], kout[3],
     kout[4], _, _) = evaluate_values(j, ev, pe, pu, pp, table, scode, sparam, b, eps, z[0],
                                      z[1], z[2], z[3], z[4])
    return alpha


def evaluate_values(j: int, ev, pe, pu, pp, table, scode, sparam, b: float, eps: float,
                    z0: float, z1: float, z2: float, z3: float, z4: float):
    """:func:`evaluate` on floats: (α, u1, u2, v_p, ψ_p, the five rates, v_p cos ψ_p,
    v_p sin ψ_p) at reduced (z0, ..., z4) (no array in or out: the compiled loop's stages
    count no references). The last two, the pursuer's world velocity (m/s), are what the
    switch test compares between stages; they come from its velocity in the reduced frame,
    turned by θ_e (no trigonometry)."""
    s = math.sin(z2)
    c = math.cos(z2)
    if j < 0:
        alpha = math.nan
        u0, u1, u2, u3, vx, vy = _reduced_at(ev, pe, pu, pp, table, s, c, z0, z1, z2, z3, z4)
    else:
        alpha, u0, u1, u2, u3, vx, vy = _filippov(j, ev, pe, pu, pp, table, scode, sparam, b,
                                                  eps, s, c, z0, z1, z2, z3, z4)
    v = 0.5 * (u0 + u1)
    w = (u1 - u0) / (2.0 * b)
    # (a pursuer at rest: vx = vy = 0.0, the terms of old, w z1 + 0.0)
    return (alpha, u0, u1, u2, u3, w * z1 + vx, -w * z0 - v + vy, w, v * c, v * s,
            vx * s + vy * c, vy * s - vx * c)


def _filippov(j: int, ev, pe, pu, pp, table, scode, sparam, b: float, eps: float, s: float,
              c: float, z0: float, z1: float, z2: float, z3: float, z4: float):
    """Filippov's combination on declared surface ``j`` at reduced (z0, ..., z4), with
    s, c = sin, cos z2: (α, u1, u2, v_p, ψ_p, the pursuer's reduced velocity (vx, vy))
    (``Sliding._filippov``). A call of its own, not inlined into the compiled loop (the
    loop's sliding stages are few; inlining both sides' strategies at each stage site made
    the loop's build take 7.7 GB)."""
    sig, gx, gy = _surface(scode[j], sparam[j], z0, z1)
    norm = math.hypot(gx, gy)
    nx = gx / norm
    ny = gy / norm
    d = sig / norm
    lo = _reduced_at(ev, pe, pu, pp, table, s, c, z0 - (d + eps) * nx,
                     z1 - (d + eps) * ny, z2, z3, z4)
    hi = _reduced_at(ev, pe, pu, pp, table, s, c, z0 - (d - eps) * nx,
                     z1 - (d - eps) * ny, z2, z3, z4)
    w = (lo[1] - lo[0]) / (2.0 * b)
    f0 = w * z1 + lo[4]
    f1 = -w * z0 - 0.5 * (lo[0] + lo[1]) + lo[5]
    a = nx * f0 + ny * f1
    w = (hi[1] - hi[0]) / (2.0 * b)
    f0 = w * z1 + hi[4]
    f1 = -w * z0 - 0.5 * (hi[0] + hi[1]) + hi[5]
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
    # the combined velocity, in the reduced frame (the same rotation for both sides),
    # then its speed and world heading (the world vector (vx s + vy c, vy s - vx c))
    vx = alpha * lo[4] + (1 - alpha) * hi[4]
    vy = alpha * lo[5] + (1 - alpha) * hi[5]
    u2 = math.hypot(vx, vy)
    # (at rest: heading 0, as the stationary strategy's; the signed zeros of the
    # rotated vector would give atan2 π)
    u3 = math.atan2(vy * s - vx * c, vx * s + vy * c) % TWO_PI if u2 > 0.0 else 0.0
    return alpha, u0, u1, u2, u3, vx, vy


def project(code: int, param: float, z) -> None:
    """Put a sliding play back on its surface (``Sliding._project``)."""
    sig, gx, gy = _surface(code, param, z[0], z[1])
    g2 = gx * gx + gy * gy
    z[0] -= sig * gx / g2
    z[1] -= sig * gy / g2


def gap(rd: float, z) -> float:
    return z[0] * z[0] + z[1] * z[1] - rd ** 2


def dense_into(z0, k, h: float, theta: float, out) -> None:
    """:func:`._continuous.dense` of one step at the fraction ``theta`` into ``out`` (5,)."""
    p1, p2, p3, p4 = theta, theta ** 2, theta ** 3, theta ** 4
    for c in range(5):
        acc = 0.0
        for i in range(7):
            w = _DENSE[i, 0] * p1 + _DENSE[i, 1] * p2 + _DENSE[i, 2] * p3 + _DENSE[i, 3] * p4
            acc += w * k[i, c]
        out[c] = z0[c] + h * acc


def dense_rate_into(k, theta: float, out) -> None:
    """:func:`._continuous.dense_rate` of one step at the fraction ``theta`` into ``out``."""
    q1, q2, q3, q4 = 1.0, 2 * theta, 3 * theta ** 2, 4 * theta ** 3
    for c in range(5):
        acc = 0.0
        for i in range(7):
            w = _DENSE[i, 0] * q1 + _DENSE[i, 1] * q2 + _DENSE[i, 2] * q3 + _DENSE[i, 3] * q4
            acc += w * k[i, c]
        out[c] = acc


def poly_into(z0, q, h: float, th: float, out) -> None:
    """A step's continuous extension from its coefficients ``q`` (4, 5) (or (7, 5): an
    8th-order step's) at ``th`` into ``out`` (5,): z0 + h Σ_j θ^j q[j-1] (dense_poly)."""
    if q.shape[0] != 4:
        for c in range(5):
            acc = 0.0
            p = 1.0
            for j in range(q.shape[0]):
                p *= th
                acc += p * q[j, c]
            out[c] = z0[c] + h * acc
        return
    p1, p2, p3, p4 = th, th * th, th * th * th, th * th * th * th
    for c in range(5):
        out[c] = z0[c] + h * (p1 * q[0, c] + p2 * q[1, c] + p3 * q[2, c] + p4 * q[3, c])


def poly_rate_into(q, th: float, out) -> None:
    """dz/dt of :func:`poly_into` at ``th`` into ``out`` (:func:`._continuous.dense_poly_rate`)."""
    if q.shape[0] != 4:
        for c in range(5):
            acc = 0.0
            p = 1.0
            for j in range(q.shape[0]):
                acc += (j + 1) * p * q[j, c]
                p *= th
            out[c] = acc
        return
    for c in range(5):
        out[c] = q[0, c] + 2 * th * q[1, c] + 3 * th * th * q[2, c] + 4 * th * th * th * q[3, c]


def escape_poly(rd: float, reach_speed: float, unit: float, t: float, z0, z1, q, h: float,
                w0: float, zesc, zt, ft) -> float:
    """:func:`._events.escape_in_step` for one accepted step: dt (s) or NaN; the state at
    the escape into ``zesc`` (5,) (``zt``, ``ft`` work rows).

    The step is given by its continuous extension's coefficients ``q`` (4, 5): a
    Dormand-Prince step's (:func:`coefficients_into` of its stage rates) or a Radau step's
    collocation polynomial; (7, 5) an 8th-order step's (:mod:`._dop853_kernels`). ``w0``
    the rate of the step's turning frame (Lawson's step, :mod:`._continuous`; 0 for a
    Radau step): the extension is read in that frame, the state at the escape turned back.
    """
    for c in range(5):
        zesc[c] = z1[c]
    g0 = gap(rd, z0)
    g1 = gap(rd, z1)
    reach = 0.5 * h * reach_speed
    if not math.sqrt(max(max(g0, g1) + rd * rd, 0.0)) + reach >= rd:
        return math.nan
    gs0 = gs1 = gs2 = 0.0
    for j in range(3):
        poly_into(z0, q, h, _INSIDE[j], zt)
        g = gap(rd, zt)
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
        poly_into(z0, q, h, th, zt)
        poly_rate_into(q, th, ft)
        g = gap(rd, zt)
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
    poly_into(z0, q, h, th, zesc)
    if w0 != 0.0:
        phi = (th * h) * w0
        zesc[0], zesc[1] = turn(math.cos(phi), math.sin(phi), zesc[0], zesc[1])
    return th * h


def coefficients_into(k, q) -> None:
    """:func:`._continuous.dense_coefficients` of one step: q (4, 5) from its stage rates
    k (7, 5), z(t + θh) = z + h Σ_j θ^(j+1) q[j]."""
    for j in range(4):
        for c in range(5):
            acc = 0.0
            for i in range(7):
                acc += _DENSE[i, j] * k[i, c]
            q[j, c] = acc


def moved_by(vr2: float, vdj: float, vd: float, a, b) -> float:
    """:func:`._events.change` between two sets of controls a, b (4,), in thresholds
    (``vr2`` = 2 JUMP V_r, ``vdj`` = JUMP V_d)."""
    moved = max(abs(b[0] - a[0]), abs(b[1] - a[1])) / vr2
    if vd > 0:
        dvx = b[2] * math.cos(b[3]) - a[2] * math.cos(a[3])
        dvy = b[2] * math.sin(b[3]) - a[2] * math.sin(a[3])
        moved = max(moved, math.sqrt(dvx * dvx + dvy * dvy) / vdj)
    return moved


def locate_on_extension(j: int, ev, pe, pu, pp, table, scode, sparam, b: float, eps: float,
                        vr2: float, vdj: float, vd: float, z0, q, w0: float, tau: float,
                        hi: float, tol: float, err_scale, z_lo, f_lo, c_lo, zp, fp, cp):
    """Bisect a switch's bracket [tau, hi] (s from the step's start z0) on the extension.

    ``tau`` is the length of the last switch-free trial step from z0 (its error within
    tolerance, no jump between its stages) and ``q`` (4, 5) its continuous extension's
    coefficients (:func:`coefficients_into`) in its frame turning at ``w0`` (Lawson's
    step: the actual (x, y) is the polynomial's turned by Q(w0 θ tau)); ``z_lo``,
    ``f_lo``, ``c_lo`` its end's state, rate and controls. The switch lies in (tau, hi],
    hi - tau at most :data:`~._events.EXTEND` tau. The extension, a quartic in the fraction θ of the
    step, is read at θ in (1, 1 + EXTEND]: its error there is that of the step plus
    (θ - 1) tau times the error of its rate, O(tau^5) (the solution is smooth up to the
    switch), so each bisection is one evaluation of the controls at an extended state
    instead of a trial step. A point whose controls moved by at most a threshold from
    those of the lower end (:func:`moved_by`, the switch test of the steps) moves the
    lower end, with its state, rate and controls into ``z_lo``, ``f_lo``, ``c_lo``;
    down to ``tol`` s. ``zp``, ``fp``, ``cp`` are work rows.

    The premise (smooth up to the switch) is checked at each point: the field there must
    be the extension's own rate to within the local tolerance ``err_scale`` (5,) over the
    extrapolated stretch, |f(z(mid)) - ż(mid)| (mid - tau) <= err_scale. Where the
    controls have a kink instead of a jump (continuous, their rate not: the ``flee``
    evader entering its steering band), the extension is wrong past it although the
    controls move by less than a threshold; such a point moves the upper end, so the
    bracket closes on the kink (to the tolerance) rather than extrapolating past it.

    Returns (lo, hi, α at lo): the bracket, lo >= tau (lo = tau: the trial's end), and
    Filippov's weight at lo (NaN off a surface or at lo = tau).
    """
    lo = tau
    alpha = math.nan
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        if not (mid > lo and mid < hi):
            break
        th = mid / tau
        p1, p2, p3, p4 = th, th * th, th * th * th, th * th * th * th
        for c in range(5):
            zp[c] = z0[c] + tau * (p1 * q[0, c] + p2 * q[1, c] + p3 * q[2, c] + p4 * q[3, c])
        # the extension's rate there (in the turning frame, then turned: _continuous.dense_rate)
        r0 = q[0, 0] + 2 * th * q[1, 0] + 3 * p2 * q[2, 0] + 4 * p3 * q[3, 0]
        r1 = q[0, 1] + 2 * th * q[1, 1] + 3 * p2 * q[2, 1] + 4 * p3 * q[3, 1]
        if w0 != 0.0:
            phi = (th * tau) * w0
            co, si = math.cos(phi), math.sin(phi)
            r0, r1 = turn(co, si, r0 + w0 * zp[1], r1 - w0 * zp[0])
            zp[0], zp[1] = turn(co, si, zp[0], zp[1])
        weight = evaluate(j, ev, pe, pu, pp, table, scode, sparam, b, eps, zp, cp, fp)
        span = mid - tau
        smooth = (abs(fp[0] - r0) * span <= err_scale[0]
                  and abs(fp[1] - r1) * span <= err_scale[1])
        for c in range(2, 5):
            rc = q[0, c] + 2 * th * q[1, c] + 3 * p2 * q[2, c] + 4 * p3 * q[3, c]
            smooth = smooth and abs(fp[c] - rc) * span <= err_scale[c]
        if smooth and moved_by(vr2, vdj, vd, c_lo, cp) <= 1.0:
            lo = mid
            alpha = weight
            for c in range(5):
                z_lo[c] = zp[c]
                f_lo[c] = fp[c]
            for c in range(4):
                c_lo[c] = cp[c]
        else:
            hi = mid
    return lo, hi, alpha


def rescale(q, s: float) -> None:
    """The extension's coefficients q (4, 5) of a step of length tau, made those of its
    first s tau (z + s tau Σ_j θ^(j+1) q'[j] = z + tau Σ_j (s θ)^(j+1) q[j]; the turning
    frame's rate is the same)."""
    f = 1.0
    for j in range(1, 4):
        f *= s
        for c in range(5):
            q[j, c] *= f
