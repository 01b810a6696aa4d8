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

__all__ = ["excess_of", "guess_at", "residual", "rotation_one", "solve_rotation_one"]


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
    cs = math.cos(s)
    sn = math.sin(s)
    gap = (r - cs) * (r + cs)
    root = math.sqrt(gap) if gap > 0.0 else 0.0
    q = cs / r
    asin_q = math.asin(q) if q < 1.0 else 0.5 * math.pi
    inv_sn = 1.0 / sn
    tau_s = cs * inv_sn
    rot_t = beta - asin_q - s
    outside = (excess - cs * cs) / (root + rd) if gap > 0.0 else -rd  # √(r² − c²) − r_d
    g = outside + tau_s * (cs - rho) - rho * rot_t
    d_tau = -inv_sn * inv_sn
    d_rot = sn / root - 1.0 if root > 0.0 else math.inf
    return g, (cs - rho) * (d_rot + d_tau), rot_t, tau_s, d_rot, d_tau


def guess_at(table, r: float, beta: float, lo: float, hi: float) -> float:
    """The table's bilinear estimate of s at (r, β), kept in [lo, hi].

    ``table`` is a 2-D array whose row 0 holds (r_0, 1/Δr, β_0, 1/Δβ) and whose rows
    1.. hold s on the nodes (r_0 + i Δr, β_0 + j Δβ) (see :mod:`ddr_escape.solution._guess`).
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
    s = a + fu * (c - a)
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
    """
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
    converged = False
    last = math.inf  # the previous Newton step, or inf after a bisection
    for _ in range(NEWTON_ITERATIONS):
        g, slope, rot_t, tau_s, d_rot, d_tau = residual(s, r, beta, rd, rho, excess)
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
                rot_t += d_rot * (newton - s)
                tau_s += d_tau * (newton - s)
                s = newton
                converged = True
                break
            last = step
            s = newton
        else:
            last = math.inf
            s = 0.5 * (lo + hi)
    if not converged:  # out of iterations (never seen): the phases of the last iterate
        rot_t, tau_s = residual(s, r, beta, rd, rho, excess)[2:4]
    return s, rot_t, tau_s, evals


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
