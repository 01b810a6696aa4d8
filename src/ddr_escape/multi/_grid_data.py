"""What is known exactly on the grid of the numerical value (N = 1 or 2; :mod:`._numerical`).

* :func:`grid_bounds`: the certified bounds at every node (mirror symmetry x -> -x);
* the target's data: the signed exit-time extension -min_i (|p_i| - r_i)/(V_r - V_i)
  outside every region, at the nodes and at the translations' departure points beyond
  the box.

The grid is ``axis`` (n,) on each of the 2N axes, node ``T[i1, j1, ..., iN, jN]`` at
(x_1, y_1, ...) = (axis[i1], axis[j1], ...), the centres in the robot's frame of eq. (2).
"""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["edge_data", "exit_extension", "grid_bounds"]

_BOUNDS_CHUNK = 1 << 18  # states per call of the bounds


def _states(axis: np.ndarray, planes: int, index: np.ndarray) -> np.ndarray:
    """Reduced centres (S, planes, 2) of flat node indices of the (n,)*(2 planes) grid."""
    n = axis.size
    sub = np.unravel_index(index, (n,) * (2 * planes))
    return np.stack([axis[s] for s in sub], axis=-1).reshape(-1, planes, 2)


def grid_bounds(game: Any, axis: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Certified (lower, upper) at every node of the grid, s (``axis`` on each of the 2N axes).

    The game is symmetric under the mirror x -> -x of every centre (with the
    turn's sense reversed), so the bounds are computed on the half x_1 >= 0 and
    mirrored; nodes outside every region have value 0 and are not computed.
    """
    n = axis.size
    planes = game.n_regions
    shape = (n,) * (2 * planes)
    lower = np.zeros(shape)
    upper = np.zeros(shape)
    mid = n // 2
    half = np.arange(mid * n ** (2 * planes - 1), n ** (2 * planes))  # x_1 index >= mid
    radii = game.radii
    for start in range(0, half.size, _BOUNDS_CHUNK):
        idx = half[start : start + _BOUNDS_CHUNK]
        P = _states(axis, planes, idx)
        inside = (np.hypot(P[..., 0], P[..., 1]) <= radii).any(axis=-1)
        idx, P = idx[inside], P[inside]
        if idx.size == 0:
            continue
        lo, up = game.bounds(P)
        lower.flat[idx] = lo
        upper.flat[idx] = up
    # mirror: node (i1, j1, i2, j2) <-> (n-1-i1, j1, n-1-i2, j2)
    flip = tuple(range(0, 2 * planes, 2))
    mirrored_lower = np.flip(lower, axis=flip)
    mirrored_upper = np.flip(upper, axis=flip)
    left = (slice(0, mid),)
    lower[left] = mirrored_lower[left]
    upper[left] = mirrored_upper[left]
    return lower, upper


def exit_extension(game: Any, axis: np.ndarray) -> np.ndarray:
    """-min_i (|p_i| - r_i)/(V_r - V_i) at every node (negative outside every region)."""
    n = axis.size
    planes = game.n_regions
    X, Y = np.meshgrid(axis, axis, indexing="ij")
    R = np.hypot(X, Y)
    out = None
    for i, (speed, radius) in enumerate(game.regions):
        t = (R - radius) / (game.evader_speed - speed)
        shape = [1] * (2 * planes)
        shape[2 * i], shape[2 * i + 1] = n, n
        t = t.reshape(shape)
        out = t if out is None else np.minimum(out, t)
    return -np.broadcast_to(out, (n,) * (2 * planes))


def edge_data(
    game: Any, axis: np.ndarray, step: int, rhos: tuple[float, ...] | None
) -> tuple[np.ndarray, np.ndarray]:
    """Known values where a translation's departure point leaves the box, outside every region.

    The translation moves every centre by ``step`` nodes in y. At the nodes whose
    departure point p' lies beyond the box on some plane and outside every region,
    the value is target data: the extension -min_i (|p'_i| - r_i)/(V_r - V_i) when the
    robot answers (``rhos`` None), and, when the regions answer first (their move of
    at most ρ_i brings each centre at most ρ_i closer), -min_i (max(|p'_i| - ρ_i, 0) -
    r_i)/(V_r - V_i), where that is still negative. Returns (flat indices, values).
    """
    n = axis.size
    planes = game.n_regions
    shape = (n,) * (2 * planes)
    j = np.arange(n) + step
    beyond = (j < 0) | (j > n - 1)
    mask = np.zeros(shape, dtype=bool)
    for i in range(planes):
        view = [1] * (2 * planes)
        view[2 * i + 1] = n
        mask |= beyond.reshape(view)
    index = np.flatnonzero(mask)
    P = _states(axis, planes, index)
    P[..., 1] += step * (axis[1] - axis[0])
    dist = np.hypot(P[..., 0], P[..., 1])
    if rhos is not None:
        dist = np.maximum(dist - np.asarray(rhos), 0.0)
    ext = -np.min((dist - game.radii) / (game.evader_speed - game.speeds), axis=-1)
    keep = ext < 0
    return index[keep], ext[keep]
