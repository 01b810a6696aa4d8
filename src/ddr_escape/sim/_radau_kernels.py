"""Compiled twins of the stiff step (the ``fast`` extra): Radau IIA for one play, in floats.

Plain-float functions for numba, used by the compiled loop of
:mod:`ddr_escape.sim._flow_kernels` for a play that is stiff (:mod:`._stiff` decides, by
the same test in both loops); each repeats the method of its numpy original in
:mod:`._radau`, which stays the reference (tests/sim/test_flow_kernels.py):

* :func:`jacobian_into`: :func:`._radau.jacobian_one`, the closed loop's Jacobian by
  central differences of the strategies (the same increments);
* :func:`radau_try`: :func:`._radau.radau_step_one`, one step of the 3-stage Radau IIA
  collocation method by simplified Newton iterations, its filtered error estimate and
  its collocation polynomial (the step's continuous extension);
* :func:`spectral_radius_of`: the largest |eigenvalue| of the Jacobian (:mod:`._stiff`'s
  way back to the explicit step).

The escape inside an accepted Radau step is :func:`._step_kernels.escape_poly` on its
collocation polynomial, as for an explicit step.

The linear algebra is numba's (LAPACK's inverses, as numpy's), summed in loops: the
results agree with the numpy step to the rounding of those sums, and a play to the
error control (not to the ulps: the stiffness test and the Newton iterations' counts
may differ by a step).
"""

from __future__ import annotations

import math

import numpy as np

from ..model._policy import MAX_NEWTON_ITERATIONS, NEWTON_NOISE, NEWTON_SHARE
from ._radau import _VINV, GAMMA0, A, C, E
from ._step_kernels import evaluate

__all__ = ["guess_into", "jacobian_into", "radau_try", "spectral_radius_of"]

_A = np.array(A)
_C = np.array(C)
_E = np.array(E)
_G0 = float(GAMMA0)
_V = np.array(_VINV)
_MAX_IT = MAX_NEWTON_ITERATIONS
_SHARE = NEWTON_SHARE
_NOISE = NEWTON_NOISE
_EPS = float(np.finfo(np.float64).eps)


def jacobian_into(j: int, ev, pe, pu, pp, table, scode, sparam, b: float, eps: float, z,
                  f0, scale, jac, zp, cp, fp) -> None:
    """:func:`._radau.jacobian_one` into ``jac`` (5, 5): column i is (f(z + δ e_i) -
    f(z - δ e_i)) / (2δ), δ = 1e-8 max(|z_i|, scale_i) (central differences: the kinks a
    play converges onto), the controls those of :func:`._step_kernels.evaluate` on surface
    ``j`` (-1: none). ``zp``, ``cp``, ``fp`` are work rows (the lower side's rates wait in
    ``jac``'s column); ``f0`` is unused (the callers' signature)."""
    for col in range(5):
        for c in range(5):
            zp[c] = z[c]
        d = 1e-8 * max(abs(z[col]), scale[col])
        up = z[col] + d
        down = z[col] - d
        span = up - down
        zp[col] = down
        evaluate(j, ev, pe, pu, pp, table, scode, sparam, b, eps, zp, cp, fp)
        for i in range(5):
            jac[i, col] = fp[i]
        zp[col] = up
        evaluate(j, ev, pe, pu, pp, table, scode, sparam, b, eps, zp, cp, fp)
        for i in range(5):
            jac[i, col] = (fp[i] - jac[i, col]) / span


def spectral_radius_of(jac) -> float:
    """The largest |eigenvalue| of ``jac`` (5, 5), 1/s (:func:`._radau.spectral_radius`)."""
    return float(np.max(np.abs(np.linalg.eigvals(jac.astype(np.complex128)))))


def radau_try(j: int, ev, pe, pu, pp, table, scode, sparam, b: float, eps: float, z, f0,
              h: float, jac, tol, zs, eta: float, cs3, zn, err, fn, q, ys, fs, cp):
    """:func:`._radau.radau_step_one` for one play, the controls by
    :func:`._step_kernels.evaluate` on surface ``j``.

    ``zs`` (3, 5) holds the starting stage increments (the guess, or 0) and receives the
    last iterate; ``cs3`` (3, 4) receives the stages' controls (the last read at the new
    point after the iterations), ``zn`` the new point, ``err`` the error estimate (+inf
    where the iterations failed), ``fn`` the rate at the new point, ``q`` (4, 5) the
    collocation polynomial's coefficients (z(t + θh) = z + h Σ_j θ^(j+1) q[j]); ``ys``,
    ``fs`` (3, 5), ``cp`` work arrays. Returns (Newton's iterations, their contraction
    estimate η, whether they converged, Filippov's weight at the new point (NaN off a
    surface), their last ratio θ above the rounding floor (0 if none)).
    """
    m = np.empty((15, 15))
    for a in range(3):
        for bb in range(3):
            for r in range(5):
                for c in range(5):
                    one = 1.0 if (a == bb and r == c) else 0.0
                    m[5 * a + r, 5 * bb + c] = one - h * (_A[a, bb] * jac[r, c])
    newton = np.linalg.inv(m)
    resid = np.empty(15)
    dz = np.empty(15)
    eta = max(eta, 1e-16) ** 0.8
    theta = 0.0
    last = math.inf
    done = False
    its = 0
    # the rounding floor of each coordinate (_radau.newton_floor_one: the same sums, in the
    # same order)
    w = abs(z[0]) + abs(z[1]) + abs(z[3]) + abs(z[4])
    floor = np.empty(5)
    for r in range(5):
        acc = 0.0
        for c in range(5):
            acc += abs(jac[r, c]) * (max(abs(z[2]), 1.0) if c == 2 else w)
        floor[r] = _NOISE * (acc * (h * _EPS))
    forgiven = False
    for it in range(_MAX_IT):
        its = it + 1
        for i in range(3):
            for c in range(5):
                ys[i, c] = z[c] + zs[i, c]
            evaluate(j, ev, pe, pu, pp, table, scode, sparam, b, eps, ys[i], cs3[i], fs[i])
        for i in range(3):
            for c in range(5):
                acc = 0.0
                for k in range(3):
                    acc += (h * _A[i, k]) * fs[k, c]
                resid[5 * i + c] = acc - zs[i, c]
        size = 0.0
        quiet = True  # every correction at its coordinate's rounding floor (_radau)
        for i in range(15):
            acc = 0.0
            for k in range(15):
                acc += newton[i, k] * resid[k]
            dz[i] = acc
            s = abs(acc) / tol[i % 5]
            if not s <= size:  # NaN too
                size = s
            if not abs(acc) <= floor[i % 5]:
                quiet = False
        if not math.isfinite(size):
            break
        if it > 0:
            ratio = size / last if last > 0 else 0.0
            if not quiet:  # (a ratio at the floor is noise)
                theta = ratio
            if not quiet and (ratio >= 1.0
                              or ratio ** (_MAX_IT - 1 - it) / (1 - ratio) * size > _SHARE):
                if forgiven:
                    break
                forgiven = True  # the first ratio that fails is forgiven (a kink)
            elif ratio < 1.0:
                eta = ratio / (1 - ratio)
        for i in range(3):
            for c in range(5):
                zs[i, c] += dz[5 * i + c]
        last = size
        if quiet or eta * size <= _SHARE:
            done = True
            break
    for c in range(5):
        zn[c] = z[c] + zs[2, c]
    if not done:
        for c in range(5):
            err[c] = math.inf
            fn[c] = math.nan
        for jj in range(4):
            for c in range(5):
                q[jj, c] = 0.0
        return its, eta, False, math.nan, theta
    # the error estimate (Hairer and Wanner IV.8): (I - γ0 h J)^-1 (γ0 h f0 + Σ E_i Z_i)
    g = np.empty((5, 5))
    for r in range(5):
        for c in range(5):
            g[r, c] = (1.0 if r == c else 0.0) - (_G0 * h) * jac[r, c]
    filt = np.linalg.inv(g)
    ez = np.empty(5)
    v = np.empty(5)
    for c in range(5):
        ez[c] = _E[0] * zs[0, c] + _E[1] * zs[1, c] + _E[2] * zs[2, c]
        v[c] = _G0 * h * f0[c] + ez[c]
    worst = 0.0
    for r in range(5):
        acc = 0.0
        for c in range(5):
            acc += filt[r, c] * v[c]
        err[r] = acc
        worst = max(worst, abs(acc) / tol[r])
    if worst > 1.0:  # refined: the first estimate of a stiff component is too pessimistic
        for c in range(5):
            ys[0, c] = z[c] + err[c]
        evaluate(j, ev, pe, pu, pp, table, scode, sparam, b, eps, ys[0], cp, fs[0])
        for c in range(5):
            v[c] = _G0 * h * fs[0, c] + ez[c]
        for r in range(5):
            acc = 0.0
            for c in range(5):
                acc += filt[r, c] * v[c]
            err[r] = acc
    # the controls at the new point last (a sliding play's weight α is read there)
    alpha = evaluate(j, ev, pe, pu, pp, table, scode, sparam, b, eps, zn, cs3[2], fn)
    for jj in range(3):
        for c in range(5):
            acc = 0.0
            for i in range(3):
                acc += _V[jj, i] * zs[i, c]
            q[jj, c] = acc / h
    for c in range(5):
        q[3, c] = 0.0
    return its, eta, True, alpha, theta


def guess_into(zs, t: float, z, h: float, g_t: float, g_z, g_q, g_h: float) -> None:
    """The stage increments' starting value into ``zs`` (3, 5) (``Stiff._implicit_one``):
    the last accepted step's collocation polynomial ``g_q`` (3, 5), of length ``g_h``,
    extended, if that step ended at (t, z); else 0."""
    same = g_t == t
    for c in range(5):
        if g_z[c] != z[c]:
            same = False
    for i in range(3):
        th = 1.0 + _C[i] * (h / g_h)
        p1, p2, p3 = th - 1, th ** 2 - 1, th ** 3 - 1
        for c in range(5):
            zs[i, c] = g_h * (p1 * g_q[0, c] + p2 * g_q[1, c] + p3 * g_q[2, c]) if same else 0.0
