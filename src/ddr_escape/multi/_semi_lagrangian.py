"""A monotone semi-Lagrangian scheme for the minimum escape time, N = 1 or 2 regions.

State: the N centres in the robot's frame of eq. (2) on a uniform grid of the box
[-L, L]^(2N), ``T[i1, j1, ..., iN, jN]`` at (x_1, y_1, ..., x_N, y_N) =
(axis[i1], axis[j1], ...). Reduced dynamics (eq. 3 for every centre, one robot):

    ẋ_i = ω y_i + d_ix,   ẏ_i = -ω x_i - v + d_iy,   |d_i| <= V_i,

with v = (u1 + u2)/2, ω = (u2 - u1)/(2b) and the wheel speeds (u1, u2) in
[-V_r, V_r]². One step of length Δt = k h / V_r (h the spacing, k a whole number of
nodes, the robot's translation in one step, whole by default; docs/multi.md measures
k = 1 to 4 and two fractional ones) is

    S[T](p) = Δt + min_u  I[ M_N ∘ ... ∘ M_1 [T] ]( Φ_u(p) ),

* the regions' move M_i (the regions maximise, jointly: the cooperative value),
  an upwind (Rouy-Tourin) approximation of max over |d| <= V_i Δt of
  T(p_i + d): M_i[T] = T + ρ_i |∇_i T|_+, with one-sided differences
  D = max(T(+h) - T, T(-h) - T, 0) / h per axis and ρ_i = V_i Δt, split in
  sub-steps of at most h/√2 (the condition for monotonicity);
* the robot's move Φ_u (it minimises) over the four vertices of the wheel box,
  exactly: forward / backward (every centre shifts by ∓k h in y, k nodes; for a
  fractional k, a linear interpolation in y) and
  rotation in place by ±V_r Δt / b (every centre rotates about the robot; a
  bilinear interpolation I per plane, a sparse matrix applied on the plane's
  axes). The Hamiltonian is linear in (u1, u2), so the vertices suffice.

Departure points outside the box are moved onto it (edge values), except the
translations' departure points outside every region, where the exact target data
is used (``edges``, computed by :mod:`._numerical`). Every piece is
monotone (non-negative interpolation weights, max and min, and the upwind move
under the stated sub-step), so S is monotone; the proofs and the consistency
argument are in docs/multi.md ("The numerical value").

The solve iterates T <- P(S[T]) from a given start, where P fixes Dirichlet
nodes and clips into [lower, upper] elsewhere (P is monotone too). Memory: a
few arrays of the grid's size; the robot step runs over chunks of plane-1 rows.
numpy and scipy only; the same step in jax (on a GPU if jax sees one) is
:mod:`._semi_lagrangian_jax`.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

__all__ = [
    "rotation_weights", "rotation_matrix", "shift_indices", "region_move", "robot_step",
    "scheme_step", "iterate",
]

_ROWS_PER_CHUNK = 256  # plane-1 rows per chunk of the robot step (bounds temporaries)


def rotation_weights(axis: np.ndarray, angle: float) -> tuple[np.ndarray, np.ndarray]:
    """The bilinear gather of one plane rotated clockwise by ``angle``: 4 nodes, 4 weights each.

    Node q = i n + j (at (axis[i], axis[j])) takes the value at
    (x cos θ + y sin θ, -x sin θ + y cos θ), the position of a still point after
    the robot turns by θ = ``angle`` in place (rad, clockwise, eq. 3 with v = 0),
    as sum_k weights[q, k] T[index[q, k]] (flat plane indices, increasing in k).
    Points outside the box are moved onto it. Non-negative weights summing to 1.
    Returns (index int64 (n², 4), weights float64 (n², 4)); :func:`rotation_matrix`
    and the jax step (:mod:`._semi_lagrangian_jax`) both use it.
    """
    n = axis.size
    h = axis[1] - axis[0]
    X, Y = np.meshgrid(axis, axis, indexing="ij")
    c, s = math.cos(angle), math.sin(angle)
    xd = np.clip(X * c + Y * s, axis[0], axis[-1])
    yd = np.clip(-X * s + Y * c, axis[0], axis[-1])
    fx = (xd - axis[0]) / h
    fy = (yd - axis[0]) / h
    i0 = np.clip(np.floor(fx).astype(np.int64), 0, n - 2)
    j0 = np.clip(np.floor(fy).astype(np.int64), 0, n - 2)
    wx = np.clip(fx - i0, 0.0, 1.0)
    wy = np.clip(fy - j0, 0.0, 1.0)
    index = np.stack(
        [i0 * n + j0, i0 * n + j0 + 1, (i0 + 1) * n + j0, (i0 + 1) * n + j0 + 1], axis=-1
    ).reshape(n * n, 4)
    weights = np.stack(
        [(1 - wx) * (1 - wy), (1 - wx) * wy, wx * (1 - wy), wx * wy], axis=-1
    ).reshape(n * n, 4)
    return index, weights


def rotation_matrix(axis: np.ndarray, angle: float) -> Any:
    """Bilinear interpolation at the nodes of one plane rotated clockwise by ``angle``.

    Row q (node (axis[i], axis[j]), q = i n + j) holds the weights of
    :func:`rotation_weights` (the value at the position of a still point after the
    robot turns by θ = ``angle`` in place, rad, clockwise). Returns a
    ``scipy.sparse.csr_matrix`` of shape (n², n²).
    """
    from scipy import sparse  # deferred: scipy (heavy), only when a solve runs

    m = axis.size ** 2
    index, weights = rotation_weights(axis, angle)
    rows = np.repeat(np.arange(m), 4)
    return sparse.csr_matrix((weights.reshape(-1), (rows, index.reshape(-1))), shape=(m, m))


def _upwind_gain(T: np.ndarray, ax: int, h: float) -> np.ndarray:
    """max(T(+h) - T, T(-h) - T, 0) / h along axis ``ax``, edges replicated, squared."""
    d = np.zeros_like(T)
    n = T.shape[ax]
    lo = [slice(None)] * T.ndim
    hi = [slice(None)] * T.ndim
    lo[ax], hi[ax] = slice(0, n - 1), slice(1, n)
    lo, hi = tuple(lo), tuple(hi)
    diff = T[hi] - T[lo]  # T(k+1) - T(k) at k = 0 .. n-2
    np.maximum(d[lo], diff, out=d[lo])  # forward difference at k
    np.maximum(d[hi], -diff, out=d[hi])  # backward difference at k + 1
    d *= 1.0 / h
    d *= d
    return d


def substeps(rho: float, h: float) -> tuple[int, float]:
    """The sub-steps of a region's move by ``rho`` m on a grid of spacing ``h`` m: (count,
    length m), each at most h/√2 (the monotonicity condition of :func:`region_move`). Used
    by both backends."""
    steps = max(1, math.ceil(rho * math.sqrt(2.0) / h - 1e-12))
    return steps, rho / steps


def region_move(T: np.ndarray, plane: int, rho: float, h: float) -> np.ndarray:
    """Region ``plane`` moves by at most ``rho`` m to maximise T (upwind, monotone).

    M[T] = T + ρ sqrt(Dx² + Dy²) on the plane's axes (2 plane, 2 plane + 1), in
    sub-steps of at most h/√2 (the monotonicity condition: ∂M/∂T(node) =
    1 - ρ (Dx + Dy)/(h |D|) >= 1 - ρ √2 / h).
    """
    if rho <= 0:
        return T
    steps, r = substeps(rho, h)
    for _ in range(steps):
        g = _upwind_gain(T, 2 * plane, h)
        g += _upwind_gain(T, 2 * plane + 1, h)
        np.sqrt(g, out=g)
        g *= r
        T = T + g
    return T


def shift_indices(n: int, step: float) -> tuple[np.ndarray, np.ndarray | None, float]:
    """The nodes a shift by ``step`` nodes reads on an axis of ``n`` nodes (edges replicated).

    Returns (idx, nxt, f): the value at node j is (1 - f) W[idx[j]] + f W[nxt[j]], with
    ``nxt`` None for a whole ``step`` (f = 0: an exact shift). Used by both backends.
    """
    whole = math.floor(step)
    frac = step - whole
    idx = np.clip(np.arange(n) + whole, 0, n - 1)
    if frac <= 1e-12:
        return idx, None, 0.0
    return idx, np.clip(np.arange(n) + whole + 1, 0, n - 1), frac


def shift_planes(W: Any, step: float, take: Callable[[Any, np.ndarray, int], Any],
                 blend: Callable[[Any, np.ndarray, np.ndarray, float, int], Any]) -> Any:
    """W at every node with every centre moved by ``step`` nodes in y (edges replicated),
    plane by plane, for both backends: ``take(A, idx, axis)`` the exact shift of a whole
    ``step``, ``blend(A, idx, nxt, f, axis)`` the linear interpolation (1 - f) A[idx] +
    f A[nxt] along ``axis`` of a fractional one (:func:`shift_indices`)."""
    out = W
    for plane in range(W.ndim // 2):
        ax = 2 * plane + 1
        idx, nxt, frac = shift_indices(out.shape[ax], step)
        out = take(out, idx, ax) if nxt is None else blend(out, idx, nxt, frac, ax)
    return out


def _take(W: np.ndarray, idx: np.ndarray, ax: int) -> np.ndarray:
    return np.take(W, idx, axis=ax)


def _blend(W: np.ndarray, idx: np.ndarray, nxt: np.ndarray, frac: float,
           ax: int) -> np.ndarray:
    """(1 - frac) W[idx] + frac W[nxt] along ``ax``, in place in the first gather (two
    arrays of W's size at a time, not four)."""
    lo = np.take(W, idx, axis=ax)
    lo *= 1.0 - frac
    hi = np.take(W, nxt, axis=ax)
    hi *= frac
    lo += hi
    return lo


def _shift_y(W: np.ndarray, step: float) -> np.ndarray:
    """W at every node with every centre moved by ``step`` nodes in y (edges replicated).

    A whole ``step`` is an exact shift. A fractional one, step = s + f (s whole, 0 < f < 1),
    is the linear interpolation (1 - f) W(j + s) + f W(j + s + 1) per plane (non-negative
    weights: monotone; on two planes their product, the bilinear interpolation).
    """
    return shift_planes(W, step, _take, _blend)


def robot_step(
    W: np.ndarray, rotations: tuple[Any, ...], shift: float = 1, edges: tuple | None = None
) -> np.ndarray:
    """min over the robot's four vertex controls of W at the departure point, shape of W.

    Forward (v = V_r, ω = 0) for Δt = ``shift`` h / V_r: every centre moves by
    -``shift`` h in y, node index - ``shift`` (exact for a whole ``shift``, linear
    interpolation in y otherwise); backward: + ``shift``; the two rotations in place:
    ``rotations`` (one sparse bilinear matrix per sense, for the same Δt) applied on
    every plane.

    ``edges``: optional data for the translations' departure points that leave the
    box, ``((index, values), (index, values))`` for the shifts -``shift`` and
    +``shift``: the flat node indices and the known value at their departure points
    (they replace the edge values there; data, so the step stays monotone).
    """
    forward = _shift_y(W, -shift)
    backward = _shift_y(W, shift)
    if edges is not None:
        for arr, (index, values) in zip((forward, backward), edges, strict=True):
            arr.reshape(-1)[index] = values
    out = np.minimum(forward, backward, out=forward)
    n = W.shape[0]
    planes = W.ndim // 2
    m = n * n
    if planes == 1:
        flat = W.reshape(m)
        res = out.reshape(m)
        for R in rotations:
            np.minimum(res, R @ flat, out=res)
        return out
    M = W.reshape(m, m)
    res = out.reshape(m, m)
    for R in rotations:
        for start in range(0, m, _ROWS_PER_CHUNK):
            rows = slice(start, min(m, start + _ROWS_PER_CHUNK))
            part = R[rows] @ M  # rotate plane 1 (rows)
            part = (R @ part.T).T  # rotate plane 2 (columns)
            np.minimum(res[rows], part, out=res[rows])
    return out


def _regions(T: np.ndarray, rhos: tuple[float, ...], h: float) -> np.ndarray:
    for plane, rho in enumerate(rhos):
        T = region_move(T, plane, rho, h)
    return T


def scheme_step(
    T: np.ndarray,
    dt: float,
    rhos: tuple[float, ...],
    h: float,
    rotations: tuple,
    informed: str = "regions",
    shift: float = 1,
    edges: tuple | None = None,
    weight: float = 0.5,
) -> np.ndarray:
    """One step of the scheme (not yet projected).

    ``informed="regions"``: S[T](p) = Δt + min_u I[M_N ... M_1 T](Φ_u(p)), the
    robot moves and the regions answer (the discrete upper value).
    ``informed="robot"``: S[T] = Δt + M_N ... M_1[min_u I[T](Φ_u(.))], the
    regions move and the robot answers (the discrete lower value).
    ``informed="split"``: S[T] = Δt + M^½[min_u I[M^½ T](Φ_u(.))], the regions move
    by half of ρ_i before the robot and by half after it.
    ``informed="mixed"``: w S_regions[T] + (1 - w) S_robot[T] with w = ``weight`` in
    [0, 1] (non-negative weights of two monotone steps: monotone; both are consistent
    with the same Isaacs equation, so is the combination); ``edges`` is then the pair
    (regions' edges, robot's edges).
    ``shift``: Δt = ``shift`` h / V_r, the robot's translation in nodes; ``dt``,
    ``rhos`` (V_i Δt) and ``rotations`` must be for the same Δt. ``edges``: see
    :func:`robot_step` (the values of what the robot step is applied to: after the
    regions' move when they answer, before it when the robot answers).
    """
    if informed == "mixed":
        e_regions, e_robot = (None, None) if edges is None else edges
        out = scheme_step(T, dt, rhos, h, rotations, "robot", shift, e_robot)
        other = scheme_step(T, dt, rhos, h, rotations, "regions", shift, e_regions)
        other -= out
        other *= weight
        out += other  # (1 - w) S_robot + w S_regions, Δt included once
        return out
    if informed == "regions":
        out = robot_step(_regions(T, rhos, h), rotations, shift, edges)
    elif informed == "split":
        half = tuple(0.5 * r for r in rhos)
        out = _regions(robot_step(_regions(T, half, h), rotations, shift, edges), half, h)
    else:
        out = _regions(robot_step(T, rotations, shift, edges), rhos, h)
        out = out.copy() if out is T else out
    out += dt
    return out


def iterate(
    start: np.ndarray,
    step,
    project,
    *,
    tolerance: float,
    max_iterations: int,
) -> tuple[np.ndarray, int, float]:
    """T <- project(step(T)) from ``start`` until the largest change is <= ``tolerance``.

    Returns (T, iterations, last largest change). The count is a limit on work,
    not on time.
    """
    T = start
    change = math.inf
    k = 0
    while k < max_iterations:
        new = project(step(T))
        change = float(np.max(np.abs(new - T)))
        T = new
        k += 1
        if change <= tolerance:
            break
    return T, k, change
