"""Fused loops of the upper bound's inner work, compiled by numba when the process uses it.

The kernels, each the same arithmetic as its numpy counterpart, in the same order:

* :func:`plan_times_many`: :func:`ddr_escape.multi.plan_times` (the plans' escape
  times, one quadratic per region and plan);
* :func:`stationary_at`: ``_turn._stationary`` (S_k and S_k' of the exact turn search) and
  :func:`resultant_at`: ``_turn._resultant`` (Res_jk and Res_jk'), at one point each, run
  over many points by :func:`stationary_many` and :func:`resultant_many` (compiled into
  them) and solved for their roots by :func:`newton_many` (``_roots._solve``, the same
  steps), which takes the point function as an argument;
* :func:`cell_bounds_many`: :func:`ddr_escape.multi._pruning.exit_bound` and
  :func:`~ddr_escape.multi._pruning.first_point_bound` (the pruning's bounds per cell);
* :func:`improve_many`: the best candidate per state of ``_turn.best_turn`` (a stable sort
  in numpy).

They are plain Python loops: far too slow to run as they are, and run only compiled.
:func:`compiled` returns them built by numba (``nopython``, ``nogil``, ``cache=True``) when
the process uses the compiled kernel of the single-region value
(:mod:`ddr_escape.solution._compiled`, chosen once per process by ``DDR_ESCAPE_KERNEL``), and
None otherwise: then the numpy code runs. The loops index the problems' coefficient arrays
directly, so nothing is gathered, and they make no temporaries. Where numpy evaluates an
expression the loops evaluate it in the same order, so that both give the same bits (the
tests compare them); numba's own ``sin``, ``cos`` and ``hypot`` are those of the C library,
as numpy's may not be, so a few results may differ in the last bit.
"""

from __future__ import annotations

import math
import threading
from typing import Any

import numpy as np

from ..solution import _compiled as single
from ._roots import NEWTON_STEPS

__all__ = ["cell_bounds_many", "compiled", "improve_many", "newton_many", "plan_times_many",
           "point_fn", "resultant_at", "resultant_many", "stationary_at", "stationary_many"]


def plan_times_many(px, py, turn, direction, speeds, radii, vr, b, out):  # pragma: no cover
    """``out[s, j]`` = the escape time of plan (turn[s, j], direction[s, j]) from state s.

    px, py : (S, N) centres; turn, direction : (S, K); speeds, radii : (N,).
    """
    S, K = turn.shape
    N = speeds.size
    w = b / vr
    hi = np.empty(N)
    lo = np.empty(N)
    dist = np.empty(N)
    ahead = np.zeros(N, dtype=np.bool_)
    for s in range(S):
        for i in range(N):
            dist[i] = math.hypot(px[s, i], py[s, i])
        for j in range(K):
            t = turn[s, j]
            d = direction[s, j]
            tau = abs(t) * w
            ux = d * math.sin(t)
            uy = d * math.cos(t)
            start = 0.0
            for i in range(N):
                V = speeds[i]
                a = V * tau + radii[i]
                B = (px[s, i] * ux + py[s, i] * uy) * vr + a * V
                A = (vr - V) * (vr + V)
                C = (dist[i] - a) * (dist[i] + a)
                D = B * B - A * C
                real = D > 0
                q = math.copysign(math.sqrt(max(D, 0.0)), B) + B
                r1 = q / A
                r2 = C / q if q != 0 else 0.0
                hi[i] = max(r1, r2)
                lo[i] = min(r1, r2)
                blocking = C <= 0
                ahead[i] = (not blocking) and B > 0 and real
                if blocking and hi[i] > start:
                    start = hi[i]
            if N > 1:
                for _ in range(N):
                    moved = False
                    for i in range(N):
                        if ahead[i] and lo[i] <= start and start < hi[i]:
                            start = hi[i]
                            moved = True
                    if not moved:
                        break
            out[s, j] = tau + start
    return out


def _jets(k, x, b1, b2, p2, b3, b4, kap, r, absolute):  # pragma: no cover
    """Problem k's jets at m = x, as ``_turn._jets``: (B, B', B'', C, C', C'', sin, cos, a).

    Called by the two point functions below; compiled into them (``register_jitable``).
    """
    sin = math.sin(x)
    cos = math.cos(x)
    a = r + kap * x
    if absolute:
        c1, c2 = abs(b1[k]), abs(b2[k])
        B1 = c1 * cos + c2 * sin + b4
        B2 = c1 * sin + c2 * cos
        C0 = p2[k] + a * a
        C1 = 2 * a * kap
        C2 = 2 * kap * kap
    else:
        c1, c2 = b1[k], b2[k]
        B1 = c1 * cos - c2 * sin + b4
        B2 = -c1 * sin - c2 * cos
        C0 = p2[k] - a * a
        C1 = -2 * a * kap
        C2 = -2 * kap * kap
    B0 = c1 * sin + c2 * cos + b3 + b4 * x
    return B0, B1, B2, C0, C1, C2, sin, cos, a


def stationary_at(k, x, b1, b2, p2, b3, b4, kap, r, A, w, absolute):  # pragma: no cover
    """(S_k, S_k') at m = x for problem k (``_turn._stationary``): one point."""
    B0, B1, B2, C0, C1, C2, _, _, _ = _jets(k, x, b1, b2, p2, b3, b4, kap, r, absolute)
    E0 = w * A + B1
    E1 = B2
    if absolute:
        D0 = B0 * B0 + A * C0
        D1 = 2 * B0 * B1 + A * C1
        D2 = 2 * (B1 * B1 + B0 * B2) + A * C2
        return (abs(4 * D0 * E0 * E0 + D1 * D1),
                abs(4 * D1 * E0 * E0 + 8 * D0 * E0 * E1 + 2 * D1 * D2))
    D0 = B0 * B0 - A * C0
    D1 = 2 * B0 * B1 - A * C1
    D2 = 2 * (B1 * B1 + B0 * B2) - A * C2
    return 4 * D0 * E0 * E0 - D1 * D1, 4 * D1 * E0 * E0 + 8 * D0 * E0 * E1 - 2 * D1 * D2


def resultant_at(k, x, b1, b2, p2, d1, d2, dp2, b3, b4, kap, r, A, d3, d4, dr, dk, rk, kapk,
                 dA, absolute):  # pragma: no cover
    """(Res_jk, Res_jk') at m = x for problem k (``_turn._resultant``): one point."""
    Bj0, Bj1, _, Cj0, Cj1, _, sin, cos, aj = _jets(k, x, b1, b2, p2, b3, b4, kap, r, absolute)
    da = dr + dk * x
    sa = rk + kapk * x + aj
    if absolute:
        e1, e2, e3, e4, ep2 = abs(d1[k]), abs(d2[k]), abs(d3), abs(d4), abs(dp2[k])
        ea, ek, eA = abs(da), abs(dk), abs(dA)
        dB0 = e1 * sin + e2 * cos + e3 + e4 * x
        dB1 = e1 * cos + e2 * sin + e4
        dC0 = ep2 + ea * sa
        dC1 = 2 * (ea * kapk + aj * ek)
        P0 = A * dC0 + eA * Cj0
        P1 = A * dC1 + eA * Cj1
        Q0 = A * dB0 + eA * Bj0
        Q1 = A * dB1 + eA * Bj1
        R0 = Bj0 * dC0 + dB0 * Cj0
        R1 = (Bj1 * dC0 + Bj0 * dC1) + (dB1 * Cj0 + dB0 * Cj1)
        return abs(P0 * P0 + 4 * Q0 * R0), abs(2 * P0 * P1 + 4 * (Q1 * R0 + Q0 * R1))
    dB0 = d1[k] * sin + d2[k] * cos + d3 + d4 * x
    dB1 = d1[k] * cos - d2[k] * sin + d4
    dC0 = dp2[k] - da * sa
    dC1 = -2 * (da * kapk + aj * dk)
    P0 = A * dC0 + dA * Cj0
    P1 = A * dC1 + dA * Cj1
    Q0 = A * dB0 + dA * Bj0
    Q1 = A * dB1 + dA * Bj1
    R0 = Bj0 * dC0 - dB0 * Cj0
    R1 = (Bj1 * dC0 + Bj0 * dC1) - (dB1 * Cj0 + dB0 * Cj1)
    return P0 * P0 - 4 * Q0 * R0, 2 * P0 * P1 - 4 * (Q1 * R0 + Q0 * R1)


def stationary_many(rows, m, b1, b2, p2, b3, b4, kap, r, A, w, absolute, F, F1):  # pragma: no cover
    """S_k and S_k' at m[i] for problem rows[i]: :func:`stationary_at` over many points."""
    for i in range(rows.size):
        F[i], F1[i] = stationary_at(rows[i], m[i], b1, b2, p2, b3, b4, kap, r, A, w, absolute)
    return F, F1


def resultant_many(rows, m, b1, b2, p2, d1, d2, dp2, b3, b4, kap, r, A, d3, d4, dr, dk, rk,
                   kapk, dA, absolute, F, F1):  # pragma: no cover
    """Res_jk and Res_jk' at m[i] for problem rows[i]: :func:`resultant_at` over many points."""
    for i in range(rows.size):
        F[i], F1[i] = resultant_at(rows[i], m[i], b1, b2, p2, d1, d2, dp2, b3, b4, kap, r, A,
                                   d3, d4, dr, dk, rk, kapk, dA, absolute)
    return F, F1


def _sign(v):  # pragma: no cover
    """np.sign of a float, NaN for NaN."""
    if v > 0:
        return 1.0
    if v < 0:
        return -1.0
    return v  # 0 or NaN


def newton_many(point, rows, a, b, fa, fb, params, steps, x):  # pragma: no cover
    """``_roots._solve``, one bracket at a time: x[i], the root of ``point(rows[i], x, *params)``.

    The same safeguarded Newton / Illinois steps as the numpy code, in the same order:
    each evaluation's sign moves one end (the stale end's value halved), a converged
    Newton step is pushed 4 ulp past the root, and the bracket stops where F is exactly
    0 or it is 16 ulp wide (at most ``steps`` evaluations).
    """
    eps = np.finfo(np.float64).eps
    for i in range(rows.size):
        lo, hi, flo, fhi = a[i], b[i], fa[i], fb[i]
        xi = 0.5 * (lo + hi)
        for _ in range(steps):
            F, F1 = point(rows[i], xi, *params)
            if _sign(F) == _sign(flo):  # the root lies right of xi
                flo, fhi = F, 0.5 * fhi
                lo = xi
            else:
                flo, fhi = 0.5 * flo, F
                hi = xi
            ulp = eps * max(max(abs(lo), abs(hi)), 1e-300)
            step = xi - F / F1
            falsi = (lo * fhi - hi * flo) / (fhi - flo)
            if abs(step - xi) < 4 * ulp:
                step = xi + (4.0 if step >= xi else -4.0) * ulp
            mid = 0.5 * (lo + hi)
            if not (math.isfinite(falsi) and lo < falsi < hi):
                falsi = mid
            new = step if (math.isfinite(step) and lo < step < hi) else falsi
            if F == 0:
                break
            if hi - lo <= 16 * ulp:
                xi = mid
                break
            xi = new
        x[i] = xi
    return x


def cell_bounds_many(b1, b2, p2, r, kappa, V, A, vr, edges, first, out):  # pragma: no cover
    """``_pruning.exit_bound`` (``first`` False) or ``_pruning.first_point_bound`` (True).

    b1, b2 : (S, 4, N); p2 : (S, N); r, kappa, V, A : (N,); edges : (cells + 1,);
    out : (S, 4, N, cells).
    """
    S, Q, N = b1.shape
    cells = edges.size - 1
    sin = np.sin(edges)
    cos = np.cos(edges)
    for s in range(S):
        for q in range(Q):
            for i in range(N):
                c1, c2 = b1[s, q, i], b2[s, q, i]
                hyp = vr * math.sqrt(p2[s, i])
                turn = math.atan2(c1, c2) if first else math.atan2(-c1, -c2)
                for c in range(cells):
                    m0, m1 = edges[c], edges[c + 1]
                    e0 = c1 * sin[c] + c2 * cos[c]
                    e1 = c1 * sin[c + 1] + c2 * cos[c + 1]
                    if first:
                        pu = hyp if m0 <= turn <= m1 else max(e0, e1)
                        a = r[i] + kappa[i] * m1
                    else:
                        pu = -hyp if m0 <= turn <= m1 else min(e0, e1)
                        a = r[i] + kappa[i] * m0
                    B = pu + a * V[i]
                    C = p2[s, i] - a * a
                    D = B * B - A[i] * C
                    root = math.sqrt(max(D, 0.0))
                    if B >= 0:
                        hi = (B + root) / A[i]
                    else:
                        hi = -C / (root - B)
                    if first:
                        if D < 0 or hi < 0:
                            out[s, q, i, c] = np.inf
                        else:
                            lo = C / (B + root) if B + root > 0 else 0.0
                            out[s, q, i, c] = max(lo, 0.0) if lo == lo else 0.0
                    else:
                        if D < 0 or hi != hi:
                            out[s, q, i, c] = 0.0
                        else:
                            out[s, q, i, c] = max(hi, 0.0)
    return out


def improve_many(states, T, a, d, time, turn, direction):  # pragma: no cover
    """Candidate i improves state states[i] where T[i] < time[states[i]] (``_turn.best_turn``).

    The first smallest time of each state wins, as the numpy code's stable sort picks it.
    """
    for i in range(states.size):
        s = states[i]
        if T[i] < time[s]:
            time[s] = T[i]
            turn[s] = a[i]
            direction[s] = d[i]


def point_fn(kern: dict[str, Any], kind: str, params: tuple):
    """``fn(rows, m)`` -> (F, F') by the compiled loop ``kind`` ("stationary", "resultant")
    of ``kern`` (``params``: its arguments after rows and m), with ``fn.newton(rows, a, b,
    fa, fb)``: the roots in the brackets (``_roots._solve``'s steps: :func:`newton_many`)."""
    many, at, newton = kern[f"{kind}_many"], kern[f"{kind}_at"], kern["newton_many"]

    def fn(rows, m):
        return many(rows, m, *params, np.empty(rows.size), np.empty(rows.size))

    fn.newton = lambda rows, a, b, fa, fb: newton(at, rows, a, b, fa, fb, params,
                                                  NEWTON_STEPS, np.empty(rows.size))
    return fn


_built: dict[str, Any] = {}
_lock = threading.Lock()
_failed = False


def compiled() -> dict[str, Any] | None:
    """The kernels compiled, if this process uses the compiled kernel; else None.

    The choice is :mod:`ddr_escape.solution._compiled`'s for the single-region value (one
    per process). The first call that gets the kernels builds them (or loads them from
    numba's cache): a few seconds the first time on a machine. A failed build leaves the
    process on numpy.
    """
    global _failed
    if _failed or single.value_many() is None:
        return None
    if _built:
        return _built
    with _lock:
        if _built or _failed:
            return _built or None
        try:
            import numba  # deferred: the fast extra
            from numba.extending import register_jitable

            jit = numba.njit(cache=True, nogil=True, error_model="numpy")
            # the shared helpers, compiled into the functions that call them
            for helper in (_jets, _sign, stationary_at, resultant_at):
                register_jitable(helper)
            # the point functions also on their own: newton_many takes them as arguments
            kernels = {fn.__name__: jit(fn)
                       for fn in (plan_times_many, stationary_at, resultant_at, stationary_many,
                                  resultant_many, newton_many, cell_bounds_many, improve_many)}
        except Exception:  # a broken numba install: numpy, as the single-region value
            _failed = True
            return None
        _built.update(kernels)
    return _built
