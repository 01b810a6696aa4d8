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
"""

from __future__ import annotations

import math

from ..model._policy import NEAR_CIRCLE, TRANSITION_TOL

__all__ = ["direction_pass", "evaluate_pass"]


def _primary(ax: float, ay: float, b: float, rdu: float, rho: float):
    """(X, Y, tau, settled) of the closed form at |x|, |y| (m), branch-free: X, Y in b,
    tau in b/V_r, settled whether the point is one that ``primary_one`` solves in closed form
    away from the circle (then tau is its root, the same bits)."""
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
    return X, Y, tau, settled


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
        X, Y, tau, settled = _primary(abs(x), abs(y), b, rdu, rho)
        along = Y + tau
        norm = math.sqrt(X * X + along * along)
        sin_p = X / norm
        cos_p = along / norm
        sx = -1.0 if x < 0 else 1.0
        if upper:
            sy = -1.0 if y < 0 else 1.0
        else:
            sy = 1.0 if y > 0 else -1.0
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
    # (evaluate_pass's reading of the closed form, written out in both passes: as one float
    # function called by both, the fused step ran 37 % slower, numba's call in the loop)
    for k in range(count):
        x = xs[k]
        y = ys[k]
        X, Y, tau, settled = _primary(abs(x), abs(y), b, rdu, rho)
        along = Y + tau
        norm = math.sqrt(X * X + along * along)
        sx = -1.0 if x < 0 else 1.0
        if upper:
            sy = -1.0 if y < 0 else 1.0
        else:
            sy = 1.0 if y > 0 else -1.0
        dx[k] = -sx * (X / norm)
        dy[k] = -sy * (along / norm)
        hard[k] = 0.0 if settled else 1.0
