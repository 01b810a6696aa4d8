"""The Hamiltonian, the min-max condition, the optimal controls and the costate.

Section V of the paper, eqs. (9)-(16). With ω = (u2-u1)/(2b) and v = (u1+u2)/2,

    H = λ_x (ω y + v1 sin v2) + λ_y (-ω x - v + v1 cos v2) + 1         (eq. 10)

is affine in u1 and u2: ∂H/∂u_i = S_i / 2 with the *switching functions*

    S1 = (-y λ_x + x λ_y)/b - λ_y,    S2 = (y λ_x - x λ_y)/b - λ_y,

so the evader's minimising controls are u_i* = -sgn(S_i) V_r^max (eq. 12) and the
pursuer's maximising ones v1* = V_d^max, (sin v2*, cos v2*) = λ/|λ| (eq. 13).
The retro-time costate equation (eqs. 14-16) is λ̊ = ∂H/∂x_R.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ._dynamics import angular_speed, reduced_dynamics
from ._frames import wrap_angle
from ._validation import as_real_array

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

    from ._parameters import GameParameters as Game

__all__ = [
    "costate_retro_rate",
    "hamiltonian",
    "minmax_hamiltonian",
    "optimal_evader_controls",
    "optimal_pursuer_controls",
    "switching_functions",
]


def hamiltonian(
    game: Game,
    x: ArrayLike,
    y: ArrayLike,
    lam_x: ArrayLike,
    lam_y: ArrayLike,
    u1: ArrayLike,
    u2: ArrayLike,
    v1: ArrayLike,
    v2: ArrayLike,
) -> np.ndarray:
    """H(x_R, λ, u, v) = λ·f(x_R, u, v) + 1 of eqs. (9)-(10), dimensionless.

    Parameters
    ----------
    game : Game
    x, y : array_like
        Reduced state, m.
    lam_x, lam_y : array_like
        Costate λ, s/m (the gradient of the value when H is scaled to 0).
    u1, u2 : array_like
        Wheel speeds, m/s.
    v1, v2 : array_like
        Pursuer speed (m/s) and reduced-space heading (rad).
    """
    fx, fy = reduced_dynamics(game, x, y, u1, u2, v1, v2)
    return as_real_array("lam_x", lam_x) * fx + as_real_array("lam_y", lam_y) * fy + 1.0


def switching_functions(
    game: Game, x: ArrayLike, y: ArrayLike, lam_x: ArrayLike, lam_y: ArrayLike
) -> tuple[np.ndarray, np.ndarray]:
    """The switching functions (S1, S2) = 2 (∂H/∂u1, ∂H/∂u2), in s/m; eq. (12).

    ``S1 = (-y λ_x + x λ_y)/b - λ_y`` and ``S2 = (y λ_x - x λ_y)/b - λ_y``;
    the evader's optimal wheel speeds are u_i* = -sgn(S_i) V_r^max.
    """
    x = as_real_array("x", x)
    y = as_real_array("y", y)
    lx = as_real_array("lam_x", lam_x)
    ly = as_real_array("lam_y", lam_y)
    cross = (x * ly - y * lx) / game.half_axle
    return cross - ly, -cross - ly


def optimal_evader_controls(
    game: Game, x: ArrayLike, y: ArrayLike, lam_x: ArrayLike, lam_y: ArrayLike
) -> tuple[np.ndarray, np.ndarray]:
    """u* = argmin_u H: u_i* = -sgn(S_i) V_r^max, eq. (12), in m/s.

    Where a switching function is exactly 0, H does not depend on that wheel and
    any speed is optimal; this function then returns 0 for it (sgn(0) = 0).
    """
    s1, s2 = switching_functions(game, x, y, lam_x, lam_y)
    vr = game.evader_speed
    return -np.sign(s1) * vr, -np.sign(s2) * vr


def optimal_pursuer_controls(
    game: Game, lam_x: ArrayLike, lam_y: ArrayLike
) -> tuple[np.ndarray, np.ndarray]:
    """v* = argmax_v H: v1* = V_d^max and v2* = atan2(λ_x, λ_y), eq. (13).

    Returns v1 in m/s and v2 in rad, in [0, 2π): the pursuer moves along the
    costate λ, i.e. up the gradient of the value.
    """
    lx = as_real_array("lam_x", lam_x)
    ly = as_real_array("lam_y", lam_y)
    v2 = wrap_angle(np.arctan2(lx, ly))
    return np.full_like(v2, game.pursuer_speed), v2


def minmax_hamiltonian(
    game: Game, x: ArrayLike, y: ArrayLike, lam_x: ArrayLike, lam_y: ArrayLike
) -> np.ndarray:
    """min_u max_v H(x_R, λ, u, v), exactly (eq. 11 asks that it be 0).

    H is affine in each wheel speed and in the pursuer's velocity vector, so
    ``min max H = 1 - V_r^max (|S1| + |S2|)/2 + V_d^max |λ|``.
    """
    s1, s2 = switching_functions(game, x, y, lam_x, lam_y)
    lx = as_real_array("lam_x", lam_x)
    ly = as_real_array("lam_y", lam_y)
    evader = game.evader_speed * (np.abs(s1) + np.abs(s2)) / 2.0
    return 1.0 - evader + game.pursuer_speed * np.hypot(lx, ly)


def costate_retro_rate(
    game: Game, lam_x: ArrayLike, lam_y: ArrayLike, u1: ArrayLike, u2: ArrayLike
) -> tuple[np.ndarray, np.ndarray]:
    """Retro-time costate rates λ̊ = ∂H/∂x_R, eqs. (14)-(16), in s/m per s.

    ``λ̊_x = -ω λ_y`` and ``λ̊_y = ω λ_x`` with ω = (u2-u1)/(2b).
    """
    w = angular_speed(game, u1, u2)
    lx = as_real_array("lam_x", lam_x)
    ly = as_real_array("lam_y", lam_y)
    return -w * ly, w * lx
