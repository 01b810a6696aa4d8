"""The one-period reply's rotation solve without libm: our own arctangent, sine and cosine.

The optimal play at a rotation-region state (:func:`ddr_escape.envs._period_kernel.evaluate`)
solves the residual G(s) of :mod:`ddr_escape.solution._rotation` for the terminal angle s.
The value kernel's solve (:func:`ddr_escape.solution._kernel.rotation_one`) takes, per
evaluation of G, libm's cos s, sin s and asin(cos s / r), and around the solve atan2 for the
state's polar angle β and acos r for the bracket. One solve is a chain of dependent steps
(about 300 ns a point in the vector environment's step, docs/benchmarks.md); the fused step
runs the solves of a block's points side by side instead
(:func:`ddr_escape.envs._period_batch.rotation_pass`), which vectorises only without calls
and branches. Here is the same solve, step for step (the same bracket, Newton steps,
stopping rule and last-step rule, so the same number of evaluations), its Newton iteration
one branch-free function (:func:`newton_step`) and its functions in plain arithmetic:

* sin s and cos s together from :func:`~._trig.sincos_poly` (one reduction;
  within an ulp of libm's);
* asin q = atan2(q, √(1 − q²)) = atan2(cos s, √(r² − cos² s)) (the root the residual
  takes anyway), acos r = atan2(√((1 − r)(1 + r)), r), and β = atan2(X, Y), all by
  :func:`~._trig.atan2_pos` (our own arctangent: within 2 ulps of libm's).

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

__all__ = ["newton_step", "residual_poly", "rising_of", "rotation_poly",
           "solve_rotation_poly"]

def residual_poly(s: float, r: float, beta: float, rd: float, rho: float, excess: float):
    """:func:`ddr_escape.solution._kernel_rotation.residual`'s (G, dG/ds, T, τ_s, dT/ds,
    dτ_s/ds) at s (its formulas, unit game), with sin s and cos s by
    :func:`~._trig.sincos_poly` and asin(cos s / r) by :func:`~._trig.atan2_pos`; without a
    branch (its cases by selects)."""
    sn, cs = sincos_poly(s)
    gap = (r - cs) * (r + cs)
    pos = gap > 0.0
    root = math.sqrt(gap if pos else 0.0)
    asin_q = atan2_pos(cs, root) if cs < r else 0.5 * math.pi  # asin(cos s / r)
    inv_sn = 1.0 / sn
    tau_s = cs * inv_sn
    rot_t = beta - asin_q - s
    outside = (excess - cs * cs) / (root + rd) if pos else -rd  # √(r² − c²) − r_d
    g = outside + tau_s * (cs - rho) - rho * rot_t
    d_tau = -inv_sn * inv_sn
    d_rot = sn / root - 1.0 if root > 0.0 else math.inf
    return g, (cs - rho) * (d_rot + d_tau), rot_t, tau_s, d_rot, d_tau


def rising_of(r: float, beta: float, lo: float, hi: float, rd: float, rho: float,
              excess: float) -> bool:
    """Whether G rises on the bracket [lo, hi]: never for r >= b (G decreases there,
    docs/paper-notes.md), else from G at its ends (two evaluations)."""
    if r >= 1.0:
        return False
    return (residual_poly(hi, r, beta, rd, rho, excess)[0]
            >= residual_poly(lo, r, beta, rd, rho, excess)[0])


def newton_step(s: float, lo: float, hi: float, last: float, rising: bool, r: float,
                beta: float, rd: float, rho: float, excess: float):
    """One iteration of the solve at the iterate s in the bracket [lo, hi] (``last`` the
    previous Newton step, inf after a bisection): ``(s, lo, hi, last, T, τ_s, done)``.

    :func:`ddr_escape.solution._kernel_rotation.solve_rotation_one`'s loop body, its
    branches as selects (so that a loop over many plays' solves vectorises,
    :func:`ddr_escape.envs._period_batch.rotation_pass`), the same operations: G at s; done
    if G is 0, or the Newton step is below NEWTON_ULPS ulps of s or the bracket is (then T
    and τ_s are the iterate's), or the step is inside the bracket and quadratic convergence
    shows it to be the last (then it is taken and T and τ_s carried to it to first order);
    else the Newton step if it stays in the bracket, a bisection if not."""
    g, slope, rot_t, tau_s, d_rot, d_tau = residual_poly(s, r, beta, rd, rho, excess)
    zero = g == 0.0
    below = (g < 0.0) == rising
    lo = s if below else lo
    hi = hi if below else s
    usable = (abs(slope) < math.inf) & (slope != 0.0)
    newton = s - g / slope if usable else math.nan
    tiny = NEWTON_ULPS * EPS * abs(s)
    step = abs(newton - s)
    stop = zero | (step <= tiny) | (hi - lo <= tiny)
    inside = (lo < newton) & (newton < hi)
    accept = ((last < math.inf) & (step <= NEWTON_ACCEPT_RATIO * last)
              & (step * step * step <= NEWTON_ACCEPT_TOL * tiny * last * last))
    take = (not stop) & inside & accept  # the last step, T and τ_s to first order
    rot_t = rot_t + d_rot * (newton - s) if take else rot_t
    tau_s = tau_s + d_tau * (newton - s) if take else tau_s
    s = s if stop else (newton if inside else 0.5 * (lo + hi))
    last = step if inside else math.inf
    return s, lo, hi, last, rot_t, tau_s, stop | take


def solve_rotation_poly(r: float, beta: float, lo: float, hi: float, s: float, rd: float,
                        rho: float, excess: float):
    """(s, T, τ_s, evaluations): :func:`ddr_escape.solution._kernel_rotation.solve_rotation_one`
    with :func:`residual_poly`: its bracket, steps and stopping rules
    (:func:`newton_step`), step for step."""
    rising = rising_of(r, beta, lo, hi, rd, rho, excess)
    evals = 0 if r >= 1.0 else 2
    last = math.inf  # the previous Newton step, or inf after a bisection
    rot_t = 0.0
    tau_s = 0.0
    done = False
    for _ in range(NEWTON_ITERATIONS):
        s, lo, hi, last, rot_t, tau_s, done = newton_step(s, lo, hi, last, rising, r, beta,
                                                          rd, rho, excess)
        evals += 1
        if done:
            break
    if not done:  # out of iterations (never seen): the phases of the last iterate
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
