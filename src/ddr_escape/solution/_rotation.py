"""The rotation region's inverse problem: which terminal angle s a rotating state belongs to.

Write a folded state (x, y >= 0) as r (sin β, cos β). Along the rotation phase
(eq. 22 corrected) z e^{iφ} = w_s + i V_d T, which gives r sin(β - φ) = b cos s
and r cos(β - φ) = R(s) + V_d T with R(s) = r_d - τ_s (V_r cos s - V_d) and
φ = s + (V_r/b) T. Eliminating φ and T leaves one equation G(s) = 0, monotone in
s on the rotation range (s_c, s_d) of :func:`rotation_range`. It is solved by
Newton steps kept inside a shrinking bracket (vectorised here; the scalar twin is
in :mod:`ddr_escape.solution._scalar`), to a few ulps.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from functools import lru_cache

import numpy as np

from ..model._parameters import GameParameters, unit_game
from ..model._policy import (
    EPS,
    NEAR_CIRCLE,
    NEWTON_ACCEPT_RATIO,
    NEWTON_ACCEPT_TOL,
    NEWTON_ITERATIONS,
    NEWTON_ULPS,
)
from ._compensated import circle_gap
from ._construction import exit_time_primary, intersection_time, switch_time

__all__ = [
    "excess_of",
    "residual",
    "rotation_bracket",
    "rotation_range",
    "rotation_residual",
    "rotation_residual_and_slope",
    "solve_rotation",
    "solve_unit",
]


def rotation_range(game: GameParameters) -> tuple[float, float]:
    """The terminal angles (rad) in (0, π/2) whose trajectories reach the rotation phase.

    Returns ``(s_c, s_d)``: for s in (s_c, s_d) the switch time τ_s (eq. 20) comes
    before both the x-axis (τ_i, eq. 19) and the exit from the disk. At s_c the
    transition surface meets the x-axis; at s_d it meets the circle. For
    s in (s_d, arccos ρ_v) the primary line leaves the disk before switching
    (something the paper does not mention). ``s_c == s_d`` would mean no rotation.
    """
    return _rotation_range(unit_game(game))


def _bracketed_root(f: Callable[[float], float], lo: float, hi: float) -> float:
    """The sign change of f in [lo, hi] (f(lo) < 0 < f(hi) or the reverse), to 1 ulp.

    Bisection, geometric while the bracket spans more than a factor 4 (so that a root
    near 1e-200 takes a few hundred steps, not thousands), then arithmetic. It needs
    nothing but the sign of f, so it cannot fail on a bracketed root.
    """
    f_lo = f(lo)
    while True:
        mid = math.sqrt(lo) * math.sqrt(hi) if lo > 0 and hi > 4 * lo else 0.5 * (lo + hi)
        if not lo < mid < hi:
            return hi if abs(f(hi)) < abs(f_lo) else lo
        f_mid = f(mid)
        if f_mid == 0:
            return mid
        if (f_mid < 0) == (f_lo < 0):
            lo, f_lo = mid, f_mid
        else:
            hi = mid


@lru_cache(maxsize=256)
def _rotation_range(game: GameParameters) -> tuple[float, float]:
    a = math.acos(game.rho_v)

    def f_axis(s: float) -> float:
        return float(switch_time(game, s) - intersection_time(game, s))

    def f_exit(s: float) -> float:
        return float(switch_time(game, s) - exit_time_primary(game, s))

    hi, step = a, a * 1e-16
    while abs(math.cos(hi)) <= game.rho_v:  # just inside the usable part
        hi, step = a - step, 2 * step
    lo = min(a * 1e-200, hi / 2)  # τ_s ~ b/(V_r s) beats τ_i for any ρ_l < 1e200
    s_c = _bracketed_root(f_axis, lo, hi) if f_axis(hi) < 0 else hi
    if s_c >= hi or f_exit(s_c) >= 0:
        s_d = s_c  # no trajectory rotates inside the disk
    elif f_exit(hi) <= 0:
        s_d = hi  # ρ_v = 0 (or tiny): the rotation reaches the boundary of the usable part
    else:
        # τ_s - τ_exit > 0 near the boundary of the usable part, where τ_exit -> 0
        s_d = _bracketed_root(f_exit, s_c, hi)
    return float(s_c), float(max(s_c, s_d))


def rotation_residual(s, r, beta, game: GameParameters):
    """G(s) for a folded state r (sin β, cos β); zero where the rotation trajectory of s passes.

    ``s`` in rad, ``r`` in m, ``beta`` in rad (clockwise from +y); arrays broadcast.
    G is in m: b times the unit-game residual of
    :func:`ddr_escape.solution._kernel.residual`.
    """
    return rotation_residual_and_slope(s, r, beta, game)[0]


def rotation_residual_and_slope(s, r, beta, game: GameParameters):
    """G(s) (m) and dG/ds (m/rad); see :func:`rotation_residual`."""
    b, unit = game.half_axle, unit_game(game)
    s, r, beta = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (s, r, beta)))
    with np.errstate(divide="ignore", invalid="ignore"):
        g, slope = residual(s, r / b, beta, unit.detection_radius, unit.pursuer_speed)[:2]
    return b * g, b * slope


def rotation_bracket(game: GameParameters, r: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The bracket [lo, hi] (rad) of G's root for folded states at distance r (unit game).

    ``hi = s_d``; ``lo = s_c``, raised to arccos(r/b) where r < b (the residual needs
    b cos s <= r).
    """
    s_c, s_d = rotation_range(game)
    hi = np.full(np.shape(r), s_d)
    lo = np.minimum(np.maximum(s_c, np.arccos(np.minimum(r, 1.0))), hi)
    return lo, hi


def residual(s, r, beta, rd: float, rho: float, excess=None):
    """(G, dG/ds, T, τ_s, dT/ds, dτ_s/ds) on arrays: the twin of
    :func:`ddr_escape.solution._kernel_rotation.residual` (unit game, same arguments).

    ``excess`` is r² − r_d² from the states' own coordinates (compensated next to the
    circle, :func:`excess_of`); None computes it from r.
    """
    if excess is None:
        excess = (r - rd) * (r + rd)
    cs, sn = np.cos(s), np.sin(s)
    gap = (r - cs) * (r + cs)
    root = np.sqrt(np.maximum(gap, 0.0))
    asin_q = np.arcsin(np.minimum(cs / r, 1.0))
    inv_sn = 1.0 / sn
    tau_s = cs * inv_sn
    rot_t = beta - asin_q - s
    with np.errstate(divide="ignore", invalid="ignore"):
        outside = np.where(gap > 0.0, (excess - cs * cs) / (root + rd), -rd)  # √(r² − c²) − r_d
    g = outside + tau_s * (cs - rho) - rho * rot_t
    d_tau = -inv_sn * inv_sn
    with np.errstate(divide="ignore", invalid="ignore"):
        d_rot = sn / root - 1.0
    return g, (cs - rho) * (d_rot + d_tau), rot_t, tau_s, d_rot, d_tau


def excess_of(X, Y, r, rd: float):
    """X² + Y² − r_d² (b²) on arrays, compensated next to the circle: the twin of
    :func:`ddr_escape.solution._kernel_rotation.excess_of`."""
    excess = (r - rd) * (r + rd)
    near = r > NEAR_CIRCLE * rd  # √(r² − c²) − r_d cancels there (_kernel_rotation.residual)
    if np.any(near):
        excess = np.where(near, circle_gap(X, Y, rd), excess)
    return excess


def solve_rotation(game: GameParameters, lo, hi, r, beta, start=None,
                   iterations: int = NEWTON_ITERATIONS, excess=None):
    """Root s (rad) of the monotone G(s) in [lo, hi]: Newton steps inside a shrinking bracket.

    ``r`` in m, ``beta`` in rad (1-D arrays); ``start`` is where Newton starts (default
    the bracket's midpoint). A Newton step that leaves the bracket is replaced by
    bisection, so the iteration converges for every bracketed root; it stops once every
    step is below :data:`~ddr_escape.model._policy.NEWTON_ULPS` ulps. Points whose bracket
    holds no sign change end at the end where |G| is smallest (they lie on the edge of
    the rotation region). ``excess`` (m², optional) is x² + y² − r_d² from the states' own
    coordinates, compensated next to the circle; by default it is computed from r.
    """
    b = game.half_axle
    r = np.asarray(r, dtype=float) / b
    if excess is not None:
        excess = np.asarray(excess, dtype=float) / (b * b)
    lo, hi = np.asarray(lo, dtype=float), np.asarray(hi, dtype=float)
    if start is None:
        start = 0.5 * (lo + hi)
    return solve_unit(unit_game(game), lo, hi, r, np.asarray(beta, dtype=float),
                  np.asarray(start, dtype=float), iterations, excess)[0]


def solve_unit(game: GameParameters, lo, hi, r, beta, s, iterations: int = NEWTON_ITERATIONS,
           excess=None):
    """(s, T, τ_s, evaluations) of the rotation solve in the unit game, from the start s.

    The array twin of :func:`ddr_escape.solution._kernel_rotation.solve_rotation_one`
    (arguments in its order but for the unit ``game``, which gives r_d and ρ_v): the same
    steps, bracket and stopping rule; T and τ_s (b/V_r) are those of the last iterate.
    """
    rd, rho = game.detection_radius, game.pursuer_speed
    n = r.size
    if excess is None:
        excess = (r - rd) * (r + rd)
    lo, hi, x = lo.copy(), hi.copy(), s.copy()
    rot_t = np.zeros(n)
    tau_s = np.zeros(n)
    rising = np.zeros(n, dtype=bool)  # G decreases for r >= b (docs/paper-notes.md)
    small = np.nonzero(r < 1.0)[0]
    evals = 2 * small.size
    if small.size:
        g_lo = residual(lo[small], r[small], beta[small], rd, rho, excess[small])[0]
        g_hi = residual(hi[small], r[small], beta[small], rd, rho, excess[small])[0]
        rising[small] = g_hi >= g_lo
    # the unfinished states, compacted: (index, s, lo, hi, r, β, rising, last Newton step)
    idx, xa, la, ha, ra, ba, rs, ea = np.arange(n), x, lo, hi, r, beta, rising, excess
    last = np.full(n, np.inf)  # the previous Newton step, inf after a bisection
    for _ in range(iterations):
        g, slope, ta, tsa, d_rot, d_tau = residual(xa, ra, ba, rd, rho, ea)
        evals += xa.size
        up = (g < 0) == rs  # root lies above xa
        la = np.where(up, xa, la)
        ha = np.where(up, ha, xa)
        with np.errstate(divide="ignore", invalid="ignore"):
            newton = xa - g / slope
        tiny = NEWTON_ULPS * EPS * np.abs(xa)
        step = np.abs(newton - xa)
        # converged: the Newton step is below a few ulps (it may land on the bracket end)
        done = (step <= tiny) | (g == 0) | ((ha - la) <= tiny)
        ok = (newton > la) & (newton < ha) & np.isfinite(slope) & (slope != 0)
        # quadratic convergence: the step leaves an error of about step³/last², below the
        # tolerance; take it, with T and τ_s carried to first order (kernel.py)
        accept = ok & ~done & np.isfinite(last) & (step <= NEWTON_ACCEPT_RATIO * last) & (
            step * step * step <= NEWTON_ACCEPT_TOL * tiny * last * last)
        if accept.any():
            move = newton - xa
            ta = np.where(accept, ta + d_rot * move, ta)
            tsa = np.where(accept, tsa + d_tau * move, tsa)
        xa = np.where(done, xa, np.where(ok, newton, 0.5 * (la + ha)))
        last = np.where(ok, step, np.inf)
        done |= accept
        if done.any():
            fin = idx[done]
            x[fin], rot_t[fin], tau_s[fin] = xa[done], ta[done], tsa[done]
            keep = ~done
            idx, xa, la, ha, ra, ba, rs, ea, last = (
                a[keep] for a in (idx, xa, la, ha, ra, ba, rs, ea, last))
            if idx.size == 0:
                break
    if idx.size:  # out of iterations (never seen): the phases of the last iterate
        x[idx] = xa
        rot_t[idx], tau_s[idx] = residual(xa, ra, ba, rd, rho, ea)[2:4]
    return x, rot_t, tau_s, evals
