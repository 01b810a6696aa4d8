"""The fused step's batched passes: the primary region's closed forms over many plays at once.

:func:`ddr_escape.envs._fused.step_rows` evaluates the optimal play (and, for the
fixed-point step of the reply, the cheap heading) at several reduced points per play. Most
of them lie in the primary region, away from the circle, where
:func:`~ddr_escape.envs._period_kernel.evaluate` and
:func:`~ddr_escape.envs._period_kernel.direction_guess` reduce to the closed form of
:func:`ddr_escape.solution._kernel.primary_one` (eq. 18's root) and a few products. The
passes here run that closed form over a whole block of points without a branch (selects
only), so that the compiler vectorises them (four points per instruction on AVX2), and flag
the points it does not settle (rotation region, next to or outside the circle, at the
centre, on the closed form's edge cases, not finite); the caller runs the scalar functions
on those. For a point it settles, a pass computes the scalar function's operations in the
same order, so its results are the same bits (as pass 1 of
:func:`ddr_escape.solution._kernel.value_many` is :func:`~ddr_escape.solution._kernel.fold_one`'s;
tested through the fused step against the per-play reply, ``tests/envs/test_fused.py``).

The module also holds the layout of the fused step's scratch (a row per quantity, a column per
play of a block) and :func:`arc_pass`, the period's arc and the held direction's candidate over
a block, which reads and writes that scratch through one flat array at constant offsets: a
loop on one array whose accesses are a known distance apart needs no runtime alias check, so
the compiler vectorises it (numba marks no array ``noalias``; with the rows as separate arrays
the checks would be past LLVM's limit).
"""

from __future__ import annotations

import math

import numpy as np

from ..model._policy import NEAR_CIRCLE, NEWTON_ITERATIONS, TRANSITION_TOL
from ..solution._kernel import guess_at
from ._period_kernel import (
    arc_poly,
    direction_heading,
    direction_start,
    evaluate_rotation,
    evaluate_start,
    rotation_angles,
)
from ._period_reply import held_candidate
from ._period_rotation import newton_step, residual_poly, rising_of

__all__ = ["BLOCK", "WORK_ROWS", "arc_pass", "direction_hard", "direction_pass", "evaluate_pass",
           "rotation_finish", "rotation_pass", "rotation_start"]

BLOCK = 256
"""Plays per block of :func:`ddr_escape.envs._fused.step_rows` (its passes run block by block;
the scratch ``work`` is (:data:`WORK_ROWS`, BLOCK), whatever the number of plays)."""
# rows of the scratch ``work`` (one row per quantity, a column per play of the block)
_XP, _YP, _EX, _EY, _TH, _SN, _CS, _U1, _U2, _DUR, _LIVE, _ACTIVE = range(12)
_C = 12  # the chosen candidate: (wx, wy, x_p, y_p, x, y), rows _C .. _C + 5
_DX, _DY, _HARD = 18, 19, 20  # the cheap heading, and the points the batched pass leaves
_P = 21  # the play at the candidate: (value, region, u1, u2, p_x, p_y), rows _P .. _P + 5
_CHORD = 27  # the play's column in the chord rows below (-1: the disk misses the surface)
_CP, _CM = 28, 34  # the chord's ends' candidates (6 rows each; packed: a column per chord)
_PP, _PM = 40, 46  # the plays there (6 rows each, packed)
_HP, _HM = 52, 53  # the batched pass's leftovers at the chord's ends (packed)
# the rotation solves of a block (rotation_pass), a lane per solve, up to 3 BLOCK lanes (the
# candidates and both chord ends): each quantity in 3 rows, lane l at column l of the first
# (the flat index row * BLOCK + l): the iterate s, the bracket, the last Newton step, whether
# G rises, the radius, the polar angle, r² − r_d², T, τ_s, whether the lane still iterates,
# the flat indices of the point's candidate and of its play in ``work``, and the folded
# state (X, Y); direction_hard's lanes use the rows of X, Y, the radius, hi and last (for the
# signs sx, sy), β, lo, T and τ_s
(_QS, _QLO, _QHI, _QLAST, _QRISE, _QR, _QB, _QX, _QT, _QTAU, _QON, _QSRC, _QDST, _QXX,
 _QYY) = range(54, 54 + 3 * 15, 3)
WORK_ROWS = 54 + 3 * 15
"""Rows of the fused step's scratch."""
_DENSE = 2
"""Newton iterations that :func:`rotation_pass` runs over all its lanes at once (the solve
from the table's start converges in 2 for all but a few in a thousand: those go on alone)."""
_UINT = np.uint64  # (unsigned indices: numba adds no negative-index fix)


def _at(row: int):
    """The flat index of (row, 0) of the scratch (an unsigned constant for numba)."""
    return _UINT(row * BLOCK)


_R_XP, _R_YP, _R_EX, _R_EY, _R_TH, _R_SN, _R_CS = (_at(r) for r in range(_XP, _CS + 1))
_R_U1, _R_U2, _R_DUR, _R_DX, _R_DY, _R_HARD = (_at(r) for r in (_U1, _U2, _DUR, _DX, _DY,
                                                                _HARD))
_R_C0, _R_C1, _R_C2, _R_C3, _R_C4, _R_C5 = (_at(r) for r in range(_C, _C + 6))
(_R_QS, _R_QLO, _R_QHI, _R_QLAST, _R_QRISE, _R_QR, _R_QB, _R_QX, _R_QT, _R_QTAU, _R_QON,
 _R_QXX, _R_QYY) = (_at(r) for r in (_QS, _QLO, _QHI, _QLAST, _QRISE, _QR, _QB, _QX, _QT,
                                     _QTAU, _QON, _QXX, _QYY))


def arc_pass(flat, count: int, b: float, vd: float) -> None:
    """The arc of each play of the block and the candidate of its held direction, k <
    ``count``: :func:`~ddr_escape.envs._period_reply.reply_arc` and
    :func:`~ddr_escape.envs._period_reply.held_candidate` by their polynomials
    (:func:`~ddr_escape.envs._period_kernel.arc_poly`, the same bits where they hold).

    ``flat`` is the scratch ``work`` flattened; the pass reads the pursuer's position (rows
    ``_XP``, ``_YP``), the robot's state (``_EX``, ``_EY``, ``_TH``: overwritten by its end),
    the wheels (``_U1``, ``_U2``, m/s), the period (``_DUR``, s) and the held world direction
    (``_DX``, ``_DY``), and writes the end frame (``_SN``, ``_CS``), the candidate (``_C`` ..
    ``_C + 5``) and ``_HARD`` (1.0 where the polynomials do not hold: the caller recomputes
    those plays by the scalar functions)."""
    for i in range(count):
        k = _UINT(i)
        xp = flat[_R_XP + k]
        yp = flat[_R_YP + k]
        dur = flat[_R_DUR + k]
        ex, ey, th, sn, cs, exact = arc_poly(flat[_R_EX + k], flat[_R_EY + k],
                                             flat[_R_TH + k], flat[_R_U1 + k],
                                             flat[_R_U2 + k], b, dur)
        c = held_candidate(xp, yp, dur, flat[_R_DX + k], flat[_R_DY + k], ex, ey, sn, cs, vd)
        flat[_R_EX + k] = ex
        flat[_R_EY + k] = ey
        flat[_R_TH + k] = th
        flat[_R_SN + k] = sn
        flat[_R_CS + k] = cs
        flat[_R_C0 + k] = c[0]
        flat[_R_C1 + k] = c[1]
        flat[_R_C2 + k] = c[2]
        flat[_R_C3 + k] = c[3]
        flat[_R_C4 + k] = c[4]
        flat[_R_C5 + k] = c[5]
        flat[_R_HARD + k] = 0.0 if exact else 1.0


def _primary(ax: float, ay: float, b: float, rdu: float, rho: float):
    """(X, along, norm, tau, settled) of the closed form at |x|, |y| (m), branch-free: X in
    b, along = Y + tau and norm = |(X, along)| (the optimal pursuer's heading is -(X, along) /
    norm up to the signs of :func:`_signs`), tau in b/V_r, settled whether the point is one
    that ``primary_one`` solves in closed form away from the circle (then tau is its root,
    the same bits)."""
    X = ax / b  # (ax / 1.0 is ax: the scalar path's "if b != 1" is the same bits)
    Y = ay / b
    ru = math.sqrt(X * X + Y * Y)
    a_coef = (1.0 - rho) * (1.0 + rho)
    half_b = Y - rdu * rho
    c = min((ru - rdu) * (ru + rdu), 0.0)
    disc = math.sqrt(max(half_b * half_b - a_coef * c, 0.0))
    # both roots' forms, then the stable one (the 1.0 keeps the unused form's denominator
    # from vanishing: no branch)
    far = -c / (half_b + disc + (1.0 if half_b <= 0.0 else 0.0))
    close = (disc - half_b) / a_coef
    tau = far if half_b > 0.0 else close
    reach = rdu + tau * rho
    along = Y + tau
    slack = along - tau * X
    tol = TRANSITION_TOL * (1.0 + rdu) * reach
    settled = ((ru <= NEAR_CIRCLE * rdu) & (along > rho * reach) & (slack >= -tol)
               & (tau > 0.0))
    return X, along, math.sqrt(X * X + along * along), tau, settled


def _signs(x: float, y: float, upper: bool):
    """(s_x, s_y), the signs of the side of (x, y): ``upper``, the dispersal surface y = 0
    counts as y > 0."""
    sx = -1.0 if x < 0 else 1.0
    if upper:
        sy = -1.0 if y < 0 else 1.0
    else:
        sy = 1.0 if y > 0 else -1.0
    return sx, sy


def evaluate_pass(xs, ys, count: int, vr: float, b: float, rd: float, rho: float,
                  upper: bool, value, region, u1, u2, px, py, hard) -> None:
    """:func:`~ddr_escape.envs._period_kernel.evaluate` at the points (xs[k], ys[k]), m, k <
    ``count``, where the closed form settles them; ``hard[k]`` is set (1.0) where it does
    not, and the outputs there are to be written by the scalar function."""
    rdu = rd / b
    scale = b / vr
    for k in range(count):
        x = xs[k]
        y = ys[k]
        X, along, norm, tau, settled = _primary(abs(x), abs(y), b, rdu, rho)
        sin_p = X / norm
        cos_p = along / norm
        sx, sy = _signs(x, y, upper)
        value[k] = tau * scale
        region[k] = 4.0 if y == 0.0 else 1.0
        u = -sy * vr
        u1[k] = u
        u2[k] = u
        px[k] = -sx * sin_p
        py[k] = -sy * cos_p
        hard[k] = 0.0 if settled else 1.0


def direction_pass(xs, ys, count: int, b: float, rd: float, rho: float, upper: bool, dx, dy,
                   hard) -> None:
    """:func:`~ddr_escape.envs._period_kernel.direction_guess` at (xs[k], ys[k]), m, as
    :func:`evaluate_pass` (``hard`` where the scalar function is to run)."""
    rdu = rd / b
    for k in range(count):
        x = xs[k]
        y = ys[k]
        X, along, norm, _, settled = _primary(abs(x), abs(y), b, rdu, rho)
        sx, sy = _signs(x, y, upper)
        dx[k] = -sx * (X / norm)
        dy[k] = -sy * (along / norm)
        hard[k] = 0.0 if settled else 1.0


def _put_play(flat, dst: int, value: float, region: int, u1: float, u2: float, px: float,
              py: float) -> None:
    """A play (value s, region code, u1, u2 m/s, p_x, p_y) into the scratch at the flat
    indices ``dst`` + (0 .. 5) ``BLOCK`` (its six rows, one column)."""
    flat[dst] = value
    flat[dst + BLOCK] = region
    flat[dst + 2 * BLOCK] = u1
    flat[dst + 3 * BLOCK] = u2
    flat[dst + 4 * BLOCK] = px
    flat[dst + 5 * BLOCK] = py


def rotation_start(flat, lanes: int, src: int, dst: int, vr: float, vd: float, b: float,
                   rd: float, rho: float, s_c: float, s_d: float, upper: bool, table) -> int:
    """:func:`~ddr_escape.envs._period_kernel.evaluate` at the candidate whose reduced state
    is at the flat indices ``src`` + (4, 5) ``BLOCK`` of the scratch, its play to go to
    ``dst`` + (0 .. 5) ``BLOCK``: written there at once (by
    :func:`~ddr_escape.envs._period_kernel.evaluate_start`) if the point is not in the
    rotation region, else the solve's input made lane ``lanes`` of :func:`rotation_pass`.
    Returns the number of lanes."""
    x = flat[src + 4 * BLOCK]
    y = flat[src + 5 * BLOCK]
    pre = evaluate_start(x, y, vr, vd, b, rd, rho, s_c, s_d, upper, table)
    if not pre[0]:
        _put_play(flat, dst, pre[1], pre[2], pre[3], pre[4], pre[5], pre[6])
        return lanes
    lane = lanes  # (the lane's quantities at (row + l) in the rows' flat numbering)
    flat[_QR * BLOCK + lane] = pre[7]
    flat[_QXX * BLOCK + lane] = pre[8]
    flat[_QYY * BLOCK + lane] = pre[9]
    flat[_QX * BLOCK + lane] = pre[10]
    flat[_QSRC * BLOCK + lane] = float(src)
    flat[_QDST * BLOCK + lane] = float(dst)
    return lanes + 1


def _inputs(flat, count: int, s_c: float, s_d: float, table, start) -> None:
    """:func:`~ddr_escape.envs._period_kernel.rotation_inputs` of lanes 0 .. ``count`` - 1
    (rows X, Y, the radius): β and lo into their rows, all lanes at once (vectorised), then
    the table's start into the row at flat ``start``, one by one (its look-up, a gather,
    kept out of the vectorised loop); the same operations."""
    for i in range(count):
        k = _UINT(i)
        beta, lo = rotation_angles(flat[_R_QXX + k], flat[_R_QYY + k], flat[_R_QR + k], s_c,
                                   s_d)
        flat[_R_QB + k] = beta
        flat[_R_QLO + k] = lo
    for i in range(count):
        k = _UINT(i)
        flat[start + k] = guess_at(table, flat[_R_QR + k], flat[_R_QB + k], flat[_R_QLO + k],
                                   s_d)


def rotation_pass(flat, count: int, rd: float, rho: float, s_c: float, s_d: float,
                  table) -> None:
    """The rotation solves of lanes 0 .. ``count`` - 1 (:func:`rotation_start`; ``rd`` is
    r_d/b): :func:`~ddr_escape.envs._period_kernel.evaluate`'s solve,
    :func:`~ddr_escape.envs._period_rotation.solve_rotation_poly`, iteration by iteration
    over all lanes at once (:func:`~ddr_escape.envs._period_rotation.newton_step`, without
    a branch: vectorised), a lane that is done keeping its answer; the few lanes not done
    after ``_DENSE`` iterations go on one at a time. The same steps per lane, so the same
    bits as the solve of one point."""
    _inputs(flat, count, s_c, s_d, table, _R_QS)  # the solve's inputs (rotation_inputs)
    for i in range(count):
        k = _UINT(i)
        flat[_R_QHI + k] = s_d
        flat[_R_QRISE + k] = 0.0
        flat[_R_QLAST + k] = math.inf
        flat[_R_QT + k] = 0.0
        flat[_R_QTAU + k] = 0.0
        flat[_R_QON + k] = 1.0
    for i in range(count):  # whether G rises: r < b only (two evaluations), one at a time
        k = _UINT(i)
        r = flat[_R_QR + k]
        if r < 1.0 and rising_of(r, flat[_R_QB + k], flat[_R_QLO + k], s_d, rd, rho,
                                 flat[_R_QX + k]):
            flat[_R_QRISE + k] = 1.0
    for _ in range(_DENSE):
        for i in range(count):
            k = _UINT(i)
            on = flat[_R_QON + k] != 0.0
            s0 = flat[_R_QS + k]
            lo0 = flat[_R_QLO + k]
            hi0 = flat[_R_QHI + k]
            last0 = flat[_R_QLAST + k]
            s, lo, hi, last, rot_t, tau_s, done = newton_step(
                s0, lo0, hi0, last0, flat[_R_QRISE + k] != 0.0, flat[_R_QR + k],
                flat[_R_QB + k], rd, rho, flat[_R_QX + k])
            flat[_R_QS + k] = s if on else s0
            flat[_R_QLO + k] = lo if on else lo0
            flat[_R_QHI + k] = hi if on else hi0
            flat[_R_QLAST + k] = last if on else last0
            flat[_R_QT + k] = rot_t if on else flat[_R_QT + k]
            flat[_R_QTAU + k] = tau_s if on else flat[_R_QTAU + k]
            flat[_R_QON + k] = 0.0 if (on & done) else flat[_R_QON + k]
    for i in range(count):  # the lanes not done: on alone, as solve_rotation_poly goes on
        k = _UINT(i)
        if flat[_R_QON + k] == 0.0:
            continue
        s = flat[_R_QS + k]
        lo = flat[_R_QLO + k]
        hi = flat[_R_QHI + k]
        last = flat[_R_QLAST + k]
        rising = flat[_R_QRISE + k] != 0.0
        r = flat[_R_QR + k]
        beta = flat[_R_QB + k]
        excess = flat[_R_QX + k]
        done = False
        rot_t = tau_s = 0.0
        for _ in range(NEWTON_ITERATIONS - _DENSE):
            s, lo, hi, last, rot_t, tau_s, done = newton_step(s, lo, hi, last, rising, r,
                                                              beta, rd, rho, excess)
            if done:
                break
        if not done:  # out of iterations (never seen): the phases of the last iterate
            rot_t, tau_s = residual_poly(s, r, beta, rd, rho, excess)[2:4]
        flat[_R_QS + k] = s
        flat[_R_QT + k] = rot_t
        flat[_R_QTAU + k] = tau_s


def rotation_finish(flat, count: int, vr: float, b: float, upper: bool) -> None:
    """The plays of lanes 0 .. ``count`` - 1 from their solves (:func:`rotation_pass`), by
    :func:`~ddr_escape.envs._period_kernel.evaluate_rotation`, written where
    :func:`rotation_start` said."""
    for lane in range(count):
        src = int(flat[_QSRC * BLOCK + lane])
        dst = int(flat[_QDST * BLOCK + lane])
        p = evaluate_rotation(flat[src + 4 * BLOCK], flat[src + 5 * BLOCK],
                              flat[_QR * BLOCK + lane], flat[_QS * BLOCK + lane],
                              flat[_QT * BLOCK + lane], flat[_QTAU * BLOCK + lane], vr, b,
                              upper)
        _put_play(flat, dst, p[0], p[1], p[2], p[3], p[4], p[5])


def direction_hard(flat, active, hard, count: int, xs: int, dst: int, b: float, rd: float,
                   rho: float, s_c: float, s_d: float, upper: bool, table) -> None:
    """:func:`~ddr_escape.envs._period_kernel.direction_guess` at the points k < ``count``
    that :func:`direction_pass` left (``hard``) and that are ``active`` (rows' flat
    indices), the reduced (x, y) at flat ``xs`` + k and ``xs`` + BLOCK + k, the direction
    to ``dst`` + k and ``dst`` + BLOCK + k: :func:`~ddr_escape.envs._period_kernel.direction_start`
    one by one, then :func:`~ddr_escape.envs._period_kernel.direction_rotation` for the
    rotation region's points all at once (lanes as :func:`rotation_start`'s: rows X, Y, the
    radius, and those of the bracket's upper end and the last step for the signs)."""
    lanes = 0
    for k in range(count):
        if flat[active + k] == 0.0 or flat[hard + k] == 0.0:
            continue
        pre = direction_start(flat[xs + k], flat[xs + BLOCK + k], b, rd, rho, upper)
        if not pre[0]:
            flat[dst + k] = pre[1]
            flat[dst + BLOCK + k] = pre[2]
            continue
        flat[_QXX * BLOCK + lanes] = pre[3]
        flat[_QYY * BLOCK + lanes] = pre[4]
        flat[_QR * BLOCK + lanes] = pre[5]
        flat[_QHI * BLOCK + lanes] = pre[6]
        flat[_QLAST * BLOCK + lanes] = pre[7]
        flat[_QDST * BLOCK + lanes] = float(dst + k)
        lanes += 1
    _inputs(flat, lanes, s_c, s_d, table, _R_QTAU)  # the table's s (the solve's start)
    for i in range(lanes):  # its heading
        k = _UINT(i)
        dx, dy = direction_heading(flat[_R_QXX + k], flat[_R_QYY + k], flat[_R_QR + k],
                                   flat[_R_QHI + k], flat[_R_QLAST + k], flat[_R_QTAU + k])
        flat[_R_QT + k] = dx
        flat[_R_QTAU + k] = dy
    for lane in range(lanes):
        at = int(flat[_QDST * BLOCK + lane])
        flat[at] = flat[_QT * BLOCK + lane]
        flat[at + BLOCK] = flat[_QTAU * BLOCK + lane]
