"""Continuous-time play of any strategies: an adaptive Runge-Kutta step in the reduced frame.

The play is integrated in the coordinates z = (x, y, θ_e, x_e, y_e): the reduced
state (x, y) of eq. (2), m, and the evader's pose (rad, m, m). With controls
(u1, u2, v_p, ψ_p), v = (u1 + u2)/2 and ω = (u2 - u1)/(2b) (eqs. 1-3):

    ẋ = ω y + v_p sin(θ_e - ψ_p),   ẏ = -ω x - v + v_p cos(θ_e - ψ_p),
    θ̇_e = ω,   ẋ_e = v cos θ_e,   ẏ_e = v sin θ_e.

The pursuer's world position is recovered from z
(:func:`ddr_escape.model._frames.world_of_reduced`) whenever a strategy asks for the
realistic state. In this frame a play in which the robot turns in place while the
region circles it is a fixed point, so steps are long where nothing changes.

**The step** is the Dormand-Prince 5(4) pair (coefficients from Dormand and Prince,
1980), with its error estimate and a per-play step size, on all the running plays at
once (:func:`rk_step`), taken as Lawson's integrating-factor ("generalized") Runge-Kutta
method (Lawson 1967) in the frame that turns with the robot. The continuous-time engine
(:mod:`._engine`) adds the events.

**Lawson's step.** Let ω0 = f0[2] be the robot's turn rate at the step's start (the θ_e
component of the first stage rate) and Q(φ) the rotation that solves ẋ = ω0 y,
ẏ = -ω0 x over φ = ω0 (t - t0): Q(φ)(x, y) = (x cos φ + y sin φ, y cos φ - x sin φ)
(:func:`._turning.turn`). With (x, y) = Q(φ) p,

    ṗ = Q(φ)^-1 [(ω - ω0)(y, -x) + v_p (sin(θ_e - ψ_p), cos(θ_e - ψ_p)) + (0, -v)],

and the same Dormand-Prince tableau runs on (p, θ_e, x_e, y_e): stage i's state is
(x, y)_i = Q(ω0 c_i h) p_i (the other components as they are), its rate is turned back,
k_i = Q(ω0 c_i h)^-1 (f_i - ω0 (y_i, -x_i)), and the step ends at Q(ω0 h) p_1. This is
the plain Dormand-Prince step on the ODE ṗ = g(t, p) above (its stages at the times t0 +
c_i h), a smooth field wherever f is, followed by the exact change of variables (x, y) =
Q p: so it is 5th order for any ω0, its estimate 4th order, as the plain step (Lawson's
methods keep the order of their tableau; Hochbruck and Ostermann, Acta Numerica 19,
2010, on Lawson methods). And it is *exact* on the rotation: where the controls do not
change in the step and ω = ω0, v = 0 and the pursuer is at rest, ṗ = 0 and the step is
the rotation itself, to rounding, however long (the robot's turn in place against a
pursuer at rest: one step of up to :data:`MAX_TURN`, instead of ω h ≈ 0.03 rad per step
at :data:`RTOL`; against a chasing pursuer ṗ is slow instead of 0). The error estimate
is the transformed one turned to the actual frame, Q(ω0 h) (p_1 - p̂_1); Q is an
isometry of (x, y), both scaled by r_d.

*Which frame.* The reduced frame is itself the best one where (x, y) turns with the robot
(a pursuer that circles the robot, as on the on-top circle: (x, y) at rest there, turning
at -ω0 in the other frame). So each step takes ω0 = f0[2] where (x, y) moves more slowly
in the turning frame at the step's start, |f_xy - ω0 (y, -x)| < |f_xy|, and ω0 = 0 (the
reduced frame) elsewhere (:func:`._turning.frame_rate`, the same rule in the three
loops); either choice is a 5th-order step. With ω0 = 0 (also: the wheels at equal speeds,
``straight``, a ``flee`` robot that runs straight) Q is the identity and the step is the
plain one, the same bits (the code takes the plain branch). The stage rates
:func:`rk_step` returns are the k_i of the step's frame (the stiffness test reads them:
in the turning frame the rotation's eigenvalues ±iω0 are taken out). The Radau steps
(:mod:`._radau`) have no turning frame (ω0 = 0 for them).

**Dense output.** Inside a step, the escape is looked for and located on Dormand and
Prince's continuous extension of the step (:func:`dense`, Shampine 1986): a quartic in
the fraction of the step, built from the step's own seven stage rates, so it costs no
evaluation of the strategies; its error is of the order of the step's controlled local
error. In Lawson's step the quartic is p's: (x, y)(θ) = Q(ω0 θ h) p(θ), the other
components the quartic's own (:func:`dense_poly` with the frame's rate; every user of
an extension gets ω0 with its coefficients). Since |Q p| = |p|, the escape test
|(x, y)| = r_d and Newton's method on it (:func:`._events.escape_in_step`) run on the
quartic p(θ) unchanged; only the state at the escape is turned. Samples of a play for
output use the cubic Hermite interpolant of the end points and their rates
(:func:`._turning.hermite`), in the step's frame (exact on a turn in place).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from ..model._frames import world_of_reduced
from ._turning import frame_rate_one, lawson_rate, lawson_start, turn, turned, unturn

if TYPE_CHECKING:
    from ..model._parameters import GameParameters as Game

__all__ = ["MAX_MOVE", "MAX_TURN", "RTOL", "C", "as_rows", "dense", "dense_coefficients",
           "dense_poly", "lawson_stage", "one_play",
           "dense_poly_rate", "dense_rate", "rate", "rate_one", "realistic_rows",
           "reduced_coordinates", "rk_step", "rk_step_one"]

RTOL = 1e-11
"""Tolerance of the step's local error, relative to r_d for lengths and to 1 rad for angles."""
MAX_TURN = 2.0
"""rad: the robot's turn in one step at most but sliding on y = 0 (``sim._flow.Flow._cap``):
Lawson's step is exact on a turn in place at any length; the cap keeps the other terms' variation
over a step, and the controls' move between stages the switch test reads, to a 2 rad turn's."""
MAX_MOVE = 0.1
"""Of r_d: the reduced state's move in one step at most, at its rate at the step's start in
the step's turning frame (the rotation at ω0, which Lawson's step integrates exactly and
which leaves |(x, y)| as it is, does not count; the plain rate for a Radau step)."""

# Dormand-Prince 5(4): nodes, stage weights, 5th-order weights (the last stage is the
# rate at the new point, "first same as last"), and the error weights (5th - 4th order).
C = np.array([0.0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1.0, 1.0])
_C = [float(c) for c in C]
_A = (
    (),
    (1 / 5,),
    (3 / 40, 9 / 40),
    (44 / 45, -56 / 15, 32 / 9),
    (19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729),
    (9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656),
    (35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84),
)
_E = np.array([71 / 57600, 0.0, -71 / 16695, 71 / 1920, -17253 / 339200, 22 / 525, -1 / 40])
# The continuous extension: z(t + θh) = z + h Σ_i k_i Σ_j P[i, j] θ^(j+1) (Shampine 1986);
# at θ = 1 the weights are the 5th-order ones.
_P = np.array([
    [1.0, -8048581381 / 2820520608, 8663915743 / 2820520608, -12715105075 / 11282082432],
    [0.0, 0.0, 0.0, 0.0],
    [0.0, 131558114200 / 32700410799, -68118460800 / 10900136933,
     87487479700 / 32700410799],
    [0.0, -1754552775 / 470086768, 14199869525 / 1410260304, -10690763975 / 1880347072],
    [0.0, 127303824393 / 49829197408, -318862633887 / 49829197408,
     701980252875 / 199316789632],
    [0.0, -282668133 / 205662961, 2019193451 / 616988883, -1453857185 / 822651844],
    [0.0, 40617522 / 29380423, -110615467 / 29380423, 69997945 / 29380423],
])
_NONZERO = [[(j, a) for j, a in enumerate(row) if a != 0.0] for row in _A]
_NONZERO_E = [(j, float(e)) for j, e in enumerate(_E) if e != 0.0]
# Y7 - Y6 = h Σ_j (a_7j - a_6j) k_j, j < 6 (the stiffness estimate's denominator)
_DSTIFF = np.array([a7 - (_A[5][j] if j < 5 else 0.0) for j, a7 in enumerate(_A[6])])
_DSTIFF_NZ = [(j, float(d)) for j, d in enumerate(_DSTIFF) if d != 0.0]


def realistic_rows(z: np.ndarray) -> np.ndarray:
    """Realistic states (M, 5) (x_p, y_p, x_e, y_e, θ_e) of reduced coordinates z (M, 5)."""
    x, y, th, xe, ye = z[:, 0], z[:, 1], z[:, 2], z[:, 3], z[:, 4]
    s, c = np.sin(th), np.cos(th)
    out = np.empty(z.shape)
    out[:, 0] = xe + x * s + y * c
    out[:, 1] = ye - x * c + y * s
    out[:, 2], out[:, 3], out[:, 4] = xe, ye, th
    return out


def realistic_one(z: np.ndarray) -> tuple[float, float, float, float, float]:
    """The realistic state of one row of reduced coordinates."""
    x, y, th, xe, ye = (float(v) for v in z)
    return world_of_reduced(x, y, xe, ye, th)


def reduced_coordinates(states: np.ndarray) -> np.ndarray:
    """Reduced coordinates z (M, 5) of realistic states (M, 5) (eq. 2)."""
    dx, dy = states[:, 0] - states[:, 2], states[:, 1] - states[:, 3]
    s, c = np.sin(states[:, 4]), np.cos(states[:, 4])
    z = np.empty(states.shape)
    z[:, 0], z[:, 1] = dx * s - dy * c, dx * c + dy * s
    z[:, 2], z[:, 3], z[:, 4] = states[:, 4], states[:, 2], states[:, 3]
    return z


def rate(game: Game, z: np.ndarray, controls: np.ndarray) -> np.ndarray:
    """dz/dt (M, 5) under controls (M, 4) = (u1, u2, v_p, ψ_p) (module docstring)."""
    u1, u2, vp, psi = controls[:, 0], controls[:, 1], controls[:, 2], controls[:, 3]
    v = 0.5 * (u1 + u2)
    w = (u2 - u1) / (2.0 * game.half_axle)
    v2 = z[:, 2] - psi
    out = np.empty(z.shape)
    out[:, 0] = w * z[:, 1] + vp * np.sin(v2)
    out[:, 1] = -w * z[:, 0] - v + vp * np.cos(v2)
    out[:, 2] = w
    out[:, 3] = v * np.cos(z[:, 2])
    out[:, 4] = v * np.sin(z[:, 2])
    return out


def rate_one(game: Game, z, c) -> list[float]:
    """:func:`rate` for one play: z and controls as sequences of floats."""
    u1, u2, vp, psi = c
    v = 0.5 * (u1 + u2)
    w = (u2 - u1) / (2.0 * game.half_axle)
    v2 = z[2] - psi
    return [w * z[1] + vp * math.sin(v2), -w * z[0] - v + vp * math.cos(v2), w,
            v * math.cos(z[2]), v * math.sin(z[2])]


def _combine(pairs, k) -> tuple[float, float, float, float, float]:
    """The five components of sum(a k[j]) over ``pairs`` (j, a), in floats."""
    a0 = a1 = a2 = a3 = a4 = 0.0
    for j, a in pairs:
        kj = k[j]
        a0 += a * kj[0]
        a1 += a * kj[1]
        a2 += a * kj[2]
        a3 += a * kj[3]
        a4 += a * kj[4]
    return a0, a1, a2, a3, a4


def rk_step_one(game: Game, controls_one, t: float, z, f0, h: float, t_cap: float):
    """:func:`rk_step` for one play, in floats: ``controls_one(t, z) -> 4 floats``.

    Returns ``(z_new, err, controls, f_new, k)`` as lists, k the seven stage rates (in
    the frame that turns at ω0 = :func:`._turning.frame_rate_one`: :func:`rk_step`).
    """
    w = frame_rate_one(z, f0)
    if w == 0.0:  # Q = identity: the plain Dormand-Prince step (the same bits as ever)
        k = [list(f0)]
        cs = []
        zi = z
        for i in range(1, 7):
            a0, a1, a2, a3, a4 = _combine(_NONZERO[i], k)
            zi = [z[0] + h * a0, z[1] + h * a1, z[2] + h * a2, z[3] + h * a3, z[4] + h * a4]
            ci = controls_one(min(t + _C[i] * h, t_cap), zi)
            cs.append(ci)
            k.append(rate_one(game, zi, ci))
        return zi, [h * e for e in _combine(_NONZERO_E, k)], cs, k[6], k
    # Lawson: the stages in the turning frame, p = Q(φ)^-1 (x, y) (module docstring)
    k = [[f0[0] - w * z[1], f0[1] + w * z[0], f0[2], f0[3], f0[4]]]
    cs = []
    zi = fi = z
    co = si = 1.0
    for i in range(1, 7):
        a0, a1, a2, a3, a4 = _combine(_NONZERO[i], k)
        if i < 6:  # stages 6 and 7 are both at c = 1
            phi = (_C[i] * h) * w
            co, si = math.cos(phi), math.sin(phi)
        x, y = turn(co, si, z[0] + h * a0, z[1] + h * a1)
        zi = [x, y, z[2] + h * a2, z[3] + h * a3, z[4] + h * a4]
        ci = controls_one(min(t + _C[i] * h, t_cap), zi)
        cs.append(ci)
        fi = rate_one(game, zi, ci)
        kx, ky = unturn(co, si, fi[0] - w * y, fi[1] + w * x)
        k.append([kx, ky, fi[2], fi[3], fi[4]])
    err = [h * e for e in _combine(_NONZERO_E, k)]
    err[0], err[1] = turn(co, si, err[0], err[1])
    return zi, err, cs, fi, k


def one_play(controls_at, controls_one=None):
    """``controls_one(t, z) -> 4 floats`` for the one play of a many-play step call: the
    given one-play function, else ``controls_at`` on one row."""
    if controls_one is not None:
        return controls_one

    def one(tt, zz):
        return tuple(controls_at(np.array([tt]), np.array([zz]))[0])

    return one


def as_rows(out):
    """A one-play step's (z_new, err, controls, f_new, k) lists as the many-play step's arrays
    of one row."""
    z1, err, cs, f1, k1 = out
    return (np.array([z1]), np.array([err]), [np.array([c]) for c in cs], np.array([f1]),
            np.array([k1]))


def rk_step(game: Game, controls_at, t: np.ndarray, z: np.ndarray, f0: np.ndarray,
            h: np.ndarray, t_cap: np.ndarray | None = None, controls_one=None):
    """One Dormand-Prince step of length h (M,) from (t, z) with rate f0 at the start.

    ``controls_at(t (M,), z (M, 5)) -> (M, 4)`` gives the clipped controls (for one
    play, ``controls_one(t, z) -> 4 floats`` if given). Stage times are kept below
    ``t_cap`` (M,) where given (a breakpoint: the controls on the left).

    The step is Lawson's, in the frame turning at ω0 = :func:`._turning.frame_rate`
    (module docstring); rows with ω0 = 0 take the plain Dormand-Prince step.

    Returns
    -------
    z_new : ndarray (M, 5)
        The 5th-order solution at t + h.
    err : ndarray (M, 5)
        Its error estimate (5th minus 4th order), in the actual frame.
    controls : ndarray (7, M, 4)
        The controls at the seven stages (the last at t + h, z_new).
    f_new : ndarray (M, 5)
        The rate at z_new (the next step's first stage).
    k : ndarray (M, 7, 5)
        The seven stage rates in the turning frame, for the continuous extension
        (:func:`dense`, with ω0 = :func:`._turning.frame_rate` of (z, f0)).
    """
    if z.shape[0] == 1:  # one play: floats, not numpy's per-call cost (the same formulas)
        cap = math.inf if t_cap is None else float(t_cap[0])
        return as_rows(rk_step_one(game, one_play(controls_at, controls_one), float(t[0]),
                                   z[0].tolist(), f0[0].tolist(), float(h[0]), cap))
    rot, wr, k0 = lawson_start(z, f0)
    k = [k0]
    cs = []
    co = si = None  # the stage's turn of the frame (rows that turn only)
    for i in range(1, 7):
        zi = z.copy()
        for j, a in enumerate(_A[i]):
            if a != 0.0:
                zi += (h * a)[:, None] * k[j]
        # (stages 6 and 7 are both at c = 1: the same turn)
        ci, fi, ki, co, si = lawson_stage(game, controls_at, t, C[i], h, zi, rot, wr, co, si,
                                          i < 6, t_cap)
        cs.append(ci)
        k.append(ki)
        if i == 6:
            z_new, f_new = zi, fi
    err = h[:, None] * sum(e * kk for e, kk in zip(_E, k, strict=True) if e != 0.0)
    if rot.size:
        err[rot, 0], err[rot, 1] = turn(co, si, err[rot, 0], err[rot, 1])
    return z_new, err, cs, f_new, np.stack(k, axis=1)


def lawson_stage(game: Game, controls_at, t: np.ndarray, node: float, h: np.ndarray,
                 zi: np.ndarray, rot: np.ndarray, wr: np.ndarray, co, si, new_turn: bool,
                 t_cap: np.ndarray | None):
    """One stage of a many-play Lawson step (:func:`rk_step`, :func:`._dop853.dop853_step`)
    at the fraction ``node`` of the steps h (M,), from its point ``zi`` (M, 5) in the
    turning frame: ``zi`` made actual in place (the rows ``rot`` turned at ``wr``; by a new
    turn Q(node h wr) if ``new_turn``, else by the last (co, si)), the stage time kept
    below ``t_cap``, the controls there, the rate, and the rate in the turning frame.

    Returns (controls (M, 4), rate (M, 5), turning-frame rate (M, 5), co, si).
    """
    if rot.size:
        if new_turn:
            phi = (node * h[rot]) * wr
            co, si = np.cos(phi), np.sin(phi)
        zi[rot, 0], zi[rot, 1] = turn(co, si, zi[rot, 0], zi[rot, 1])
    ti = t + node * h
    if t_cap is not None:
        ti = np.minimum(ti, t_cap)
    ci = controls_at(ti, zi)
    fi = rate(game, zi, ci)
    return ci, fi, lawson_rate(fi, zi, rot, wr, co, si), co, si


def dense_coefficients(k: np.ndarray) -> np.ndarray:
    """The continuous extension of Dormand-Prince steps as coefficients (M, 4, 5).

    ``k`` (M, 7, 5) their stage rates (:func:`rk_step`); z(t + θh) = z + h Σ_j θ^j q_j in
    the step's turning frame (:func:`dense_poly`), the form every step of the engine gives
    its extension in (with the frame's rate ω0, :func:`._turning.frame_rate`).
    """
    return np.einsum("ij,mic->mjc", _P, k)


def dense_poly(z0: np.ndarray, q: np.ndarray, h: np.ndarray, theta: np.ndarray,
               w: np.ndarray | None = None) -> np.ndarray:
    """A step's continuous extension at fractions ``theta`` (M,) of it: (M, 5).

    ``q`` (M, 4, 5) the coefficients of its polynomial, z0 + h Σ_{j=1..4} θ^j q[:, j-1]
    (:func:`dense_coefficients` for a Dormand-Prince step, :func:`._radau.radau_step`'s
    collocation polynomial for a Radau one; (M, 7, 5) and degree 7 for an 8th-order step,
    :func:`._dop853_dense.dense8`); ``h`` (M,) the steps' lengths, s. ``w`` (M,)
    the rate ω0 (rad/s) of the steps' turning frame (Lawson's step, module docstring):
    (x, y) is the polynomial's turned by Q(ω0 θ h); None (or 0) for none. Without ``w``
    the polynomial itself: the state in the turning frame, whose |(x, y)| is the actual one.
    """
    pw = np.stack([theta, theta ** 2, theta ** 3, theta ** 4]
                  + [theta ** j for j in range(5, q.shape[1] + 1)], axis=1)  # (M, degree)
    return turned(z0 + h[:, None] * np.einsum("mj,mjc->mc", pw, q), w, h, theta)


def dense_poly_rate(q: np.ndarray, theta: np.ndarray) -> np.ndarray:
    """d/dt (M, 5) of a step's polynomial (:func:`dense_poly` without ``w``) at ``theta``:
    the rate in the step's turning frame."""
    pw = np.stack([np.ones_like(theta), 2 * theta, 3 * theta ** 2, 4 * theta ** 3]
                  + [j * theta ** (j - 1) for j in range(5, q.shape[1] + 1)], axis=1)
    return np.einsum("mj,mjc->mc", pw, q)


def dense(z0: np.ndarray, k: np.ndarray, h: np.ndarray, theta: np.ndarray,
          w: np.ndarray) -> np.ndarray:
    """The continuous extension of steps at fractions ``theta`` (M,) of them: (M, 5).

    ``z0`` (M, 5) the steps' starts, ``k`` (M, 7, 5) their stage rates (:func:`rk_step`),
    ``h`` (M,) their lengths, s, ``w`` (M,) the rates of their turning frames
    (:func:`._turning.frame_rate` of their starts). Fourth order in h; at θ = 1 the 5th-order
    solution.
    """
    return dense_poly(z0, dense_coefficients(k), h, theta, w)


def dense_rate(z0: np.ndarray, k: np.ndarray, h: np.ndarray, theta: np.ndarray,
               w: np.ndarray) -> np.ndarray:
    """dz/dt (M, 5) of the continuous extension (:func:`dense`) at fractions ``theta``:
    d/dt Q(φ) p = Q(φ) (ṗ + ω0 (p_y, -p_x)) on (x, y)."""
    q = dense_coefficients(k)
    pw = np.stack([theta, theta ** 2, theta ** 3, theta ** 4], axis=1)
    p = z0 + h[:, None] * np.einsum("mj,mjc->mc", pw, q)
    rp = dense_poly_rate(q, theta)
    rp[:, 0], rp[:, 1] = rp[:, 0] + w * p[:, 1], rp[:, 1] - w * p[:, 0]
    return turned(rp, w, h, theta)

