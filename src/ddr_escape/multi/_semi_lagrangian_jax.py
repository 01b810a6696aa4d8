"""The semi-Lagrangian step of :mod:`._semi_lagrangian` in ``jax.numpy``, on any jax device.

The same monotone scheme, piece by piece (docs/multi.md, "The numerical value"): the
regions' upwind move (:func:`._semi_lagrangian.region_move`), the robot's four vertex
controls (the translations as index shifts, the edges' target data written in, the
two rotations in place as a gather of 4 nodes with fixed weights, those of
:func:`._semi_lagrangian.rotation_weights`, on every plane), the information patterns
"regions", "robot", "split" and "mixed" of :func:`._semi_lagrangian.scheme_step`, and
the iteration T <- P(S[T]) of :func:`._semi_lagrangian.iterate` under
``jax.lax.while_loop`` (the same stop: largest change <= tolerance, or the limit on
iterations), with P the clip into [lower, upper] (lower = upper at the fixed nodes).

Functional (no in-place update), float64 (inside ``jax.enable_x64``, jax's global
setting untouched). It runs on the device jax picks: a GPU if the jax installed sees
one, else the CPU. jax (extra ``hji``) is imported only when a solve runs, so the
package imports without it.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..verify._hji import _x64_context
from ._semi_lagrangian import shift_planes, substeps

__all__ = ["import_jax", "solve"]


def import_jax() -> Any:
    """The ``jax`` module; ImportError saying to install the hji extra if it is missing."""
    try:
        import jax  # deferred: jax is the optional hji extra
    except ImportError as exc:
        raise ImportError(
            "backend='jax' needs jax: install the hji extra (pip install 'ddr-escape[hji]'), "
            "or for a GPU the jax build for it (e.g. pip install -U 'jax[cuda12]')"
        ) from exc
    return jax


def _upwind_gain(jnp: Any, T: Any, ax: int, h: float) -> Any:
    """max(T(+h) - T, T(-h) - T, 0) / h along axis ``ax``, edges replicated, squared."""
    diff = jnp.diff(T, axis=ax)  # T(k+1) - T(k) at k = 0 .. n-2
    pad = [(0, 0)] * T.ndim
    pad[ax] = (0, 1)
    forward = jnp.pad(jnp.maximum(diff, 0.0), pad)  # at k, 0 at n - 1
    pad[ax] = (1, 0)
    backward = jnp.pad(jnp.maximum(-diff, 0.0), pad)  # at k + 1, 0 at 0
    d = jnp.maximum(forward, backward) * (1.0 / h)
    return d * d


def _region_move(jnp: Any, T: Any, plane: int, rho: float, h: float) -> Any:
    """:func:`._semi_lagrangian.region_move`: sub-steps of at most h/√2."""
    if rho <= 0:
        return T
    steps, r = substeps(rho, h)
    for _ in range(steps):
        g = _upwind_gain(jnp, T, 2 * plane, h) + _upwind_gain(jnp, T, 2 * plane + 1, h)
        T = T + jnp.sqrt(g) * r
    return T


def _regions(jnp: Any, T: Any, rhos: tuple[float, ...], h: float) -> Any:
    for plane, rho in enumerate(rhos):
        T = _region_move(jnp, T, plane, rho, h)
    return T


def _shift_y(jnp: Any, W: Any, step: float) -> Any:
    """:func:`._semi_lagrangian._shift_y`: every centre moved by ``step`` nodes in y
    (:func:`._semi_lagrangian.shift_planes`, functional)."""
    def take(A: Any, idx: np.ndarray, ax: int) -> Any:
        return jnp.take(A, idx, axis=ax)

    def blend(A: Any, idx: np.ndarray, nxt: np.ndarray, frac: float, ax: int) -> Any:
        return jnp.take(A, idx, axis=ax) * (1.0 - frac) + jnp.take(A, nxt, axis=ax) * frac

    return shift_planes(W, step, take, blend)


def _rotate_rows(M: Any, index: Any, weights: Any) -> Any:
    """The gather on axis 0 of M (m, ...): sum_k weights[:, k] M[index[:, k]], in k order."""
    shape = (-1,) + (1,) * (M.ndim - 1)
    out = weights[:, 0].reshape(shape) * M[index[:, 0]]
    for k in range(1, 4):
        out = out + weights[:, k].reshape(shape) * M[index[:, k]]
    return out


def _robot_step(jnp: Any, W: Any, rotations: tuple, shift: float, edges: Any) -> Any:
    """:func:`._semi_lagrangian.robot_step` with ``rotations`` as (index, weights) pairs."""
    forward = _shift_y(jnp, W, -shift)
    backward = _shift_y(jnp, W, shift)
    if edges is not None:
        (i_f, v_f), (i_b, v_b) = edges
        forward = forward.reshape(-1).at[i_f].set(v_f).reshape(W.shape)
        backward = backward.reshape(-1).at[i_b].set(v_b).reshape(W.shape)
    out = jnp.minimum(forward, backward)
    m = W.shape[0] ** 2
    if W.ndim == 2:
        flat = W.reshape(m)
        res = out.reshape(m)
        for index, weights in rotations:
            res = jnp.minimum(res, _rotate_rows(flat, index, weights))
        return res.reshape(W.shape)
    M = W.reshape(m, m)
    res = out.reshape(m, m)
    for index, weights in rotations:
        part = _rotate_rows(M, index, weights)  # rotate plane 1 (rows)
        part = _rotate_rows(part.T, index, weights).T  # rotate plane 2 (columns)
        res = jnp.minimum(res, part)
    return res.reshape(W.shape)


def _scheme_step(jnp: Any, T: Any, dt: float, rhos: tuple[float, ...], h: float,
                 rotations: tuple, informed: str, shift: float, edges: Any,
                 weight: float) -> Any:
    """:func:`._semi_lagrangian.scheme_step` (not projected)."""
    if informed == "mixed":
        e_regions, e_robot = (None, None) if edges is None else edges
        out = _scheme_step(jnp, T, dt, rhos, h, rotations, "robot", shift, e_robot, weight)
        other = _scheme_step(jnp, T, dt, rhos, h, rotations, "regions", shift, e_regions,
                             weight)
        return out + (other - out) * weight  # (1 - w) S_robot + w S_regions
    if informed == "regions":
        out = _robot_step(jnp, _regions(jnp, T, rhos, h), rotations, shift, edges)
    elif informed == "split":
        half = tuple(0.5 * r for r in rhos)
        out = _regions(jnp, _robot_step(jnp, _regions(jnp, T, half, h), rotations, shift,
                                        edges), half, h)
    elif informed == "robot":
        out = _regions(jnp, _robot_step(jnp, T, rotations, shift, edges), rhos, h)
    else:
        raise ValueError(f"informed must be 'regions', 'robot', 'split' or 'mixed', got "
                         f"{informed!r}")
    return out + dt


def solve(
    start: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    *,
    dt: float,
    rhos: tuple[float, ...],
    h: float,
    rotations: tuple[tuple[np.ndarray, np.ndarray], ...],
    informed: str,
    shift: float,
    edges: Any,
    weight: float,
    tolerance: float,
    max_iterations: int,
) -> tuple[np.ndarray, int, float]:
    """Iterate T <- clip(S[T], lower, upper) from ``start`` under ``jax.lax.while_loop``.

    Parameters
    ----------
    start, lower, upper : ndarray (n,)*(2N)
        The start and the projection's bounds, s (lower = upper at the fixed nodes;
        ±inf where a node is free).
    dt : float
        The time step, s. ``rhos``: V_i Δt, m; ``h``: the spacing, m.
    rotations : ((index, weights), (index, weights))
        :func:`._semi_lagrangian.rotation_weights` for the two senses of the turn.
    informed, shift, edges, weight
        As :func:`._semi_lagrangian.scheme_step` (``edges`` of flat indices and values, s).
    tolerance : float
        Stop when the largest change of an iteration is at most this, s.
    max_iterations : int
        A limit on work.

    Returns
    -------
    (T, iterations, last largest change) : (ndarray, int, float)
        T as a numpy array, s, on the host.
    """
    jax = import_jax()
    jnp = jax.numpy
    with _x64_context(jax):
        to = jnp.asarray
        rot = tuple((to(i), to(w, dtype=jnp.float64)) for i, w in rotations)
        data = jax.tree_util.tree_map(to, edges)
        scheme = (float(dt), tuple(float(r) for r in rhos), float(h), informed, shift,
                  float(weight), float(tolerance), int(max_iterations))
        T, k, change = _compiled(jax)(to(start, dtype=jnp.float64),
                                      to(lower, dtype=jnp.float64),
                                      to(upper, dtype=jnp.float64), rot, data, scheme)
        return np.array(T), int(k), float(change)  # a writable host copy


_JITTED: dict[str, Any] = {}  # the jitted iteration, built once (jax's cache then keys the shapes)


def _compiled(jax: Any) -> Any:
    """``jax.jit`` of :func:`_run`, the scheme's constants static (one compile per scheme)."""
    if "run" not in _JITTED:
        _JITTED["run"] = jax.jit(_run, static_argnames=("scheme",))
    return _JITTED["run"]


def _run(T0: Any, lo: Any, hi: Any, rot: tuple, data: Any, scheme: tuple) -> tuple:
    """The while loop of :func:`solve` (traced by jax: T0, lo, hi, rot, data are arrays)."""
    jax = import_jax()
    jnp = jax.numpy
    dt, rhos, h, informed, shift, weight, tolerance, max_iterations = scheme

    def body(state):
        T, k, _ = state
        new = _scheme_step(jnp, T, dt, rhos, h, rot, informed, shift, data, weight)
        new = jnp.minimum(jnp.maximum(new, lo), hi)
        return new, k + 1, jnp.max(jnp.abs(new - T))

    def cond(state):
        _, k, change = state
        return (k < max_iterations) & (change > tolerance)

    state = (T0, jnp.asarray(0, dtype=jnp.int64), jnp.asarray(jnp.inf, dtype=jnp.float64))
    return jax.lax.while_loop(cond, body, state)
