"""Numerical retro-time integration of the characteristic system (independent of the closed forms).

Integrates the retro-time state equations (eq. 17) together with the costate
equations (eq. 16) with ``scipy.integrate.solve_ivp``. The controls are never
taken from the closed forms: the evader's are bang-bang, u_i = -sgn(S_i) V_r^max,
from the switching functions of :mod:`ddr_escape.model._hamiltonian`, and the pursuer's
follow the costate (eq. 13). Each switch is located as an event where a switching
function crosses zero, and integration restarts with that wheel reversed. This is
the reference against which the tests check eqs. (18)-(24).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..model._hamiltonian import switching_functions

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

    from ..model._parameters import GameParameters as Game

__all__ = ["Characteristic", "integrate_characteristic"]


@dataclass(frozen=True)
class Characteristic:
    """A numerically integrated characteristic.

    Attributes
    ----------
    tau : ndarray
        Retro times, s.
    x, y : ndarray
        Reduced state, m.
    lam_x, lam_y : ndarray
        Costate, in the paper's normalisation λ(0) = -(sin s, cos s).
    switches : list of (float, int)
        Retro time and wheel (1 or 2) of each control switch.
    """

    tau: np.ndarray
    x: np.ndarray
    y: np.ndarray
    lam_x: np.ndarray
    lam_y: np.ndarray
    switches: list


def integrate_characteristic(
    game: Game,
    s: float,
    tau: ArrayLike,
    *,
    initial_controls: tuple[float, float] | None = None,
    rtol: float = 1e-12,
    atol: float = 1e-13,
) -> Characteristic:
    """Integrate the characteristic that ends at terminal angle s, in retro time.

    Parameters
    ----------
    game : Game
    s : float
        Terminal angle, rad: the start is r_d (sin s, cos s), λ = -(sin s, cos s).
    tau : array_like
        Increasing retro times (s) at which to report the solution; tau[0] >= 0.
    initial_controls : (u1, u2), optional
        Wheel speeds at τ = 0 where a switching function vanishes there
        (the boundary of the usable part for ρ_v = 0); default from the switching
        functions.
    rtol, atol : float
        ``solve_ivp`` tolerances (DOP853).
    """
    tau = np.asarray(tau, dtype=float)
    vr, vd, b = game.evader_speed, game.pursuer_speed, game.half_axle
    rd = game.detection_radius
    z = np.array([rd * np.sin(s), rd * np.cos(s), -np.sin(s), -np.cos(s)])
    s1, s2 = switching_functions(game, *z)
    u = np.array([-np.sign(s1) * vr, -np.sign(s2) * vr], dtype=float)
    if initial_controls is not None:
        u = np.array(initial_controls, dtype=float)
    if np.any(u == 0):
        raise ValueError("a switching function vanishes at tau = 0: pass initial_controls")

    from scipy.integrate import solve_ivp  # deferred: scipy.integrate is heavy to import

    def rhs(_t, zz, u1, u2):
        x, y, lx, ly = zz
        w = (u2 - u1) / (2 * b)
        v = (u1 + u2) / 2
        g = np.hypot(lx, ly)
        return [-w * y - vd * lx / g, w * x + v - vd * ly / g, -w * ly, w * lx]

    def event(i):
        def ev(_t, zz, u1, u2):
            s_i = switching_functions(game, *zz)[i]
            return -s_i * (u1, u2)[i] / vr  # > 0 while the control agrees with its sign

        ev.terminal = True
        ev.direction = -1
        return ev

    t0 = 0.0
    t_end = float(tau[-1])
    out = np.empty((tau.size, 4))
    switches = []
    while True:
        sol = solve_ivp(
            rhs, (t0, t_end), z, args=tuple(u), events=[event(0), event(1)],
            rtol=rtol, atol=atol, method="DOP853", dense_output=True,
        )
        t1 = sol.t[-1]
        sel = (tau >= t0) & (tau <= t1)
        if np.any(sel):
            out[sel] = sol.sol(tau[sel]).T
        if sol.status != 1 or t1 >= t_end:
            break
        wheel = 0 if sol.t_events[0].size else 1
        switches.append((float(t1), wheel + 1))
        u = u.copy()
        u[wheel] = -u[wheel]
        t0, z = t1, sol.y[:, -1]
        if len(switches) > 50:
            raise RuntimeError("more than 50 switches: the controls chatter")
    return Characteristic(tau, out[:, 0], out[:, 1], out[:, 2], out[:, 3], switches)
