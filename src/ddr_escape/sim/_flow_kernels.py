"""The compiled hot path of the continuous-time loop (the ``fast`` extra): built-in pairs.

:class:`~ddr_escape.sim._flow.Flow` tries one Dormand-Prince step for every running play
per loop iteration, each stage a few numpy operations on all of them. For a pair of
strategies that both have a compiled twin (:meth:`~ddr_escape.sim.Strategy.kernel_form`:
the built-ins), :func:`advance` runs the same loop *row by row* in one compiled call:
each play is stepped (Dormand-Prince, or Radau IIA while it is stiff:
:mod:`._radau_kernels`), its error and switch tests made, a switch bracketed and bisected,
the escape looked for on the step's continuous extension and refined by Newton's
method, until the play escapes, reaches its horizon, or has located a switch. The
located switch (crossing, sliding, holds) and every sliding or held play stay with the
numpy methods of :class:`~._flow.Flow`, which remain the reference: the formulas here are
theirs, operation for operation (:func:`._continuous.rk_step`, :func:`._events.change`,
:func:`._events.smooth_cap`, :func:`._events.escape_in_step`,
:meth:`._record.Out.phases`), and the tests check that both paths give the same plays
(tests/sim/test_flow_kernels.py).

The plays of a chunk are independent (each has its own step size and state), so
running them one after the other instead of side by side changes nothing but the order
of the work. :func:`stepper` gives the compiled loop for a flow, or None: without
numba (or with ``DDR_ESCAPE_KERNEL=numpy``), for strategies without a compiled twin, for
a recorded or watched play (``record=True``, a ``progress`` callback), the numpy loop
runs alone.

The module is over 400 lines because :func:`advance` is one compiled loop (the explicit
and the implicit step, the location, the acceptance and the stiffness test of
``Flow.run``, each of which it twins): the pieces it calls are in :mod:`._step_kernels`
and :mod:`._radau_kernels`.
"""

from __future__ import annotations

import math

import numpy as np

from ..model._controls import dispersal_surface
from ..model._policy import (
    JACOBIAN_AGE,
    JACOBIAN_THETA,
    MAX_NEWTON_ITERATIONS,
    STIFF_BACK_STEPS,
    STIFF_CALM_STEPS,
    STIFF_RATIO,
    STIFF_RATIO_8,
    STIFF_STEPS,
)
from ..solution import _compiled as compiled
from ..solution._borrowed import borrowed
from ..solution._guess import guess_table
from . import _events as events
from ._continuous import _A, _DSTIFF, _E, C
from ._dop853 import DSTIFF as _DSTIFF8_PAIRS
from ._dop853 import E3 as _E3_PAIRS
from ._dop853 import E5 as _E5_PAIRS
from ._dop853 import EASY_5, EASY_8, FALLBACK, GAP_MARGIN, TIME_ORDER
from ._dop853 import NODES as _NODES8_LIST
from ._dop853 import ROWS as _ROWS8
from ._dop853 import WEIGHTS as _WEIGHTS8
from ._dop853_dense import EXTRA_NODES, EXTRA_ROWS
from ._dop853_kernels import extension8
from ._events import band_stiff, kink_time
from ._radau_kernels import guess_into, jacobian_into, radau_try, spectral_radius_of
from ._sliding import _KEEP, SIDE
from ._step_kernels import (
    _surface,
    coefficients_into,
    escape_poly,
    evaluate,
    evaluate_values,
    locate_on_extension,
    project,
    rescale,
)
from ._strategies import KERNEL_OPTIMAL
from ._turning import frame_rate_of, turn, unturn

__all__ = ["CROSS", "DONE", "MAX_STEPS", "advance", "compiled_advance", "error_norm", "stepper"]

DONE, CROSS, MAX_STEPS = 0, 1, 2
"""What stopped a row in :func:`advance`: its escape or horizon; a located switch (to
cross, ``Flow._cross``); the work limit (the caller raises)."""

_STAGE_A = np.zeros((7, 7))
for _i, _row in enumerate(_A):
    _STAGE_A[_i, :len(_row)] = _row
_ERR = np.array(_E)
_NODES = np.array(C)
# the 8th-order step (_dop853): its thirteen stages' rows (13: the weights), nodes, error
# weights, stiffness weights, the stages' time order (its extension: _dop853_kernels)
_STAGE_A8 = np.zeros((16, 16))
for _i, _row in enumerate(_ROWS8 + (_WEIGHTS8,) + EXTRA_ROWS):
    for _j, _a in _row:
        _STAGE_A8[_i, _j] = _a
_NODES8 = np.array(_NODES8_LIST + EXTRA_NODES)
_E5_8 = np.zeros(13)
_E3_8 = np.zeros(13)
_DST8 = np.zeros(13)
for _arr, _pairs in ((_E5_8, _E5_PAIRS), (_E3_8, _E3_PAIRS), (_DST8, _DSTIFF8_PAIRS)):
    for _j, _a in _pairs:
        _arr[_j] = _a
_PLACE8 = np.zeros(13, dtype=np.int64)  # stage i's place in the order of their times
for _i, _s in enumerate(TIME_ORDER):
    _PLACE8[_s] = _i + 1
_GAP_MARGIN = GAP_MARGIN
_EASY_5, _EASY_8, _FALLBACK = EASY_5, EASY_8, FALLBACK
_JUMP = events.JUMP
_EXTEND = events.EXTEND
_KINK_STEP = events.KINK_STEP
_CLEAN = events.CLEAN
_SMOOTH_SHARE = events.SMOOTH_SHARE
_JACOBIAN_AGE = JACOBIAN_AGE
_JACOBIAN_THETA = JACOBIAN_THETA
_MAX_NEWTON = MAX_NEWTON_ITERATIONS
_SAFETY = 0.9 * (2 * MAX_NEWTON_ITERATIONS + 1)  # step_factor's, over 2 n_max + n
_INF = math.inf
_PARAMETERS = 10  # the strategies' parameters and the clip's two limits, padded (_pair_forms)
_SURFACES = 4  # declared surfaces of a pair at most, codes padded with -1 (_pair_forms)
_NO_TABLE = np.zeros((1, 1))  # the table argument of a pair without an optimal player
_NO_TABLE.flags.writeable = False  # (read-only, as guess_table's: one compiled signature)
# the callees numba inlines into advance (the same operations: no bit of a result changes)
_INLINE = ("error_norm", "evaluate", "evaluate_values", "_at", "_strategies",
           "straight_controls", "flee_controls", "chase_controls", "clip_values", "reduced_one",
           "world_of_reduced", "wrap_pi", "wrap_two_pi", "_surface", "turn", "unturn",
           "frame_rate_of", "_mod_two_pi", "_reduced_at", "chase_reduced", "straight_reduced",
           "play_controls_one", "primary_one", "unfold", "radius", "kink_time", "band_stiff")


def error_norm(err, scale) -> float:
    """A step's error in units of the tolerance: max |err[c]| / scale[c], inf if one is NaN."""
    enorm = 0.0
    for c in range(5):
        q = abs(err[c]) / scale[c]
        if math.isnan(q):
            return _INF
        if q > enorm:
            enorm = q
    return enorm


def advance(rows, t, z, f0, c0, h, horizon, work, max_steps, loc, lo, hi, z_lo, f_lo,
            c_lo, k_lo, q_lo, w_lo, slide, alpha, escape, steps, rot, trans, other, breaks,
            status, vr, vd, b, rd, unit, tol_t, err_scale, max_move, max_turn, ev, pe, pu, pp,
            table, scode, sparam, eps, suspect, calm, sscale, stiff, jac, jac_age, rho, eta,
            g_t, g_z, g_q, g_h, order8, mode5, rejected, band) -> None:
    """Step each play of ``rows`` to its escape, its horizon, or a located switch.

    The arrays are :class:`~._flow.Flow`'s and :class:`~._record.Out`'s, updated in place
    (``h`` and ``work`` the loop's step sizes and work counts; ``w_lo`` the rate of
    ``q_lo``'s turning frame); ``status`` (rows.size,)
    receives :data:`DONE`, :data:`CROSS` or :data:`MAX_STEPS` (module docstring).
    ``err_scale`` (5,) is RTOL times the error scale; ``max_move`` MAX_MOVE r_d (m) and
    ``max_turn`` MAX_TURN (rad). A play that slides (``slide`` >= 0) follows Filippov's
    field on that surface (codes ``scode``, parameters ``sparam``: ``_step_kernels._surface``),
    read ``eps`` = SIDE r_d off it, and is projected back after each step. A play that is
    stiff (``stiff``) takes Radau IIA steps (:func:`._radau_kernels.radau_try`) with the
    state of :class:`~._stiff.Stiff` (``jac``, ``jac_age``, ``rho``, ``eta`` and the last
    step's polynomial ``g_t``, ``g_z``, ``g_q``, ``g_h``), by the rules of ``Flow.run``.
    With ``order8`` a play takes the 8th-order step where ``Flow.run`` does (:mod:`._dop853`:
    explicit, not locating, not sliding but on y = 0, no breakpoint, ``mode5`` 0:
    ``_dop853.next_mode``;
    the extension only where the escape is not excluded; no growth of an explicit step right
    after a rejected one, ``rejected``). With ``band`` > 0 (rad: the ``flee`` evader's,
    ``Flow.kink_band``) a step is cut short of the band's edge (:func:`._events.kink_time`).
    """
    # the guess table, passed down every stage's inlined calls, without reference counts
    table = borrowed(table)
    k = np.empty((7, 5))
    cs = np.empty((7, 4))
    cv = np.empty((7, 2))  # the stages' pursuer velocities in the world, m/s (the switch test)
    k8 = np.empty((16, 5))  # the 8th-order step's stage rates (14-16: its extension's)
    cs8 = np.empty((13, 4))  # its stages' controls, in the order of their times
    cv8 = np.empty((13, 2))  # and their pursuer velocities, in that order
    g8 = np.empty((7, 5))
    q8 = np.empty((7, 5))
    speed = vr + vd
    zi = np.empty(5)
    f1 = np.empty(5)  # the rate at the step's end (k[6] is in the turning frame)
    err = np.empty(5)
    zesc = np.empty(5)
    zt = np.empty(5)
    ft = np.empty(5)
    cp = np.empty(4)
    zs = np.empty((3, 5))
    cs3 = np.empty((3, 4))
    ys = np.empty((3, 5))
    fs = np.empty((3, 5))
    qr = np.empty((4, 5))
    qe = np.empty((4, 5))  # an explicit step's extension (its escape)
    zr = np.empty(5)  # the step's start
    zp = np.empty(5)
    fp = np.empty(5)
    vr2 = 2 * _JUMP * vr
    vdj = _JUMP * vd
    phase_tol = 1e-9 * vr
    keep = _KEEP * rd  # Sliding._project's rounding-size move
    h_back = _KINK_STEP * band * unit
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
            # the longest step: a bounded move (in the step's turning frame) and turn, the
            # next breakpoint (Flow._cap)
            # (the frame's rate, _continuous.frame_rate: 0 for a Radau step)
            w0 = 0.0 if stiff[r] else frame_rate_of(z[r, 0], z[r, 1], f0[r, 0], f0[r, 1], f0[r, 2])
            move = math.hypot(f0[r, 0] - w0 * z[r, 1], f0[r, 1] + w0 * z[r, 0])
            spin = abs(f0[r, 2])
            free_turn = slide[r] >= 0 and scode[slide[r]] == 0  # (sliding on y = 0: Flow._cap)
            cap = min(max_move / move if move > 0 else _INF,
                      max_turn / spin if spin > 0 and not free_turn else _INF)
            nxt = breaks[np.searchsorted(breaks, tr, side="right")]
            cap = min(cap, nxt - tr)
            room = horizon[r] - tr
            locating = loc[r]
            h_try = 0.5 * (lo[r] + hi[r]) if locating else h[r]
            kink = _INF  # a cut short of the edge of flee's band (Flow.run)
            left = 0.0
            if band > 0 and slide[r] < 0 and not locating:
                kink, left = kink_time(band, unit, z[r, 0], z[r, 1], f0[r, 0], f0[r, 1],
                                       f0[r, 2])
            kinked = kink < min(min(cap, room), h_try)
            cap = min(cap, kink)
            # (the 8th-order step's choice, _dop853.next_mode: not a sliding play's, Flow.run)
            cut = h_try > min(cap, room) and slide[r] < 0
            h_try = min(h_try, min(cap, room))
            at_break = h_try >= nxt - tr
            implicit = stiff[r]
            its = 0
            theta_r = 0.0
            use8 = (order8 and not implicit and not locating and not at_break
                    and mode5[r] == 0 and (slide[r] < 0 or scode[slide[r]] == 0))
            nst = 12 if use8 else 6  # the stages after the first
            cst = cs8 if use8 else cs
            cvt = cv8 if use8 else cv
            if use8:  # the 8th-order step (_dop853.dop853_step_one, the same operations)
                wt = w0 != 0.0
                for c in range(5):
                    k8[0, c] = f0[r, c]
                if wt:
                    k8[0, 0] = f0[r, 0] - w0 * z[r, 1]
                    k8[0, 1] = f0[r, 1] + w0 * z[r, 0]
                co = 1.0
                si = 0.0
                for i in range(1, 13):
                    for c in range(5):
                        acc = 0.0
                        for j in range(i):
                            a = _STAGE_A8[i, j]
                            if a != 0.0:
                                acc += a * k8[j, c]
                        zi[c] = z[r, c] + h_try * acc
                    if wt:
                        if i < 12:  # stages 12 and 13 are both at c = 1
                            phi = (_NODES8[i] * h_try) * w0
                            co = math.cos(phi)
                            si = math.sin(phi)
                        zi[0], zi[1] = turn(co, si, zi[0], zi[1])
                    pi = _PLACE8[i]  # its place in the order of the stages' times
                    (weight, cs8[pi, 0], cs8[pi, 1], cs8[pi, 2], cs8[pi, 3], k8[i, 0],
                     k8[i, 1], k8[i, 2], k8[i, 3], k8[i, 4], cv8[pi, 0],
                     cv8[pi, 1]) = evaluate_values(
                        slide[r], ev, pe, pu, pp, table, scode, sparam, b, eps, zi[0], zi[1],
                        zi[2], zi[3], zi[4])
                    if slide[r] >= 0:  # (the last stage is the step's end)
                        alpha[r] = weight
                    if i == 12:
                        for c in range(5):
                            f1[c] = k8[12, c]
                    if wt:
                        k8[i, 0], k8[i, 1] = unturn(co, si, k8[i, 0] - w0 * zi[1],
                                                    k8[i, 1] + w0 * zi[0])
                # Hairer's combined estimate (_dop853.combined_one)
                n5 = 0.0
                n3 = 0.0
                nan = False
                for c in range(5):
                    a5 = 0.0
                    a3 = 0.0
                    for j in range(12):
                        if _E5_8[j] != 0.0:
                            a5 += _E5_8[j] * k8[j, c]
                        if _E3_8[j] != 0.0:
                            a3 += _E3_8[j] * k8[j, c]
                    err[c] = h_try * a5
                    ft[c] = h_try * a3
                if wt:
                    err[0], err[1] = turn(co, si, err[0], err[1])
                    ft[0], ft[1] = turn(co, si, ft[0], ft[1])
                for c in range(5):
                    q5 = abs(err[c]) / err_scale[c]
                    q3 = abs(ft[c]) / err_scale[c]
                    if math.isnan(q5) or math.isnan(q3):
                        nan = True
                    n5 = max(n5, q5)
                    n3 = max(n3, q3)
                if nan:
                    enorm = _INF
                else:
                    den = math.sqrt(n5 * n5 + 0.01 * (n3 * n3))
                    fe = n5 / den if den > 0 else 1.0
                    for c in range(5):
                        err[c] = err[c] * fe
                    enorm = error_norm(err, err_scale)
            if implicit:  # the Radau IIA step (Stiff._implicit_one, _radau.radau_step_one)
                if jac_age[r] >= _JACOBIAN_AGE:
                    jacobian_into(slide[r], ev, pe, pu, pp, table, scode, sparam, b, eps, z[r],
                                  f0[r], sscale, jac[r], zp, cp, fp)
                    rho[r] = spectral_radius_of(jac[r])
                    jac_age[r] = 0
                guess_into(zs, tr, z[r], h_try, g_t[r], g_z[r], g_q[r], g_h[r])
                its, eta_r, conv, weight, theta_r = radau_try(
                    slide[r], ev, pe, pu, pp, table, scode, sparam, b, eps, z[r], f0[r],
                    h_try, jac[r], err_scale, zs, eta[r], cs3, zi, err, k[6], qr, ys, fs, cp)
                eta[r] = eta_r
                if not conv:
                    jac_age[r] = _JACOBIAN_AGE
                if slide[r] >= 0 and conv:
                    alpha[r] = weight
                for i in range(1, 7):  # the stages' controls as Stiff._step gives them
                    for c in range(4):
                        cs[i, c] = cs3[min(i - 1, 2), c]
                    # (0 cos ψ is ±0 for a pursuer at rest: the same squares below)
                    cv[i, 0] = cs[i, 2] * math.cos(cs[i, 3]) if cs[i, 2] != 0.0 else 0.0
                    cv[i, 1] = cs[i, 2] * math.sin(cs[i, 3]) if cs[i, 2] != 0.0 else 0.0
                enorm = error_norm(err, err_scale)
            # the Dormand-Prince step (_continuous.rk_step, the same operations): Lawson's,
            # in the frame turning at w0 (above; 0: the plain step)
            turning = w0 != 0.0
            for c in range(5):
                k[0, c] = f0[r, c]
            if turning:
                k[0, 0] = f0[r, 0] - w0 * z[r, 1]
                k[0, 1] = f0[r, 1] + w0 * z[r, 0]
            co = 1.0
            si = 0.0
            for i in range(1 if not (implicit or use8) else 7, 7):
                for c in range(5):
                    acc = z[r, c]
                    for j in range(i):
                        a = _STAGE_A[i, j]
                        if a != 0.0:
                            acc += (h_try * a) * k[j, c]
                    zi[c] = acc
                if turning:
                    if i < 6:  # stages 6 and 7 are both at c = 1
                        phi = (_NODES[i] * h_try) * w0
                        co = math.cos(phi)
                        si = math.sin(phi)
                    zi[0], zi[1] = turn(co, si, zi[0], zi[1])
                # (the built-ins are timeless: no stage time is needed)
                (weight, cs[i, 0], cs[i, 1], cs[i, 2], cs[i, 3], k[i, 0], k[i, 1], k[i, 2],
                 k[i, 3], k[i, 4], cv[i, 0], cv[i, 1]) = evaluate_values(
                    slide[r], ev, pe, pu, pp, table, scode, sparam, b, eps, zi[0], zi[1],
                    zi[2], zi[3], zi[4])
                if slide[r] >= 0:
                    alpha[r] = weight
                if turning:
                    if i == 6:
                        for c in range(5):
                            f1[c] = k[6, c]
                    k[i, 0], k[i, 1] = unturn(co, si, k[i, 0] - w0 * zi[1],
                                              k[i, 1] + w0 * zi[0])
            if not turning and not use8:
                for c in range(5):
                    f1[c] = k[6, c]
            # zi is now z_new, f1 the rate there
            if not implicit and not use8:
                for c in range(5):
                    acc = 0.0
                    for j in range(7):
                        e = _ERR[j]
                        if e != 0.0:
                            acc = acc + e * k[j, c]
                    err[c] = h_try * acc
                if turning:
                    err[0], err[1] = turn(co, si, err[0], err[1])
                enorm = error_norm(err, err_scale)
            if not math.isfinite(enorm):
                enorm = _INF
            # the controls' move between neighbouring stages (_events.change)
            wheel = 0.0
            vel = 0.0
            p0, p1 = c0[r, 0], c0[r, 1]
            q0, q1 = p0, p1
            nbig = 0
            rest = 0.0
            # a pursuer at rest moves by 0 (0 cos ψ is ±0: the same squares, no trigonometry)
            bx = c0[r, 2] * math.cos(c0[r, 3]) if c0[r, 2] != 0.0 else 0.0
            by = c0[r, 2] * math.sin(c0[r, 3]) if c0[r, 2] != 0.0 else 0.0
            for i in range(1, nst + 1):  # (cst: the stages in the order of their times)
                wheel = max(wheel, abs(cst[i, 0] - p0), abs(cst[i, 1] - p1))
                p0, p1 = cst[i, 0], cst[i, 1]
                cx = cvt[i, 0]  # (the stage's own velocity vector: no trigonometry)
                cy = cvt[i, 1]
                dvx = cx - bx
                dvy = cy - by
                vel = max(vel, dvx * dvx + dvy * dvy)
                bx, by = cx, cy
                d = max(abs(cst[i, 0] - q0), abs(cst[i, 1] - q1)) / vr2
                q0, q1 = cst[i, 0], cst[i, 1]
                if vd > 0:
                    d = max(d, math.sqrt(dvx * dvx + dvy * dvy) / vdj)
                if d > 1.0:
                    nbig += 1
                elif d > rest:
                    rest = d
            moved = wheel / vr2
            if vd > 0:
                moved = max(moved, math.sqrt(vel) / vdj)
            jump = moved > 1.0
            ok = enorm <= 1.0
            if order8 and not implicit and not locating:  # _dop853.next_mode
                m5 = mode5[r]
                if use8:
                    if jump:
                        m5 = 1
                    elif not ok:
                        m5 = _FALLBACK
                    else:
                        m5 = 1 if cut and enorm <= _EASY_8 else 0
                elif not (jump or not ok or m5 == 0):
                    m5 = max(m5 - 1, 1) if (cut or enorm <= _EASY_5) else m5 - 1
                mode5[r] = m5
            if use8 and jump:  # tried again as Dormand-Prince 5(4), the same length (Flow.run)
                continue
            if locating:  # one bisection of the bracket (Flow._bisect)
                if ok and not jump:
                    lo[r] = h_try
                    w_lo[r] = w0
                    for c in range(5):
                        z_lo[r, c] = zi[c]
                        f_lo[r, c] = f1[c]
                    for c in range(4):
                        c_lo[r, c] = cs[6, c]
                    if implicit:  # the step's collocation polynomial
                        for i in range(4):
                            for c in range(5):
                                q_lo[r, i, c] = qr[i, c]
                    else:
                        for i in range(7):
                            for c in range(5):
                                k_lo[r, i, c] = k[i, c]
                else:
                    hi[r] = h_try
                if hi[r] - lo[r] <= tol_t:
                    if not implicit:
                        coefficients_into(k_lo[r], q_lo[r])
                    status[n] = CROSS
                    break
                if not implicit and lo[r] > 0 and hi[r] - lo[r] <= _EXTEND * lo[r]:
                    # the last bisections on the lower trial's extension, past its end
                    tau = lo[r]
                    coefficients_into(k_lo[r], q_lo[r])
                    a, bb, weight = locate_on_extension(
                        slide[r], ev, pe, pu, pp, table, scode, sparam, b, eps, vr2, vdj,
                        vd, z[r], q_lo[r], w_lo[r], tau, hi[r], tol_t, err_scale, z_lo[r],
                        f_lo[r], c_lo[r], zt, ft, cp)
                    if a > tau:
                        rescale(q_lo[r], a / tau)
                        if slide[r] >= 0:
                            alpha[r] = weight
                    lo[r] = a
                    hi[r] = bb
                    status[n] = CROSS
                    break
                continue
            crosses = False  # a declared surface's σ changes sign over the step
            if jump and not ok:
                for j in range(len(scode)):
                    if scode[j] < 0:  # (the tuple's padding)
                        break
                    sa = _surface(scode[j], sparam[j], z[r, 0], z[r, 1])[0]
                    sb = _surface(scode[j], sparam[j], zi[0], zi[1])[0]
                    if (sa < 0) != (sb < 0):
                        crosses = True
            clean = nbig == 1 and rest <= _CLEAN
            if jump and (ok or crosses or clean):  # a switch in the step: bracket it (Flow.run)
                loc[r] = True
                lo[r] = 0.0
                hi[r] = h_try
                for c in range(5):
                    z_lo[r, c] = z[r, c]
                    f_lo[r, c] = f0[r, c]
                for c in range(4):
                    c_lo[r, c] = c0[r, c]
                continue
            if implicit:  # _stiff.step_factor_one
                if not math.isfinite(enorm):
                    fac = 0.5
                else:
                    fac = min(max(_SAFETY / (2 * _MAX_NEWTON + max(its, 1))
                                  * (enorm if enorm > 0 else 1e-10) ** -0.25, 0.2), 5.0)
            elif use8:
                fac = min(max(0.9 * (enorm if enorm > 0 else 1e-10) ** -0.125, 0.2), 5.0)
            else:
                fac = min(max(0.9 * (enorm if enorm > 0 else 1e-10) ** -0.2, 0.2), 5.0)
            h_new = h_try * fac
            if order8 and not implicit:  # no growth right after a rejection (Flow.run)
                if ok and rejected[r]:
                    h_new = min(h_new, h_try)
                rejected[r] = not ok
            if ok:  # accept (Flow._accept): the escape inside the step, the phases
                for c in range(5):  # (a copy, not the view z[r]: no reference to count)
                    zr[c] = z[r, c]
                if implicit:
                    dt = escape_poly(rd, vr + vd, unit, tr, zr, zi, qr, h_try, 0.0, zesc, zt,
                                     ft)
                elif use8:  # _dop853.clear_of_escape_one, else the extension (dense8_one)
                    g0 = rd - math.sqrt(zr[0] * zr[0] + zr[1] * zr[1])
                    g1 = rd - math.sqrt(zi[0] * zi[0] + zi[1] * zi[1])
                    dt = math.nan
                    for c in range(5):
                        zesc[c] = zi[c]
                    if not g0 + g1 > speed * h_try + _GAP_MARGIN * rd:
                        extension8(slide[r], ev, pe, pu, pp, table, scode, sparam, b, eps, zr,
                                   h_try, w0, k8, g8, q8, zt, cp)
                        dt = escape_poly(rd, vr + vd, unit, tr, zr, zi, q8, h_try, w0, zesc,
                                         zt, ft)
                else:
                    coefficients_into(k, qe)
                    dt = escape_poly(rd, vr + vd, unit, tr, zr, zi, qe, h_try, w0, zesc, zt,
                                     ft)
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
                        c0[r, c] = cst[nst, c]
                    for c in range(5):
                        f0[r, c] = f1[c]
                    fresh = at_break
                    if slide[r] >= 0:  # on the surface still, or off it: a side stopped
                        if alpha[r] > 0 and alpha[r] < 1:  # pushing in
                            x0, y0 = z[r, 0], z[r, 1]
                            project(scode[slide[r]], sparam[slide[r]], z[r])
                            # a rounding-size move keeps the step's end controls (Sliding)
                            if math.hypot(z[r, 0] - x0, z[r, 1] - y0) > keep:
                                fresh = True
                        else:
                            slide[r] = -1
                            fresh = True
                    if fresh:  # the controls anew (right of a breakpoint, or off a surface)
                        weight = evaluate(slide[r], ev, pe, pu, pp, table, scode, sparam, b,
                                       eps, z[r], c0[r], f0[r])
                        if slide[r] >= 0:
                            alpha[r] = weight
                if moved > 0:
                    h_new = min(h_new, h_try * (_SMOOTH_SHARE / moved))
                if kinked:  # the step after a cut at a kink: the band's (Flow.run)
                    h_new = max(min(h_new, 2 * left), h_back)
                if implicit:  # Stiff._implicit_done: the next guess, the way back
                    g_t[r] = t[r]
                    for c in range(5):
                        g_z[r, c] = z[r, c]
                    for i in range(3):
                        for c in range(5):
                            g_q[r, i, c] = qr[i, c]
                    g_h[r] = h_try
                    jac_age[r] += 1
                    if theta_r > _JACOBIAN_THETA:  # a slow contraction: the Jacobian anew
                        jac_age[r] = _JACOBIAN_AGE
                    if h_new * rho[r] <= 0.5 * STIFF_RATIO:
                        calm[r] += 1
                    else:
                        calm[r] = 0
                    if calm[r] >= STIFF_BACK_STEPS:
                        stiff[r] = False
                        calm[r] = 0
                        suspect[r] = 0
                    h[r] = h_new
                    continue
                # the stiffness test of an accepted explicit step (Stiff._explicit_done,
                # _stiff.stiffness): a play that turns stiff takes the implicit step
                # from its next trial on
                num = 0.0
                den = 0.0
                if use8:  # _dop853.stiffness8_one
                    for c in range(5):
                        dy = 0.0
                        for j in range(12):
                            if _DST8[j] != 0.0:
                                dy += _DST8[j] * k8[j, c]
                        num += ((k8[12, c] - k8[11, c]) / sscale[c]) ** 2
                        den += (dy / sscale[c]) ** 2
                else:
                    for c in range(5):
                        dy = 0.0
                        for j in range(6):
                            dy += _DSTIFF[j] * k[j, c]
                        num += ((k[6, c] - k[5, c]) / sscale[c]) ** 2
                        den += (dy / sscale[c]) ** 2
                ratio = math.sqrt(num) / math.sqrt(den) if den > 0 else 0.0
                if ratio > (STIFF_RATIO_8 if use8 else STIFF_RATIO):
                    suspect[r] += 1
                    calm[r] = 0
                else:
                    calm[r] += 1
                if calm[r] >= STIFF_CALM_STEPS:
                    suspect[r] = 0
                if suspect[r] >= STIFF_STEPS and not esc:  # the implicit step from now on
                    suspect[r] = 0
                    calm[r] = 0
                    stiff[r] = True
                    jac_age[r] = _JACOBIAN_AGE
                if (band > 0 and not stiff[r] and not esc and slide[r] < 0
                        and band_stiff(band, unit, z[r, 0], z[r, 1], h_new)):
                    stiff[r] = True  # flee's band, a known stiff mode (Flow.run)
                    suspect[r] = 0
                    calm[r] = 0
                    jac_age[r] = _JACOBIAN_AGE
            h[r] = h_new


def compiled_advance():
    """:func:`advance` compiled, its hot callees inlined (``_INLINE``), or None (the
    numpy path runs): the one build that :func:`stepper` and ``ddr-escape kernel --build``
    use."""
    return compiled.function(advance, inline=_INLINE)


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
    table = guess_table(games[0]) if games else _NO_TABLE
    if len(codes) > _SURFACES or max(len(fe[1]), len(fp[1])) > _PARAMETERS - 2:
        return None
    limits = (pair.game.evader_speed, pair.game.pursuer_speed)

    def padded(params):  # the clip's limits ride at the end
        return tuple(params) + (0.0,) * (_PARAMETERS - 2 - len(params)) + limits

    # tuples of one length for every pair (one compiled signature): values, not arrays, so
    # that the inlined strategies count no references (an atomic operation per use)
    return (fe[0], padded(fe[1]), fp[0], padded(fp[1]), table,
            tuple(codes) + (-1,) * (_SURFACES - len(codes)),
            tuple(params) + (0.0,) * (_SURFACES - len(params)))


def stepper(flow, err_scale: np.ndarray, max_move: float, max_turn: float):
    """The compiled :func:`advance` bound to ``flow`` (a :class:`~._flow.Flow`), or None.

    ``err_scale`` (5,) is the flow's RTOL times its error scale, ``max_move`` its longest
    move (of r_d) and ``max_turn`` its longest turn (rad) in one step. The returned
    ``run(rows, h, work) -> bool`` steps the plays of ``rows`` (:meth:`~._flow.Flow.run`'s
    step sizes and work counts) that are not in a window of holds.
    """
    if flow.out.tracks is not None or flow.progress is not None:
        return None
    forms = _pair_forms(flow.pair)
    if forms is None:
        return None
    fused = compiled_advance()
    if fused is None:
        return None
    game, out = flow.game, flow.out
    ev, pe, pu, pp, table, scode, sparam = forms
    rd = game.detection_radius

    # the stage rates of each play's last switch-free trial step; the numpy loop takes a
    # step's extension as polynomial coefficients (Flow.q_lo), which advance makes from them
    k_lo = np.zeros((flow.z.shape[0], 7, 5))

    def run(rows: np.ndarray, h: np.ndarray, work: np.ndarray) -> bool:
        """The plays of ``rows`` not in a window of holds to their next located switch,
        crossed (``Flow._cross``); False if there are none."""
        plain = rows[flow.hold_left[rows] <= 0]
        if plain.size == 0:
            return False
        status = np.empty(plain.size, dtype=np.int64)
        fused(plain, out.t, flow.z, flow.f0, flow.c0, h, flow.horizon, work,
              flow.max_steps, flow.loc, flow.lo, flow.hi, flow.z_lo, flow.f_lo, flow.c_lo,
              k_lo, flow.q_lo, flow.w_lo, flow.slide, flow.alpha, out.escape, out.steps,
              out.rot, out.trans, out.other, flow.breaks, status, game.evader_speed,
              game.pursuer_speed, game.half_axle, rd, flow.unit, flow.tol_t, err_scale,
              max_move * rd, max_turn, ev, pe, pu, pp, table, scode, sparam, SIDE * rd,
              flow.suspect, flow.calm, flow.scale, flow.stiff, flow.jac, flow.jac_age,
              flow.rho, flow.eta, flow.g_t, flow.g_z, flow.g_q, flow.g_h, flow.order8,
              flow.mode5, flow.rejected, flow.kink_band)
        over = plain[status == MAX_STEPS]
        if over.size:  # the message of Flow.run
            raise ValueError(
                f"max_steps: a play needs more than {flow.max_steps} steps of the "
                f"continuous-time engine by t = {float(np.max(out.t[over])):.6g} s (at most "
                "ddr_escape.model._policy.MAX_PLAY_STEPS); give a shorter max_time or a "
                "control_period")
        cross = plain[status == CROSS]
        if cross.size:
            flow._cross(cross)
        return True

    return run
