"""The one-period reply's rotation solve without libm: our own arctangent, sine and cosine.

The optimal play at a rotation-region state (:func:`ddr_escape.envs._period_kernel.evaluate`)
solves the residual G(s) of :mod:`ddr_escape.solution._rotation` for the terminal angle s.
The value kernel's solve (:func:`ddr_escape.solution._kernel.rotation_one`) takes, per
evaluation of G, libm's cos s, sin s and asin(cos s / r), and around the solve atan2 for the
state's polar angle β, acos r for the bracket and the sine and cosine of the costate angle
φ = s + T: in the vector environment's step these calls were most of the time of a
rotation-region play (docs/benchmarks.md). Here the same solve, step for step (the same
bracket, Newton steps, stopping rule and last-step rule, so the same number of evaluations),
takes them in plain arithmetic:

* sin s and cos s together from :func:`~._period_kernel.sincos_poly` (one reduction;
  within an ulp of libm's);
* asin q = atan2(q, √(1 − q²)) = atan2(cos s, √(r² − cos² s)) (the root the residual
  takes anyway), acos r = atan2(√((1 − r)(1 + r)), r), and β = atan2(X, Y), all by
  :func:`atan2_pos`, fdlibm's arctangent (Sun's ``s_atan.c``: a reduction by four
  breakpoints and an odd polynomial of degree 23, under an ulp) for y, x >= 0.

So the answer is the value kernel's to a few ulps of s (a few 1e-16 rad, the value to
about 1e-15 of it: tested against it), not bit for bit; CPython and the compiled code give
the same bits (plain float arithmetic and sqrt), so the fused step and the per-play reply
(its twin) still agree bit for bit. The Newton loop is the value kernel's
(:func:`ddr_escape.solution._kernel_rotation.solve_rotation_one`) with this residual: a
copy, because numba compiles a call to the residual there, not a function passed in; a
test runs the two side by side (the same evaluations, the same s to a few ulps).
"""

from __future__ import annotations

import math

from ..model._policy import (
    EPS,
    NEWTON_ACCEPT_RATIO,
    NEWTON_ACCEPT_TOL,
    NEWTON_ITERATIONS,
    NEWTON_ULPS,
    ROTATION_SNAP,
)
from ._trig import atan2_pos, sincos_poly

__all__ = ["residual_poly", "rotation_poly", "solve_rotation_poly"]

def residual_poly(s: float, r: float, beta: float, rd: float, rho: float, excess: float):
    """:func:`ddr_escape.solution._kernel_rotation.residual`'s (G, dG/ds, T, τ_s, dT/ds,
    dτ_s/ds) at s (its formulas, unit game), with sin s and cos s by
    :func:`~._period_kernel.sincos_poly` and asin(cos s / r) by :func:`atan2_pos`."""
    sn, cs = sincos_poly(s)
    gap = (r - cs) * (r + cs)
    root = math.sqrt(gap) if gap > 0.0 else 0.0
    asin_q = atan2_pos(cs, root) if cs < r else 0.5 * math.pi  # asin(cos s / r)
    inv_sn = 1.0 / sn
    tau_s = cs * inv_sn
    rot_t = beta - asin_q - s
    outside = (excess - cs * cs) / (root + rd) if gap > 0.0 else -rd  # √(r² − c²) − r_d
    g = outside + tau_s * (cs - rho) - rho * rot_t
    d_tau = -inv_sn * inv_sn
    d_rot = sn / root - 1.0 if root > 0.0 else math.inf
    return g, (cs - rho) * (d_rot + d_tau), rot_t, tau_s, d_rot, d_tau


def solve_rotation_poly(r: float, beta: float, lo: float, hi: float, s: float, rd: float,
                        rho: float, excess: float):
    """(s, T, τ_s, evaluations): :func:`ddr_escape.solution._kernel_rotation.solve_rotation_one`
    with :func:`residual_poly` (its bracket, steps and stopping rules, line for line)."""
    evals = 0
    if r >= 1.0:
        rising = False  # G decreases for r >= b (docs/paper-notes.md)
    else:
        g_lo = residual_poly(lo, r, beta, rd, rho, excess)[0]
        g_hi = residual_poly(hi, r, beta, rd, rho, excess)[0]
        evals += 2
        rising = g_hi >= g_lo
    rot_t = 0.0
    tau_s = 0.0
    converged = False
    last = math.inf  # the previous Newton step, or inf after a bisection
    for _ in range(NEWTON_ITERATIONS):
        g, slope, rot_t, tau_s, d_rot, d_tau = residual_poly(s, r, beta, rd, rho, excess)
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
                rot_t += d_rot * (newton - s)  # the last step, T and τ_s to first order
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
        rot_t, tau_s = residual_poly(s, r, beta, rd, rho, excess)[2:4]
    return s, rot_t, tau_s, evals


def rotation_poly(r: float, beta: float, lo: float, hi: float, s0: float, rd: float,
                  rho: float, excess: float):
    """:func:`ddr_escape.solution._kernel_rotation.rotation_one` by
    :func:`solve_rotation_poly`: ``(value, s, T, τ_s + T or τ_s, nan, flags, evaluations)``
    (unit game; flags 2 on the transition surface, else 0)."""
    s, rot_t, tau_s, evals = solve_rotation_poly(r, beta, lo, hi, s0, rd, rho, excess)
    rot_t = max(rot_t, 0.0)
    if rot_t <= ROTATION_SNAP * EPS * (1.0 + r):  # on the surface: the play translates at
        return tau_s + rot_t, s, 0.0, tau_s + rot_t, math.nan, 2, evals  # once; V keeps T
    return tau_s + rot_t, s, rot_t, tau_s, math.nan, 0, evals
