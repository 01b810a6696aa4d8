"""The rotation half of the per-state kernel: the residual and its solve.

The half of :mod:`ddr_escape.solution._kernel` (which re-exports it) for the rotation region.

The root of the residual G(s) of :mod:`._rotation`, by Newton steps kept inside a
shrinking bracket. For r >= b, G is strictly decreasing on the usable part (proof in
docs/paper-notes.md, "The rotation residual is monotone"), so the bracket is oriented
without evaluating its ends; only states with r < b evaluate them. Newton starts from
the game's table of the solution (:mod:`ddr_escape.solution._guess`) and the value is
taken from the last iterate. Written, like :mod:`ddr_escape.solution._kernel`, in what numba
compiles (floats, tuples, arrays and ``math``), in the units of the unit game (V_r = b = 1).
"""

from __future__ import annotations

import math

from ..model._policy import (
    EPS,
    NEAR_CIRCLE,
    NEWTON_ACCEPT_RATIO,
    NEWTON_ACCEPT_TOL,
    NEWTON_ITERATIONS,
    NEWTON_ULPS,
    ROTATION_SNAP,
)
from ._compensated import circle_gap

__all__ = ["excess_of", "guess_at", "residual", "rotation_controls", "rotation_one",
           "solve_rotation_one", "sin_cos_small", "SMALL_MOVE"]


def residual(s: float, r: float, beta: float, rd: float, rho: float, excess: float):
    """(G, dG/ds, T, τ_s, dT/ds, dτ_s/ds) at terminal angle s for the state r (sin β, cos β).

    Unit game: G in b, T (the rotation time β − asin(cos s / r) − s) and τ_s = cot s
    (eq. 20) in b/V_r, derivatives per rad. With c = cos s, the residual is
    G = √(r² − c²) − r_d + c (c − ρ_v)/sin s − ρ_v T, and its slope
    dG/ds = (c − ρ_v) (dT/ds + dτ_s/ds) with dT/ds = sin s / √(r² − c²) − 1 and
    dτ_s/ds = −1/sin² s.

    ``excess`` is r² − r_d² (b²), computed by the caller from the state's own x and y
    (compensated next to the circle, :func:`~ddr_escape.solution._compensated.circle_gap`).
    Next to the circle √(r² − c²) − r_d cancels; it is evaluated as
    (excess − c²)/(√(r² − c²) + r_d), so that G keeps its relative accuracy there (the
    rotation region meets the circle where ρ_v is small; docs/paper-notes.md).
    """
    cs, sn, gap, root, asin_q = _at_angle(s, r)
    return _residual_at(s, cs, sn, gap, root, asin_q, r, beta, rd, rho, excess)[:6]


def _asin_of(cs: float, r: float) -> float:
    """asin(cos s / r) (rad), π/2 where the quotient reaches 1."""
    q = cs / r
    return math.asin(q) if q < 1.0 else 0.5 * math.pi


def _at_angle(s: float, r: float):
    """(cos s, sin s, r² − cos² s, √(r² − cos² s) or 0, asin(cos s / r)) at s (rad), from libm.

    What the residual reads of s; ``_solve_rotation`` takes it at its start and wherever
    ``_moved`` does not carry it from the iterate before."""
    cs = math.cos(s)
    sn = math.sin(s)
    gap = (r - cs) * (r + cs)
    root = math.sqrt(gap) if gap > 0.0 else 0.0
    return cs, sn, gap, root, _asin_of(cs, r)


def _residual_at(s: float, cs: float, sn: float, gap: float, root: float, asin_q: float,
                 r: float, beta: float, rd: float, rho: float, excess: float):
    """:func:`residual`'s six values from s's trigonometry: cs, sn = cos s, sin s, gap =
    r² − cs² (b²) and root its square root (0 if gap <= 0), asin_q = asin(cs / r) (rad)."""
    inv_sn = 1.0 / sn
    tau_s = cs * inv_sn
    rot_t = beta - asin_q - s
    outside = (excess - cs * cs) / (root + rd) if gap > 0.0 else -rd  # √(r² − c²) − r_d
    g = outside + tau_s * (cs - rho) - rho * rot_t
    d_tau = -inv_sn * inv_sn
    d_rot = sn / root - 1.0 if root > 0.0 else math.inf
    return g, (cs - rho) * (d_rot + d_tau), rot_t, tau_s, d_rot, d_tau


SMALL_MOVE = 2.0 ** -8
"""rad: the moves of s (and of asin(cos s / r)) that ``_moved`` takes by series."""
_MOVES = 4
"""Consecutive moves by series before the trigonometry of s is evaluated afresh."""


def sin_cos_small(d: float):
    """(sin d, 1 − cos d) for |d| <= SMALL_MOVE by Taylor series (truncation below 1e-18
    relative: the next terms are d⁷/5040 and d⁸/40320)."""
    d2 = d * d
    return (d * (1.0 - d2 * (1.0 / 6.0) * (1.0 - d2 * (1.0 / 20.0))),
            0.5 * d2 * (1.0 - d2 * (1.0 / 12.0) * (1.0 - d2 * (1.0 / 30.0))))


def _moved(s: float, cs: float, sn: float, root: float, asin_q: float, t: float, r: float):
    """(cos t, sin t, r² − cos² t, its root, asin(cos t / r)) from those at s, or a
    non-positive gap if they must be evaluated directly.

    For |t − s| <= SMALL_MOVE by the angle-addition formulas (:func:`sin_cos_small`), and the
    arcsine by asin(a) − asin(a') = asin(w), w = a√(1 − a'²) − a'√(1 − a²) written without
    cancellation (w = (cos t − cos s)(cos t (cos t + cos s)/(root_s + root_t) + root_t)/r²),
    its series for |w| <= SMALL_MOVE (to w⁷, truncation below 1e-17 relative). Each move
    rounds like one evaluation of cos and sin: the same terminal angle to a few ulps.
    """
    d = t - s
    if not (abs(d) <= SMALL_MOVE and root > 0.0):
        return 0.0, 0.0, -1.0, 0.0, 0.0
    sd, cm = sin_cos_small(d)
    dc = -(cs * cm + sn * sd)
    c2 = cs + dc
    s2 = sn + (cs * sd - sn * cm)
    gap2 = (r - c2) * (r + c2)
    if not gap2 > 0.0:
        return 0.0, 0.0, -1.0, 0.0, 0.0
    root2 = math.sqrt(gap2)
    w = dc * (c2 * (c2 + cs) / (root + root2) + root2) / (r * r)
    if not abs(w) <= SMALL_MOVE:
        return 0.0, 0.0, -1.0, 0.0, 0.0
    w2 = w * w
    da = w * (1.0 + w2 * ((1.0 / 6.0) + w2 * ((3.0 / 40.0) + w2 * (5.0 / 112.0))))
    return c2, s2, gap2, root2, asin_q + da


def guess_at(table, r: float, beta: float, lo: float, hi: float) -> float:
    """The table's estimate of s at (r, β), kept in [lo, hi]: 1 over the bilinear
    estimate of 1/s.

    ``table`` is a 2-D array whose row 0 holds (r_0, 1/Δr, β_0, 1/Δβ) and whose rows
    1.. hold 1/s on the nodes (r_0 + i Δr, β_0 + j Δβ) (see :mod:`ddr_escape.solution._guess`).
    """
    nr = table.shape[0] - 1
    nb = table.shape[1]
    u = (r - table[0, 0]) * table[0, 1]
    v = (beta - table[0, 2]) * table[0, 3]
    u = min(max(u, 0.0), nr - 1.000001)
    v = min(max(v, 0.0), nb - 1.000001)
    i = int(u)
    j = int(v)
    fu = u - i
    fv = v - j
    a = table[1 + i, j] + fv * (table[1 + i, j + 1] - table[1 + i, j])
    c = table[2 + i, j] + fv * (table[2 + i, j + 1] - table[2 + i, j])
    s = 1.0 / (a + fu * (c - a))
    return min(max(s, lo), hi)


def solve_rotation_one(r: float, beta: float, lo: float, hi: float, s: float, rd: float,
                       rho: float, excess: float):
    """(s, T, τ_s, evaluations): the root of G in [lo, hi] from the start s (unit game).

    A Newton step that leaves the bracket is replaced by bisection; the iteration
    stops once a step is below NEWTON_ULPS ulps of s, and returns that iterate's own T
    and τ_s, or takes a step that quadratic convergence shows to be the last
    (NEWTON_ACCEPT_RATIO, NEWTON_ACCEPT_TOL; docs/paper-notes.md, gap 10) and carries T
    and τ_s to it to first order. Where the bracket holds no sign change the iterate
    ends at the end where the root lies beyond (the state is on the edge of the
    rotation region). ``excess`` is r² − r_d² (:func:`residual`).

    The first iterate's cos s, sin s and asin(cos s / r) are evaluated; the next ones'
    are moved from the iterate before by series where the step is short (``_moved``,
    at most _MOVES in a row): a residual evaluation then costs a square root and a few
    divisions, no trigonometry (``_solve_rotation``).
    """
    return _solve_rotation(r, beta, lo, hi, s, rd, rho, excess)[:4]


def _solve_rotation(r: float, beta: float, lo: float, hi: float, s: float, rd: float,
                    rho: float, excess: float):
    """:func:`solve_rotation_one`'s (s, T, τ_s, evaluations) and the last evaluated
    iterate's cos s and √(r² − cos² s), with the move of s that the last step carried T
    to (0 if none): what :func:`rotation_controls` needs for the costate angle."""
    evals = 0
    if r >= 1.0:
        rising = False  # G decreases for r >= b (docs/paper-notes.md)
    else:
        g_lo = residual(lo, r, beta, rd, rho, excess)[0]
        g_hi = residual(hi, r, beta, rd, rho, excess)[0]
        evals += 2
        rising = g_hi >= g_lo
    rot_t = 0.0
    tau_s = 0.0
    carried = 0.0
    d_rot = 0.0
    converged = False
    last = math.inf  # the previous Newton step, or inf after a bisection
    cs, sn, gap, root, asin_q = _at_angle(s, r)
    moves = 0
    for _ in range(NEWTON_ITERATIONS):
        g, slope, rot_t, tau_s, d_rot, d_tau = _residual_at(s, cs, sn, gap, root, asin_q, r,
                                                            beta, rd, rho, excess)
        evals += 1
        if g == 0.0:
            converged = True
            break
        if (g < 0.0) == rising:
            lo = s
        else:
            hi = s
        if math.isfinite(slope) and slope != 0.0:
            newton = s - g / slope
        else:
            newton = math.nan
        tiny = NEWTON_ULPS * EPS * abs(s)
        step = abs(newton - s)
        if step <= tiny or hi - lo <= tiny:
            converged = True
            break
        if lo < newton < hi:
            if (last < math.inf and step <= NEWTON_ACCEPT_RATIO * last
                    and step * step * step <= NEWTON_ACCEPT_TOL * tiny * last * last):
                # quadratic convergence: this step leaves an error of about step³/last²,
                # below the tolerance; take it, and carry T and τ_s to first order
                carried = newton - s
                rot_t += d_rot * carried
                tau_s += d_tau * carried
                s = newton
                converged = True
                break
            last = step
            nxt = newton
        else:
            last = math.inf
            nxt = 0.5 * (lo + hi)
        moved = _moved(s, cs, sn, root, asin_q, nxt, r) if moves < _MOVES else (
            0.0, 0.0, -1.0, 0.0, 0.0)
        s = nxt
        if moved[2] > 0.0:
            cs, sn, gap, root, asin_q = moved
            moves += 1
        else:
            cs, sn, gap, root, asin_q = _at_angle(s, r)
            moves = 0
    if not converged:  # out of iterations (never seen): the phases of the last iterate
        rot_t, tau_s = residual(s, r, beta, rd, rho, excess)[2:4]
        return s, rot_t, tau_s, evals, math.nan, math.nan, 0.0
    return s, rot_t, tau_s, evals, cs, root, carried * (1.0 + d_rot)


def excess_of(X: float, Y: float, r: float, rd: float) -> float:
    """X² + Y² − r_d² (b²): compensated next to the circle.

    As :func:`~ddr_escape.solution._kernel.primary_one` computes it.
    """
    if r > NEAR_CIRCLE * rd:
        return circle_gap(X, Y, rd)
    return (r - rd) * (r + rd)


def rotation_one(r: float, beta: float, lo: float, hi: float, s0: float, rd: float,
                 rho: float, excess: float):
    """The answer of :func:`~ddr_escape.solution._kernel.fold_one` for a rotation-region state.

    Newton starts at s0.

    ``excess`` is X² + Y² − r_d² (:func:`excess_of`).
    """
    s, rot_t, tau_s, evals = solve_rotation_one(r, beta, lo, hi, s0, rd, rho, excess)
    rot_t = max(rot_t, 0.0)
    if rot_t <= ROTATION_SNAP * EPS * (1.0 + r):  # on the surface: the play translates at
        return tau_s + rot_t, s, 0.0, tau_s + rot_t, math.nan, 2, evals  # once; V keeps T
    return tau_s + rot_t, s, rot_t, tau_s, math.nan, 0, evals


def rotation_controls(r: float, beta: float, lo: float, hi: float, s0: float, rd: float,
                      rho: float, excess: float):
    """(value, s, T, flags, c, root, δ): :func:`rotation_one`'s value, s, T and flags, and
    what the costate angle φ = s + T (eq. 21) needs: the last evaluated iterate's c = cos s
    and root = √(r² − c²) (NaN and 0 if there is none), and δ the move of φ from that
    iterate's own (rad; the last step carried T to first order).

    φ = β − asin(c / r) by T's definition, so sin φ and cos φ are those of a difference of
    two angles whose own are known: (sin β, cos β) = (X, Y)/r and those of asin(c / r),
    (c, root)/r (:func:`ddr_escape.solution._kernel.play_controls_one` turns that by δ
    with :func:`sin_cos_small` and normalises it).
    """
    s, rot_t, tau_s, evals, cs, root, dphi = _solve_rotation(r, beta, lo, hi, s0, rd, rho,
                                                             excess)
    rot_t = max(rot_t, 0.0)
    if rot_t <= ROTATION_SNAP * EPS * (1.0 + r):  # on the surface: the play translates
        return tau_s + rot_t, s, 0.0, 2, cs, root, dphi
    return tau_s + rot_t, s, rot_t, 0, cs, root, dphi
