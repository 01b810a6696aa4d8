"""Lawson's turning frame of the continuous-time step: its rotation and its choice.

The rotation Q(φ) that solves ẋ = ω0 y, ẏ = -ω0 x over φ (:func:`turn`, its inverse
:func:`unturn`, applied to states :func:`turned`), the choice of the frame's rate ω0 for a
step (:func:`frame_rate`), a many-play step's first stage and stage rates in that frame
(:func:`lawson_start`, :func:`lawson_rate`: both Dormand-Prince pairs take them), and the
output samples' interpolant in that frame (:func:`hermite`). The step itself, and the method,
are in :mod:`._continuous`.
"""

from __future__ import annotations

import numpy as np

__all__ = ["frame_rate", "frame_rate_of", "frame_rate_one", "hermite", "lawson_rate",
           "lawson_start", "turn", "turned", "unturn"]


def turn(co, si, x, y):
    """Q(φ)(x, y), ``co`` = cos φ and ``si`` = sin φ: the flow of ẋ = ω0 y, ẏ = -ω0 x over
    φ = ω0 t (floats or arrays alike; the same operations in every loop)."""
    return co * x + si * y, co * y - si * x


def unturn(co, si, x, y):
    """Q(φ)^-1 (x, y) = Q(-φ)(x, y) (:func:`turn`)."""
    return co * x - si * y, co * y + si * x


def turned(z: np.ndarray, w: np.ndarray | None, h: np.ndarray, theta: np.ndarray) -> np.ndarray:
    """States z (M, 5) in a step's turning frame at fractions ``theta`` of it, made actual:
    (x, y) turned by Q(ω0 θ h) where ``w`` = ω0 (M,) is not 0 (a copy; z itself if
    ``w`` is None or all 0)."""
    if w is None:
        return z
    rot = np.nonzero(w != 0.0)[0]
    if rot.size == 0:
        return z
    phi = (theta[rot] * h[rot]) * w[rot]
    out = z.copy()
    out[rot, 0], out[rot, 1] = turn(np.cos(phi), np.sin(phi), z[rot, 0], z[rot, 1])
    return out


def frame_rate(z: np.ndarray, f0: np.ndarray) -> np.ndarray:
    """The rate ω0 (M,) of the frame each step from (z, f0) (M, 5) turns in (rad/s).

    The robot's turn rate f0[:, 2] where (x, y) moves more slowly in the frame turning at
    it than in the reduced frame, |f_xy - ω0 (y, -x)| < |f_xy| (a turn in place against a
    pursuer at rest: 0 against ω r); 0 elsewhere (the robot not turning, or a reduced
    state that turns with the robot, as a pursuer that circles it: fixed in the reduced
    frame, turning in the other). Either frame gives a 5th-order step (:mod:`._continuous`);
    this one is the frame in which the step's solution changes least at its start.
    """
    w = f0[:, 2]
    gx, gy = f0[:, 0] - w * z[:, 1], f0[:, 1] + w * z[:, 0]
    slower = gx * gx + gy * gy < f0[:, 0] * f0[:, 0] + f0[:, 1] * f0[:, 1]
    return np.where((w != 0.0) & slower, w, 0.0)


def frame_rate_one(z, f0) -> float:
    """:func:`frame_rate` for one step (z and f0 sequences of 5 floats), in floats."""
    return frame_rate_of(z[0], z[1], f0[0], f0[1], f0[2])


def frame_rate_of(x: float, y: float, fx: float, fy: float, w: float) -> float:
    """:func:`frame_rate` of one step from its start's (x, y), their rates (fx, fy) and the
    robot's turn rate ``w`` (floats: no array, for the compiled loop)."""
    if w == 0.0:
        return 0.0
    gx = fx - w * y
    gy = fy + w * x
    return w if gx * gx + gy * gy < fx * fx + fy * fy else 0.0


def hermite(z0: np.ndarray, z1: np.ndarray, f0: np.ndarray, f1: np.ndarray,
            h: np.ndarray, theta: np.ndarray) -> np.ndarray:
    """The cubic Hermite interpolant of a step at fractions ``theta`` (M,) of it: (M, 5).

    Where the step's frame turns (ω0 = :func:`frame_rate` of (z0, f0) not 0), (x, y) is
    interpolated in that frame (Lawson's step's, module docstring) and turned back, so
    that a turn in place is interpolated exactly however long its step.
    """
    th = theta[:, None]
    hh = h[:, None]
    h00 = (1 + 2 * th) * (1 - th) ** 2
    h10 = th * (1 - th) ** 2
    h01 = th * th * (3 - 2 * th)
    h11 = th * th * (th - 1)
    w = frame_rate(z0, f0)
    if not np.any(w != 0.0):
        return h00 * z0 + h10 * hh * f0 + h01 * z1 + h11 * hh * f1
    # the ends and their rates in the turning frame: p = Q(ω0 (t - t0))^-1 (x, y)
    end = np.cos(h * w), np.sin(h * w)
    p1, g0, g1 = z1.copy(), f0.copy(), f1.copy()
    p1[:, 0], p1[:, 1] = unturn(*end, z1[:, 0], z1[:, 1])
    g0[:, 0], g0[:, 1] = f0[:, 0] - w * z0[:, 1], f0[:, 1] + w * z0[:, 0]
    g1[:, 0], g1[:, 1] = unturn(*end, f1[:, 0] - w * z1[:, 1], f1[:, 1] + w * z1[:, 0])
    return turned(h00 * z0 + h10 * hh * g0 + h01 * p1 + h11 * hh * g1, w, h, theta)


def lawson_start(z: np.ndarray, f0: np.ndarray):
    """(rows that turn, their frame rates ω0, the first stage rates k0 (M, 5)) of Lawson's
    step from (z, f0): ω0 = :func:`frame_rate`, k0 = f0 less the frame's turn on
    (x, y) for those rows (:mod:`._continuous`' docstring)."""
    w = frame_rate(z, f0)
    rot = np.nonzero(w != 0.0)[0]  # rows that turn: Lawson's step (Q = identity elsewhere)
    wr = w[rot]
    k0 = f0.copy()
    k0[rot, 0] = f0[rot, 0] - wr * z[rot, 1]
    k0[rot, 1] = f0[rot, 1] + wr * z[rot, 0]
    return rot, wr, k0


def lawson_rate(fi: np.ndarray, zi: np.ndarray, rot: np.ndarray, wr: np.ndarray, co, si):
    """A stage's rate fi (M, 5) at zi in the step's turning frame: rows ``rot`` (frame rates
    ``wr``, the stage's cos and sin of the frame's turn ``co``, ``si``) turned back; fi itself
    where no row turns."""
    if not rot.size:
        return fi
    ki = fi.copy()
    ki[rot, 0], ki[rot, 1] = unturn(co, si, fi[rot, 0] - wr * zi[rot, 1],
                                    fi[rot, 1] + wr * zi[rot, 0])
    return ki
