"""Equations of motion: realistic space (eq. 1), reduced space (eq. 3), retro time (eq. 17).

It also holds the exact motion under constant controls (:func:`propagate`: the
robot on a circular arc, the pursuer on a straight line), which the simulator
chains between control updates.

Controls follow the paper. The evader's wheel speeds u1 (left) and u2 (right) lie
in [-V_r^max, V_r^max]; the robot translates at (u1 + u2)/2 and turns at
(u2 - u1)/(2b). In realistic space the pursuer moves at speed v_p in [0, V_d^max]
with world heading ψ_p; in reduced space the same motion is (v1, v2) with
v1 = v_p and v2 = θ_e - ψ_p.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from ._validation import as_real_array

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

    from ._parameters import GameParameters as Game

__all__ = [
    "angular_speed",
    "propagate",
    "realistic_rate",
    "realistic_dynamics",
    "reduced_dynamics",
    "retro_reduced_dynamics",
    "translational_speed",
]


def translational_speed(u1: ArrayLike, u2: ArrayLike) -> np.ndarray:
    """(u1 + u2)/2: the robot's forward speed, m/s."""
    return (as_real_array("u1", u1) + as_real_array("u2", u2)) / 2.0


def angular_speed(game: Game, u1: ArrayLike, u2: ArrayLike) -> np.ndarray:
    """(u2 - u1)/(2b): the robot's turn rate, rad/s, counter-clockwise in the world."""
    return (as_real_array("u2", u2) - as_real_array("u1", u1)) / (2.0 * game.half_axle)


def realistic_dynamics(
    game: Game,
    state: ArrayLike,
    u1: ArrayLike,
    u2: ArrayLike,
    v_p: ArrayLike,
    psi_p: ArrayLike,
) -> np.ndarray:
    """Time derivative of the realistic state, eq. (1).

    Parameters
    ----------
    game : Game
    state : array_like, shape (..., 5)
        (x_p, y_p, x_e, y_e, θ_e) in m, m, m, m, rad.
    u1, u2 : array_like
        Left and right wheel speeds, m/s.
    v_p : array_like
        Pursuer speed, m/s.
    psi_p : array_like
        Pursuer heading ψ_p, rad, counter-clockwise from the world x-axis.

    Returns
    -------
    ndarray, shape (..., 5)
        (ẋ_p, ẏ_p, ẋ_e, ẏ_e, θ̇_e).
    """
    state = as_real_array("state", state)
    if state.shape[-1:] != (5,):
        raise ValueError(f"state must have last dimension 5, got shape {state.shape}")
    th = state[..., 4]
    v = translational_speed(u1, u2)
    w = angular_speed(game, u1, u2)
    vp = as_real_array("v_p", v_p)
    psi = as_real_array("psi_p", psi_p)
    out = np.broadcast_arrays(
        vp * np.cos(psi), vp * np.sin(psi), v * np.cos(th), v * np.sin(th), w + 0.0 * th
    )
    return np.stack(out, axis=-1)


def reduced_dynamics(
    game: Game,
    x: ArrayLike,
    y: ArrayLike,
    u1: ArrayLike,
    u2: ArrayLike,
    v1: ArrayLike,
    v2: ArrayLike,
) -> tuple[np.ndarray, np.ndarray]:
    """Forward-time reduced dynamics f(x_R, u, v), eq. (3).

    ``ẋ = ω y + v1 sin v2`` and ``ẏ = -ω x - (u1+u2)/2 + v1 cos v2`` with
    ω = (u2-u1)/(2b). Lengths in m, speeds in m/s, v2 in rad.
    """
    x = as_real_array("x", x)
    y = as_real_array("y", y)
    w = angular_speed(game, u1, u2)
    v = translational_speed(u1, u2)
    v1 = as_real_array("v1", v1)
    v2 = as_real_array("v2", v2)
    return w * y + v1 * np.sin(v2), -w * x - v + v1 * np.cos(v2)


def retro_reduced_dynamics(
    game: Game, x: ArrayLike, y: ArrayLike, u1: ArrayLike, u2: ArrayLike, v1: ArrayLike,
    v2: ArrayLike
) -> tuple[np.ndarray, np.ndarray]:
    """Retro-time reduced dynamics (derivatives with respect to τ = t_f - t), eq. (17)."""
    dx, dy = reduced_dynamics(game, x, y, u1, u2, v1, v2)
    return -dx, -dy


def realistic_rate(game: Game, controls: np.ndarray, state: np.ndarray) -> np.ndarray:
    """Eq. (1) for one state: the scalar twin of :func:`realistic_dynamics`.

    What an ODE solver calls at every step, where numpy's per-call overhead
    dominates; the tests check that both give the same derivative.

    Parameters
    ----------
    game : Game
    controls : array_like, shape (4,)
        (u1, u2, v_p, ψ_p): m/s, m/s, m/s, rad.
    state : array_like, shape (5,)
        (x_p, y_p, x_e, y_e, θ_e) in m, m, m, m, rad.

    Returns
    -------
    ndarray, shape (5,)
        (ẋ_p, ẏ_p, ẋ_e, ẏ_e, θ̇_e).
    """
    u1, u2, vp, psi = controls
    v = 0.5 * (u1 + u2)
    th = state[4]
    return np.array(
        [
            vp * math.cos(psi),
            vp * math.sin(psi),
            v * math.cos(th),
            v * math.sin(th),
            (u2 - u1) / (2.0 * game.half_axle),
        ]
    )


def propagate(game: Game, state: ArrayLike, controls: ArrayLike, dt: ArrayLike) -> np.ndarray:
    """Exact solution of eq. (1) under constant controls, dt seconds later.

    With wheel speeds u1, u2 the robot translates at v = (u1+u2)/2 and turns at
    ω = (u2-u1)/(2b). Integrating ẋ_e = v cos θ_e, ẏ_e = v sin θ_e with
    θ_e(t) = θ_0 + ω t gives a circular arc of radius v/ω:

        x_e(t) = x_0 + v t sinc(ω t / 2) cos(θ_0 + ω t / 2)
        y_e(t) = y_0 + v t sinc(ω t / 2) sin(θ_0 + ω t / 2)

    with sinc(a) = sin(a)/a, which is exact for ω = 0 (straight line) and for
    v = 0 (rotation in place) alike. The pursuer moves on a straight line.

    Parameters
    ----------
    game : Game
    state : array_like, shape (5,)
        (x_p, y_p, x_e, y_e, θ_e) at dt = 0, m and rad.
    controls : array_like, shape (4,)
        (u1, u2, v_p, ψ_p): m/s, m/s, m/s, rad.
    dt : array_like
        Elapsed times, s.

    Returns
    -------
    ndarray, shape dt.shape + (5,)
    """
    xp, yp, xe, ye, th = np.asarray(state, dtype=float)
    u1, u2, vp, psi = np.asarray(controls, dtype=float)
    dt = np.asarray(dt, dtype=float)
    v = 0.5 * (u1 + u2)
    w = (u2 - u1) / (2.0 * game.half_axle)
    half = 0.5 * w * dt
    chord = v * dt * np.sinc(half / np.pi)
    mid = th + half
    return np.stack(
        np.broadcast_arrays(
            xp + vp * dt * np.cos(psi),
            yp + vp * dt * np.sin(psi),
            xe + chord * np.cos(mid),
            ye + chord * np.sin(mid),
            th + w * dt,
        ),
        axis=-1,
    )
