"""Optimal feedback strategies: both players' controls as functions of the state.

The controls come from the structure of the solution (:mod:`ddr_escape.solution._value`):

* primary region: u1 = u2 = -sgn(cos s) V_r^max (full-speed translation toward
  the usable arc at s);
* rotation region: u2 = -u1 = ω b with ω = ±V_r^max/b (rotation in place);
* the pursuer: v1 = V_d^max along the value's gradient, v2 = φ + π (eq. 13).

On the dispersal surface (y = 0) both plays are optimal; ``dispersal`` chooses
(see :func:`ddr_escape.solution.solve`). On the transition surface the evader
translates (the rotation is over). Outside the disk, where the game is over,
the evader drives straight away from the centre and the pursuer heads at it.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from ..model._frames import realistic_to_reduced, wrap_angle
from ..model._validation import as_real_array, as_real_float, broadcast
from . import _scalar as _scalar
from ._value import Region, Solution, run_chunks, solve

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

    from ..model._parameters import GameParameters as Game

__all__ = [
    "evader_control",
    "feedback",
    "pursuer_control",
    "realistic_feedback",
    "solution_controls",
]


_F64 = np.float64


def _is_plain_number(value: object) -> bool:
    """A Python or numpy real scalar (not bool): eligible for the scalar fast path."""
    return isinstance(value, float | int | np.floating | np.integer) and not isinstance(value, bool)


def feedback(
    game: Game, x: ArrayLike, y: ArrayLike, *, dispersal: str = "upper"
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Both players' optimal controls (u1, u2, v1, v2) at reduced states (x, y).

    Parameters
    ----------
    game : Game
    x, y : array_like
        Reduced state, m.
    dispersal : {"upper", "lower"}
        The choice on the dispersal surface (y = 0), see :func:`ddr_escape.solution.solve`.

    Returns
    -------
    u1, u2 : ndarray
        Left and right wheel speeds, m/s.
    v1, v2 : ndarray
        Pursuer speed (m/s) and reduced-space heading (rad in [0, 2π)), eq. (13).
    """
    if (type(x) is float and type(y) is float) or (_is_plain_number(x)
                                                    and _is_plain_number(y)):
        if dispersal != "upper" and dispersal != "lower":
            raise ValueError(f"dispersal must be 'upper' or 'lower', got {dispersal!r}")
        # one state, as a control loop asks: the scalar fast path (same algorithm)
        xf, yf = as_real_float("x", x), as_real_float("y", y)
        _, _, u1, u2, v1, v2, _, _ = _scalar.play_full(game, xf, yf, dispersal)
        return _F64(u1), _F64(u2), _F64(v1), _F64(v2)
    if dispersal not in ("upper", "lower"):
        raise ValueError(f"dispersal must be 'upper' or 'lower', got {dispersal!r}")
    x, y = broadcast(x=as_real_array("x", x), y=as_real_array("y", y))
    xf, yf = x.ravel(), y.ravel()
    outs = [np.empty(xf.size) for _ in range(4)]

    def work(i: int, j: int) -> None:  # chunk by chunk: memory bounded as for the value
        sol = solve(game, xf[i:j], yf[i:j], dispersal=dispersal)
        for out, control in zip(outs, solution_controls(game, sol, xf[i:j], yf[i:j]), strict=True):
            out[i:j] = control

    run_chunks(xf.size, work)
    return tuple(out.reshape(x.shape) for out in outs)  # type: ignore[return-value]


def solution_controls(
    game: Game, sol: Solution, x: ArrayLike, y: ArrayLike
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Both players' controls (u1, u2, v1, v2) read off a solved :class:`Solution`.

    ``sol`` must be ``solve(game, x, y)``; see :func:`feedback` for the units.
    """
    x, y = np.broadcast_arrays(as_real_array("x", x), as_real_array("y", y))
    vr, b = game.evader_speed, game.half_axle
    over = sol.region == Region.ESCAPED
    rotating = sol.rotation_time > 0
    with np.errstate(invalid="ignore"):
        u_t = -np.sign(np.cos(sol.terminal_angle)) * vr
        # outside the disk: drive away from the centre along the robot's axis
        u_t = np.where(over, np.where(y > 0, -vr, vr), u_t)
        u1 = np.where(rotating, -sol.rotation_rate * b, u_t)
        u2 = np.where(rotating, sol.rotation_rate * b, u_t)
        v2 = np.where(over, np.arctan2(-x, -y), sol.costate_angle + np.pi)
    v2 = wrap_angle(v2)
    v1 = np.where(np.isnan(v2), np.nan, game.pursuer_speed)
    return u1, u2, v1, v2


def evader_control(
    game: Game, x: ArrayLike, y: ArrayLike, *, dispersal: str = "upper"
) -> tuple[np.ndarray, np.ndarray]:
    """The evader's optimal wheel speeds (u1, u2), m/s, at reduced states (x, y) in m."""
    u1, u2, _, _ = feedback(game, x, y, dispersal=dispersal)
    return u1, u2


def pursuer_control(
    game: Game, x: ArrayLike, y: ArrayLike, *, dispersal: str = "upper"
) -> tuple[np.ndarray, np.ndarray]:
    """The pursuer's optimal (v1, v2) in the paper's reduced-space convention.

    v1 is the speed (m/s, = V_d^max) and v2 = θ_e - ψ_p (rad in [0, 2π)) the
    heading in the evader's frame, measured clockwise from the robot's heading.
    """
    _, _, v1, v2 = feedback(game, x, y, dispersal=dispersal)
    return v1, v2


def realistic_feedback(
    game: Game,
    xp: ArrayLike,
    yp: ArrayLike,
    xe: ArrayLike,
    ye: ArrayLike,
    theta_e: ArrayLike,
    *,
    dispersal: str = "upper",
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Optimal controls from world poses: what a robot's control loop calls.

    Parameters
    ----------
    game : Game
    xp, yp : array_like
        Detection region's centre (the pursuer) in the world, m.
    xe, ye, theta_e : array_like
        The robot's position (m) and heading (rad, counter-clockwise from world x).
    dispersal : {"upper", "lower"}
        Choice on the dispersal surface, see :func:`ddr_escape.solution.solve`.

    Returns
    -------
    u1, u2 : ndarray
        Left and right wheel speeds, m/s.
    pursuer_speed : ndarray
        v_p = V_d^max, m/s.
    pursuer_heading : ndarray
        ψ_p = θ_e - v2, rad in [0, 2π), counter-clockwise from world x (eq. 2).
    """
    args = (xp, yp, xe, ye, theta_e)
    if all(_is_plain_number(a) for a in args):
        names = ("xp", "yp", "xe", "ye", "theta_e")
        xp, yp, xe, ye, theta_e = (as_real_float(n, a) for n, a in zip(names, args, strict=True))
        if not math.isfinite(theta_e):
            return (np.float64(math.nan),) * 4  # as the array form: NaN in, NaN out
        sn, cs = math.sin(theta_e), math.cos(theta_e)
        with np.errstate(over="ignore", invalid="ignore"):  # huge poses: NaN, as arrays give
            dx, dy = np.float64(xp) - xe, np.float64(yp) - ye
            x, y = dx * sn - dy * cs, dx * cs + dy * sn
        u1, u2, v1, v2 = feedback(game, x, y, dispersal=dispersal)
        return u1, u2, v1, np.float64(_scalar.wrap(theta_e - v2))
    x, y = realistic_to_reduced(xp, yp, xe, ye, theta_e)
    u1, u2, v1, v2 = feedback(game, x, y, dispersal=dispersal)
    th = np.broadcast_to(as_real_array("theta_e", theta_e), v2.shape)
    return u1, u2, v1, wrap_angle(th - v2)
