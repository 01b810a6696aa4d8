"""The value (time to escape) and the optimal play from every reduced state.

This inverts the retro-time construction of :mod:`ddr_escape.solution.construction`. By
the game's two mirror symmetries, V(x, y) = V(|x|, |y|), so every state is
folded into the quadrant x >= 0, y >= 0, whose optimal trajectories end at
s in (0, arccos ρ_v) with the evader driving backward.

* **Primary region.** The state lies on the primary line of eq. (18) for the
  positive root τ of (V_r² - V_d²) τ² + 2 (y V_r - r_d V_d) τ + (x² + y² - r_d²) = 0,
  with sin s = x / (r_d + τ V_d); it is primary when τ <= τ_s(s) (eq. 20).
* **Rotation region.** The state lies on the rotation trajectory of the
  terminal angle s that solves G(s) = 0 (:mod:`ddr_escape.solution.rotation`);
  then V = τ_s(s) + T with T the remaining rotation time.

No grid or interpolation is involved: the result is exact to rounding.
"""

from __future__ import annotations

import enum
import os
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..model.frames import wrap_angle
from ..model.parameters import GameParameters as Game
from ..model.parameters import unit_game
from ..model.policy import CIRCLE_ULPS, EPS, NEAR_CIRCLE, ROTATION_SNAP, TRANSITION_TOL
from ..model.validation import as_real_array, broadcast
from .compensated import circle_gap, product_difference
from .rotation import rotation_range, solve_rotation

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

__all__ = [
    "Region",
    "Solution",
    "region",
    "rotation_range",
    "unit_game",
    "solve",
    "value",
    "value_and_gradient",
]


class Region(enum.IntEnum):
    """Labels of :func:`region`: where a reduced state lies in the solution."""

    INVALID = -1
    """A non-finite input."""
    ESCAPED = 0
    """Outside the disk, or on the usable part: the game is over (V = 0)."""
    PRIMARY = 1
    """Blue in the paper: both players translate at full speed until the end."""
    ROTATION = 2
    """Golden: the evader first rotates in place, then translates."""
    TRANSITION = 3
    """On the transition surface (red): the evader switches from rotation to translation."""
    DISPERSAL = 4
    """On the x-axis (green): two optimal plays of equal time."""


@dataclass(frozen=True)
class Solution:
    """Optimal play from reduced states (all arrays of the broadcast input shape).

    Attributes
    ----------
    value : ndarray
        V, the time to escape under optimal play, s.
    region : ndarray of int8
        :class:`Region` codes.
    terminal_angle : ndarray
        s, rad in [0, 2π): where the optimal play meets the usable part. NaN
        where the game is over or the input is not finite.
    rotation_time : ndarray
        Remaining time of the rotation in place, s (0 in the primary region).
    translation_time : ndarray
        Remaining time of the final full-speed translation, s.
    costate_angle : ndarray
        φ, rad: the gradient of V is -μ (sin φ, cos φ).
    gradient_x, gradient_y : ndarray
        ∂V/∂x and ∂V/∂y, s/m: the costate of eqs. (14)-(16), scaled so that H = 0.
    rotation_rate : ndarray
        The evader's turn rate during the rotation, rad/s (±V_r/b, or 0).
    """

    value: np.ndarray
    region: np.ndarray
    terminal_angle: np.ndarray
    rotation_time: np.ndarray
    translation_time: np.ndarray
    costate_angle: np.ndarray
    gradient_x: np.ndarray
    gradient_y: np.ndarray
    rotation_rate: np.ndarray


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


def _solve_folded(game: Game, X: np.ndarray, Y: np.ndarray, full: bool = True):
    """Solve 1-D arrays of folded states X, Y >= 0 inside the disk (or on its circle).

    With ``full=False`` only the value is computed (the hot path of :func:`value`).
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
    """:func:`_solve_folded` for a game with V_r = b = 1."""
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
    with np.errstate(divide="ignore"):
        mu = 1.0 / (vr * np.cos(s) - vd)
    return value, s, rot_t, trans_t, phi, mu, primary, transition


def solve(game: Game, x: ArrayLike, y: ArrayLike, *, dispersal: str = "upper") -> Solution:
    """Optimal play from reduced states (x, y): value, region, phases, gradient.

    Parameters
    ----------
    game : Game
    x, y : array_like
        Reduced state, m (the pursuer in the evader's body frame); broadcast.
    dispersal : {"upper", "lower"}
        On the dispersal surface (y = 0) two plays are optimal: toward the usable
        arc at y > 0 (``"upper"``, the default) or at y < 0 (``"lower"``). The
        choice sets ``terminal_angle``, ``costate_angle``, the gradient and the
        rotation direction there; the value is the same. Likewise x = 0 counts as
        x > 0.

    Returns
    -------
    Solution
        Non-finite inputs give NaN (and region INVALID).

    Raises
    ------
    ValueError
        If x or y is not real-valued or they do not broadcast, or ``dispersal``
        is unknown.
    """
    if dispersal not in ("upper", "lower"):
        raise ValueError(f"dispersal must be 'upper' or 'lower', got {dispersal!r}")
    x, y = broadcast(x=as_real_array("x", x), y=as_real_array("y", y))
    shape = x.shape
    x = x.ravel()
    y = y.ravel()
    n = x.size
    rd = game.detection_radius
    finite = np.isfinite(x) & np.isfinite(y)
    X = np.abs(x)
    Y = np.abs(y)
    with np.errstate(invalid="ignore", over="ignore"):  # huge states are outside
        radius = np.hypot(X, Y)
        inside = finite & (radius < rd)
        # within 4 ulp of the circle counts as on it (rounding of r_d (sin s, cos s))
        on_circle = finite & ~inside & (radius <= rd * (1 + CIRCLE_ULPS * EPS))
    # Points on the circle are solved like inside ones: 0 on the usable part,
    # the limit from inside elsewhere.
    todo = inside | on_circle
    X[todo], Y[todo] = _onto_circle(X[todo], Y[todo], radius[todo], rd)
    value = np.where(finite, 0.0, np.nan)
    s = np.full(n, np.nan)
    rot_t = np.where(finite, 0.0, np.nan)
    trans_t = rot_t.copy()
    phi = np.full(n, np.nan)
    mu = np.full(n, np.nan)
    reg = np.where(finite, Region.ESCAPED, Region.INVALID).astype(np.int8)
    idx = np.nonzero(todo)[0]
    if idx.size:
        v, sf, rt, tt, ph, m, prim, trans = _solve_folded(game, X[idx], Y[idx])
        escaped = v <= 0
        value[idx] = v
        rot_t[idx] = rt
        trans_t[idx] = tt
        sx = np.where(x[idx] < 0, -1.0, 1.0)
        if dispersal == "upper":
            sy = np.where(y[idx] < 0, -1.0, 1.0)
        else:
            sy = np.where(y[idx] > 0, 1.0, -1.0)
        s_un = wrap_angle(np.arctan2(sx * np.sin(sf), sy * np.cos(sf)))
        phi_un = np.arctan2(sx * np.sin(ph), sy * np.cos(ph))
        s[idx] = np.where(escaped, np.nan, s_un)
        phi[idx] = np.where(escaped, np.nan, phi_un)
        mu[idx] = np.where(escaped, np.nan, m)
        lab = np.where(prim, Region.PRIMARY, Region.ROTATION)
        lab = np.where(trans, Region.TRANSITION, lab)
        lab = np.where(y[idx] == 0, Region.DISPERSAL, lab)
        lab = np.where(escaped, Region.ESCAPED, lab)
        reg[idx] = lab
    # Rotation direction (eqs. 21-24): -V_r/b sgn(sin 2s) for a rotation to come.
    with np.errstate(invalid="ignore"):
        w = np.where(rot_t > 0, -game.turn_rate * np.sign(np.sin(2 * s)), 0.0)
    w = np.where(finite, np.nan_to_num(w), np.nan)
    gx = -mu * np.sin(phi)
    gy = -mu * np.cos(phi)
    # Where the game is over the gradient is not defined; report 0 outside, NaN for bad input.
    gx = np.where(finite & np.isnan(gx), 0.0, gx)
    gy = np.where(finite & np.isnan(gy), 0.0, gy)

    def shaped(a):
        return a.reshape(shape)

    return Solution(
        value=shaped(value),
        region=shaped(reg),
        terminal_angle=shaped(s),
        rotation_time=shaped(rot_t),
        translation_time=shaped(trans_t),
        costate_angle=shaped(phi),
        gradient_x=shaped(gx),
        gradient_y=shaped(gy),
        rotation_rate=shaped(w),
    )


def value(game: Game, x: ArrayLike, y: ArrayLike) -> np.ndarray:
    """Time to escape under optimal play from reduced states (x, y), in s.

    Exact (absolute error about 1e-15 s times the scale of the game): closed form
    in the primary region, a bracketed 1-D solve in the rotation region; see the
    module docstring. 0 outside the disk x² + y² > r_d² and on the usable part of
    the circle; on the rest of the circle, the limit from inside.

    Parameters
    ----------
    game : Game
    x, y : array_like
        Reduced state, m; they broadcast. Non-finite entries give NaN.

    Returns
    -------
    ndarray
        V(x, y), s, with the broadcast shape.

    Raises
    ------
    ValueError
        If x or y is not real-valued or the shapes do not broadcast.
    """
    x, y = broadcast(x=as_real_array("x", x), y=as_real_array("y", y))
    shape = x.shape
    xf, yf = x.ravel(), y.ravel()
    out = np.empty(xf.size)
    starts = range(0, xf.size, _CHUNK)
    if xf.size <= _CHUNK or _WORKERS == 1:
        for i in starts:
            _value_chunk(game, xf[i : i + _CHUNK], yf[i : i + _CHUNK], out[i : i + _CHUNK])
    else:
        # numpy releases the GIL inside ufuncs: chunks run in parallel, and the
        # temporaries stay small (bounded memory whatever the input size)
        with ThreadPoolExecutor(max_workers=_WORKERS) as pool:
            list(pool.map(
                lambda i: _value_chunk(
                    game, xf[i : i + _CHUNK], yf[i : i + _CHUNK], out[i : i + _CHUNK]
                ),
                starts,
            ))
    return out.reshape(shape)


_CHUNK = 1 << 16
_WORKERS = max(1, min(os.cpu_count() or 1, 8))


def _value_chunk(game: Game, x: np.ndarray, y: np.ndarray, out: np.ndarray) -> None:
    """The value of one flat chunk of states, written into ``out``."""
    X = np.abs(x)
    Y = np.abs(y)
    rd = game.detection_radius
    with np.errstate(invalid="ignore", over="ignore"):  # huge states are outside
        radius = np.hypot(X, Y)
        todo = radius <= rd * (1 + CIRCLE_ULPS * EPS)
    out[:] = np.where(np.isfinite(X) & np.isfinite(Y), 0.0, np.nan)
    idx = np.nonzero(todo)[0]
    if idx.size:
        Xi, Yi = _onto_circle(X[idx], Y[idx], radius[idx], rd)
        out[idx] = _solve_folded(game, Xi, Yi, full=False)


def _onto_circle(X, Y, radius, rd):
    """Points within 4 ulp outside the circle moved onto it (rounding of r_d (sin s, cos s))."""
    out = np.nonzero(radius > rd)[0]
    if out.size:
        X, Y = X.copy(), Y.copy()
        scale = rd / radius[out]
        xo, yo = X[out] * scale, Y[out] * scale
        X[out] = np.where(np.hypot(xo, yo) > rd, np.nextafter(xo, 0), xo)
        Y[out] = yo
    return X, Y


def value_and_gradient(
    game: Game, x: ArrayLike, y: ArrayLike, *, dispersal: str = "upper"
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """V and its gradient (∂V/∂x, ∂V/∂y), in s and s/m.

    The gradient is the costate λ of the construction scaled so that
    min_u max_v H = 0 (eqs. 11, 14-16). On the dispersal surface and the y-axis,
    where V has a kink, it is the one-sided gradient chosen by ``dispersal``
    (see :func:`solve`). Outside the disk it is 0.
    """
    sol = solve(game, x, y, dispersal=dispersal)
    return sol.value, sol.gradient_x, sol.gradient_y


def region(game: Game, x: ArrayLike, y: ArrayLike) -> np.ndarray:
    """:class:`Region` codes (int8) of reduced states (x, y) in m."""
    return solve(game, x, y).region
