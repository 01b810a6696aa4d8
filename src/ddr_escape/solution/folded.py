"""The value of folded states: the closed form and the rotation solve both value paths share.

By the game's two mirror symmetries V(x, y) = V(|x|, |y|), so every state is folded
into the quadrant x >= 0, y >= 0, whose optimal trajectories end at s in
(0, arccos ρ_v) with the evader driving backward. :func:`solve_folded` solves 1-D
arrays of folded states inside the disk in the units of
:func:`~ddr_escape.model.parameters.unit_game`: the primary region in closed form
(eq. 18's quadratic), the rotation region by :mod:`.rotation`.
"""

from __future__ import annotations

import numpy as np

from ..model.parameters import GameParameters as Game
from ..model.parameters import unit_game
from ..model.policy import EPS, NEAR_CIRCLE, ROTATION_SNAP, TRANSITION_TOL
from .compensated import circle_gap, product_difference
from .rotation import rotation_range, solve_rotation

__all__ = ["onto_circle", "solve_folded"]


def _rotation_value(game: Game, r: np.ndarray, X: np.ndarray, Y: np.ndarray):
    """Value, rotation time, switch time and terminal angle of folded rotation-region states."""
    b, k = game.half_axle, game.turn_rate
    s_c, s_d = rotation_range(game)
    beta = np.arctan2(X, Y)
    # the residual needs b cos s <= r
    hi = np.full(r.size, s_d)
    lo = np.minimum(np.maximum(s_c, np.arccos(np.minimum(r / b, 1.0))), hi)
    s = solve_rotation(game, lo, hi, r, beta)
    cs, sn = np.cos(s), np.sin(s)
    T = np.maximum((beta - np.arcsin(np.minimum(b * cs / r, 1.0)) - s) / k, 0.0)
    tau_s = b * cs / (game.evader_speed * sn)
    # a rotation shorter than the state's rounding: the state is on the transition surface
    T = np.where(T <= ROTATION_SNAP * EPS * (1.0 + r / b), 0.0, T)
    return tau_s + T, T, tau_s, s


def solve_folded(game: Game, X: np.ndarray, Y: np.ndarray, full: bool = True):
    """Solve 1-D arrays of folded states X, Y >= 0 inside the disk (or on its circle).

    With ``full=False`` only the value is computed (the hot path of
    :func:`~ddr_escape.solution.value.value`).
    The work is done in the units of :func:`unit_game`.
    """
    b, time_unit = game.half_axle, game.half_axle / game.evader_speed
    out = _solve_folded_unit(unit_game(game), X / b, Y / b, full)
    if not full:
        return out * time_unit
    value, s, rot_t, trans_t, phi, mu, primary, transition = out
    return (
        value * time_unit, s, rot_t * time_unit, trans_t * time_unit, phi,
        mu / game.evader_speed, primary, transition,
    )


def _solve_folded_unit(game: Game, X: np.ndarray, Y: np.ndarray, full: bool):
    """:func:`solve_folded` for a game with V_r = b = 1."""
    vr, vd, b, rd = game.evader_speed, game.pursuer_speed, game.half_axle, game.detection_radius
    n = X.size
    r = np.hypot(X, Y)
    # ---- primary candidate: the positive root of the quadratic in τ.
    A = (vr - vd) * (vr + vd)
    half_b = Y * vr - rd * vd
    # <= 0, without cancellation; clipped, for states put on the circle up to rounding
    c = np.minimum((r - rd) * (r + rd), 0.0)
    near = np.nonzero(r > NEAR_CIRCLE * rd)[0]
    if near.size:
        # next to the circle both cancel: compensated arithmetic (V_r = 1 here)
        c[near] = np.minimum(circle_gap(X[near], Y[near], rd), 0.0)
        half_b[near] = product_difference(Y[near], rd, vd)
    disc = np.sqrt(np.maximum(half_b * half_b - A * c, 0.0))
    with np.errstate(divide="ignore", invalid="ignore"):
        tau_p = np.where(half_b > 0, -c / (half_b + disc), (disc - half_b) / A)
    # On the circle at the boundary of the usable part both c and half_b vanish.
    tau_p = np.where((c == 0) & (half_b >= 0), 0.0, tau_p)
    reach = rd + tau_p * vd
    sin_p = X / reach
    cos_p = (Y + tau_p * vr) / reach
    # primary iff s in the usable part and τ <= τ_s  <=>  τ V_r sin s <= b cos s
    slack = b * cos_p - tau_p * vr * sin_p
    # states within rounding of the transition surface count as on it (both sides agree)
    tol = TRANSITION_TOL * (b + rd)
    primary = ((cos_p > game.rho_v) & (slack >= -tol)) | (tau_p == 0)
    if not full:
        value = tau_p
        todo = np.nonzero(~primary)[0]
        if todo.size:
            value[todo] = _rotation_value(game, r[todo], X[todo], Y[todo])[0]
        return value
    s = np.arctan2(sin_p, cos_p)
    rot_t = np.zeros(n)
    trans_t = tau_p.copy()
    phi = s.copy()
    transition = primary & (np.abs(slack) <= tol) & (tau_p > 0)
    # ---- rotation region: solve G(s) = 0 on the rotation range.
    todo = np.nonzero(~primary)[0]
    if todo.size:
        T, tau_s, sr = _rotation_value(game, r[todo], X[todo], Y[todo])[1:]
        transition[todo] = T == 0
        s[todo] = sr
        rot_t[todo] = T
        trans_t[todo] = tau_s
        phi[todo] = sr + game.turn_rate * T
    value = trans_t + rot_t
    # μ = 1/(V_r cos s − V_d), eq. (15) scaled; in the primary region from cos_p itself,
    # which is > ρ_v there, while cos(atan2(sin_p, cos_p)) may round onto ρ_v at the BUP
    cos_s = np.where(primary, cos_p, np.cos(s))
    with np.errstate(divide="ignore"):
        mu = 1.0 / (vr * cos_s - vd)
    return value, s, rot_t, trans_t, phi, mu, primary, transition


def onto_circle(X, Y, radius, rd):
    """Points within 4 ulp outside the circle moved onto it (rounding of r_d (sin s, cos s))."""
    out = np.nonzero(radius > rd)[0]
    if out.size:
        X, Y = X.copy(), Y.copy()
        scale = rd / radius[out]
        xo, yo = X[out] * scale, Y[out] * scale
        X[out] = np.where(np.hypot(xo, yo) > rd, np.nextafter(xo, 0), xo)
        Y[out] = yo
    return X, Y
