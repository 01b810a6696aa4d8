"""Realistic and reduced space: the coordinate transformation of eq. (2).

The *realistic space* is the world frame: the pursuer (the detection region's
centre) at (x_p, y_p), the evader (the robot) at (x_e, y_e) with heading θ_e,
angles counter-clockwise from the world x-axis. The *reduced space* is the robot's
body frame: the evader at the origin heading +y, the pursuer at (x, y), angles
measured clockwise from +y. The reduced x-axis points to the robot's right.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from ._constants import TWO_PI
from ._validation import as_real_array, broadcast_real

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

__all__ = [
    "reduced_one",
    "reduced_rows",
    "wrap_angle",
    "pursuer_heading_from_reduced",
    "realistic_to_reduced",
    "reduced_heading_from_realistic",
    "reduced_to_realistic",
    "world_of_reduced",
]



def wrap_angle(angle: ArrayLike) -> np.ndarray:
    """Angles (rad) reduced to [0, 2π).

    Unlike a bare ``np.mod(angle, 2π)``, a tiny negative angle gives 0, not 2π.
    """
    wrapped = np.mod(as_real_array("angle", angle), TWO_PI)
    return np.where(wrapped >= TWO_PI, 0.0, wrapped)


def realistic_to_reduced(
    xp: ArrayLike, yp: ArrayLike, xe: ArrayLike, ye: ArrayLike, theta_e: ArrayLike
) -> tuple[np.ndarray, np.ndarray]:
    """Reduced state (x, y) of realistic states, eq. (2).

    Parameters
    ----------
    xp, yp : array_like
        Pursuer (region centre) position (x_p, y_p) in the world, m.
    xe, ye : array_like
        Evader position (x_e, y_e) in the world, m.
    theta_e : array_like
        Evader heading θ_e, rad, counter-clockwise from the world x-axis.

    Returns
    -------
    x, y : ndarray
        The pursuer's position in the evader's body frame, m (broadcast shape).
        ``x = (x_p-x_e) sin θ_e - (y_p-y_e) cos θ_e``,
        ``y = (x_p-x_e) cos θ_e + (y_p-y_e) sin θ_e``.
    """
    xp, yp, xe, ye, th = broadcast_real(xp=xp, yp=yp, xe=xe, ye=ye, theta_e=theta_e)
    with np.errstate(over="ignore", invalid="ignore"):  # non-finite or huge input: inf/NaN out
        dx, dy = xp - xe, yp - ye
        s, c = np.sin(th), np.cos(th)
        return dx * s - dy * c, dx * c + dy * s


def reduced_one(state: tuple[float, ...] | np.ndarray) -> tuple[float, float]:
    """Eq. (2) for one realistic state ``(x_p, y_p, x_e, y_e, θ_e)``: (x, y) in m, ``math`` only.

    The scalar twin of :func:`realistic_to_reduced` (same operations), for one-play paths.
    """
    xp, yp, xe, ye, th = state
    dx, dy = xp - xe, yp - ye
    s, c = math.sin(th), math.cos(th)
    return dx * s - dy * c, dx * c + dy * s


def reduced_rows(states: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Eq. (2) for the rows of an array of realistic states (M, 5): (x, y), m, shape (M,)."""
    dx, dy = states[:, 0] - states[:, 2], states[:, 1] - states[:, 3]
    s, c = np.sin(states[:, 4]), np.cos(states[:, 4])
    return dx * s - dy * c, dx * c + dy * s


def world_of_reduced(
    x: float, y: float, xe: float, ye: float, theta_e: float
) -> tuple[float, float, float, float, float]:
    """The realistic state with the evader's pose (x_e, y_e, θ_e) and reduced state (x, y).

    The scalar inverse of :func:`reduced_one`: the pursuer at
    (x_e + x sin θ_e + y cos θ_e, y_e - x cos θ_e + y sin θ_e), m.
    """
    s, c = math.sin(theta_e), math.cos(theta_e)
    return xe + x * s + y * c, ye - x * c + y * s, xe, ye, theta_e


def reduced_to_realistic(
    x: ArrayLike, y: ArrayLike, xe: ArrayLike, ye: ArrayLike, theta_e: ArrayLike
) -> tuple[np.ndarray, np.ndarray]:
    """World position (x_p, y_p) of the pursuer, given the evader's pose and (x, y).

    The inverse of :func:`realistic_to_reduced` for a known evader pose.

    Parameters
    ----------
    x, y : array_like
        Reduced state, m.
    xe, ye : array_like
        Evader position in the world, m.
    theta_e : array_like
        Evader heading θ_e, rad, counter-clockwise from the world x-axis.

    Returns
    -------
    xp, yp : ndarray
        Pursuer position in the world, m.
    """
    x, y, xe, ye, th = broadcast_real(x=x, y=y, xe=xe, ye=ye, theta_e=theta_e)
    with np.errstate(over="ignore", invalid="ignore"):  # non-finite or huge input: inf/NaN out
        s, c = np.sin(th), np.cos(th)
        return xe + x * s + y * c, ye - x * c + y * s


def pursuer_heading_from_reduced(v2: ArrayLike, theta_e: ArrayLike) -> np.ndarray:
    """World heading ψ_p (rad, in [0, 2π)) of the pursuer from v2 = θ_e - ψ_p (eq. 2)."""
    v2 = as_real_array("v2", v2)
    th = as_real_array("theta_e", theta_e)
    return wrap_angle(th - v2)


def reduced_heading_from_realistic(psi_p: ArrayLike, theta_e: ArrayLike) -> np.ndarray:
    """Reduced-space pursuer heading v2 = θ_e - ψ_p (eq. 2), rad in [0, 2π)."""
    psi = as_real_array("psi_p", psi_p)
    th = as_real_array("theta_e", theta_e)
    return wrap_angle(th - psi)
