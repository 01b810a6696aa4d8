"""Certified lower bounds that prune the exact search of the upper bound's turn (:mod:`._turn`).

On a branch (turn sign x direction, m = |α| in [0, π/2]) region i's condition is
f_i(σ) = A_i σ² - 2 B_i σ + C_i > 0 with B_i = V_r p_i·u + a_i V_i and
C_i = |p_i|² - a_i², a_i = r_i + V_i τ. For σ >= 0, f_i falls as a_i or p_i·u
grows, so the set {σ >= 0 : f_i <= 0} grows with both (docs/multi.md, "Pruning").
Over a cell [m0, m1], a_i lies in [a_i(m0), a_i(m1)] and p_i·u between the
extremes of a sinusoid, computed exactly, so the cell's intervals are nested
between two computable ones. Every function takes the coefficient table
``cf`` of ``_turn._Branches`` (arrays b1, b2 of shape
(S, 4, N); p2 (S, N); r, V, kappa, A (N,); vr, w).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ._kernels import compiled

__all__ = ["exit_bound", "first_point_bound", "lower_bound"]


def exit_bound(cf: Any, edges: np.ndarray) -> np.ndarray:
    """A lower bound of each region's exit hi_i(m) over each cell, shape (S, 4, N, cells).

    For σ >= 0, f_i falls as a_i or p_i·u grows (docs/multi.md), so on the cell
    [m0, m1] the set {σ >= 0 : f_i <= 0} contains the one for a_i(m0) and the
    smallest p_i·u of the cell, and hi_i(m) >= hi_i(a_i(m0), min p_i·u). 0 where
    that smallest set is empty.
    """
    kern = compiled()
    if kern is not None:  # the same bound, one fused loop (multi._kernels)
        return _compiled_bounds(kern, cf, edges, False)
    m0, m1 = edges[:-1], edges[1:]
    sin, cos = np.sin(edges), np.cos(edges)
    vr_pu = cf.b1[..., None] * sin + cf.b2[..., None] * cos  # (S, 4, N, edges)
    vr_pu = np.minimum(vr_pu[..., :-1], vr_pu[..., 1:])
    turn = np.arctan2(-cf.b1, -cf.b2)[..., None]  # where p·u is smallest: -|p|
    hyp = cf.vr * np.sqrt(cf.p2)[:, None, :, None]
    vr_pu = np.where((turn >= m0) & (turn <= m1), -hyp, vr_pu)
    A, B, C, D, root = _quadratic(cf, vr_pu, cf.r[:, None] + cf.kappa[:, None] * m0)
    with np.errstate(divide="ignore", invalid="ignore"):
        hi = np.where(B >= 0, (B + root) / A, -C / (root - B))
    return np.where(D < 0, 0.0, np.maximum(np.nan_to_num(hi, nan=0.0), 0.0))


def _compiled_bounds(kern, cf: Any, edges: np.ndarray, first: bool) -> np.ndarray:
    S, Q, N = cf.b1.shape
    out = np.empty((S, Q, N, edges.size - 1))
    return kern["cell_bounds_many"](
        np.ascontiguousarray(cf.b1), np.ascontiguousarray(cf.b2), np.ascontiguousarray(cf.p2),
        cf.r, cf.kappa, cf.V, cf.A, float(cf.vr), edges, first, out)


def _quadratic(cf: Any, vr_pu: np.ndarray, a: np.ndarray):
    """(A, B, C, D, √max(D, 0)) of A σ² − 2 B σ + C with a = r_i + V_i τ, shape (N, cells)."""
    B = vr_pu + a * cf.V[:, None]
    C = cf.p2[:, None, :, None] - a * a
    A = cf.A[:, None]
    D = B * B - A * C
    return A, B, C, D, np.sqrt(np.maximum(D, 0.0))


def lower_bound(cf: Any, held: np.ndarray, exits: np.ndarray, edges) -> np.ndarray:
    """A certified lower bound of T on each cell, shape (S, 4, cells).

    A region i that holds the robot (|p_i| <= r_i) has C_i <= 0 for every turn, so
    its interval contains σ = 0 and T >= τ + hi_i >= w m0 + ``exits[..., i, :]``.
    """
    bound = np.where(held[:, None, :, None], exits, 0.0).max(axis=2)
    return cf.w * edges[:-1] + bound


def first_point_bound(cf: Any, edges: np.ndarray) -> np.ndarray:
    """A lower bound of min(I_i(m) ∩ [0, ∞)) over each cell, shape (S, 4, N, cells).

    For σ >= 0, f_i falls as a_i or p_i·u grows, so the set {σ >= 0 : f_i <= 0}
    only grows with them. With a_i(m1) and the largest p_i·u of the cell it
    contains the interval of every m of the cell: its first point bounds theirs.
    inf where that set is empty (no interval, or one in the past, anywhere in the
    cell).
    """
    kern = compiled()
    if kern is not None:
        return _compiled_bounds(kern, cf, edges, True)
    m0, m1 = edges[:-1], edges[1:]
    sin, cos = np.sin(edges), np.cos(edges)
    vr_pu = cf.b1[..., None] * sin + cf.b2[..., None] * cos  # (S, 4, N, edges)
    vr_pu = np.maximum(vr_pu[..., :-1], vr_pu[..., 1:])
    turn = np.arctan2(cf.b1, cf.b2)[..., None]  # where p·u is largest: +|p|
    hyp = cf.vr * np.sqrt(cf.p2)[:, None, :, None]
    vr_pu = np.where((turn >= m0) & (turn <= m1), hyp, vr_pu)
    A, B, C, D, root = _quadratic(cf, vr_pu, cf.r[:, None] + cf.kappa[:, None] * m1)
    with np.errstate(divide="ignore", invalid="ignore"):
        hi = np.where(B >= 0, (B + root) / A, -C / (root - B))
        lo = np.where(B + root > 0, C / (B + root), -np.inf)
    first = np.maximum(np.nan_to_num(lo, nan=0.0, neginf=0.0), 0.0)
    return np.where((D < 0) | (hi < 0), np.inf, first)
