"""The value's per-state kernel: one folded state at a time, in plain floats and ``math``.

This is the algorithm of :mod:`._folded` and :mod:`._rotation` written once for a single
state, in the units of :func:`~ddr_escape.model.unit_game` (V_r = b = 1, so the
turn rate is 1 and V_d = ρ_v, r_d = ρ_l). It is run two ways:

* by CPython as it is, for one state (:mod:`._scalar`: the feedback of a control loop);
* compiled by numba, unchanged, into one fused loop over arrays
  (:mod:`ddr_escape.solution._compiled`, the ``fast`` extra), with no temporaries.

So it uses only what numba compiles: floats, ints, tuples, 1-D and 2-D float arrays,
``math`` and the functions of this module and of :mod:`._compensated`. It imports nothing
heavy.

* **Primary region:** the positive root of eq. (18)'s quadratic in τ (closed form).
* **Rotation region:** the root of the residual G(s) of :mod:`._rotation`, by Newton steps
  kept inside a shrinking bracket (:mod:`._kernel_rotation`, this module's rotation half,
  re-exported here).
"""

from __future__ import annotations

import math

import numpy as np

from ..model._policy import (
    CIRCLE_ULPS,
    EPS,
    NEAR_CIRCLE,
    SIGN_MARGIN,
    TRANSITION_TOL,
)
from ._compensated import circle_gap, product_difference
from ._kernel_rotation import (
    SMALL_MOVE,
    excess_of,
    guess_at,
    residual,
    rotation_controls,
    rotation_one,
    sin_cos_small,
    solve_rotation_one,
)

__all__ = [
    "fold_many",
    "fold_one",
    "play_one",
    "play_controls_one",
    "guess_at",
    "onto_circle_one",
    "primary_one",
    "radius",
    "excess_of",
    "residual",
    "rotation_one",
    "solve_rotation_one",
    "unfold",
    "value_many",
    "wrap",
]


def fold_one(X: float, Y: float, r: float, rd: float, rho: float, s_c: float, s_d: float,
             table, full: bool = True):
    """Solve one folded state X, Y >= 0 with r = √(X² + Y²) <= r_d (unit game).

    Returns ``(value, s, rotation time, translation time, cos, flags, evaluations)``:
    times in b/V_r, s in rad; ``cos`` is cos s (in the primary region the closed form's
    own, which stays > ρ_v where cos(atan2(...)) may round onto it; NaN in the rotation
    region); ``flags`` is primary + 2 transition; and the number of residual evaluations
    (0 if primary). With ``full=False`` a primary state's s and cos are not computed
    (NaN). Newton starts from the game's ``table`` (:mod:`ddr_escape.solution._guess`), or from the
    bracket's midpoint if ``table`` is None: for one compiled call, passing an array
    costs more than the few evaluations the table saves (docs/benchmarks.md).
    """
    out = primary_one(X, Y, r, rd, rho, full)
    if out[5] >= 0:
        return out
    return _rotation_fold(X, Y, r, rd, rho, s_c, s_d, table)


def _rotation_fold(X: float, Y: float, r: float, rd: float, rho: float, s_c: float,
                   s_d: float, table):
    """:func:`fold_one`'s answer for a state that is not primary: the rotation solve."""
    beta, lo, s0 = _rotation_start(X, Y, r, s_c, s_d, table)
    return rotation_one(r, beta, lo, s_d, s0, rd, rho, excess_of(X, Y, r, rd))


def _rotation_start(X: float, Y: float, r: float, s_c: float, s_d: float, table):
    """(β, the bracket's lower end, Newton's start) of a rotation-region state (rad)."""
    beta = math.atan2(X, Y)
    lo = s_c if r >= 1.0 else min(max(s_c, math.acos(r)), s_d)
    if table is None:
        s0 = 0.5 * (lo + s_d)
    else:
        s0 = guess_at(table, r, beta, lo, s_d)
    return beta, lo, s0


def primary_one(X: float, Y: float, r: float, rd: float, rho: float, full: bool):
    """:func:`fold_one`'s answer if the state is primary (closed form), else flags = -1."""
    a_coef = (1.0 - rho) * (1.0 + rho)
    if r > NEAR_CIRCLE * rd:  # both cancel next to the circle: compensated arithmetic
        half_b = product_difference(Y, rd, rho)
        c = min(circle_gap(X, Y, rd), 0.0)
    else:
        half_b = Y - rd * rho
        c = min((r - rd) * (r + rd), 0.0)
    if c == 0.0 and half_b >= 0.0:  # on the circle, at the boundary of the usable part
        return 0.0, math.atan2(X, Y), 0.0, 0.0, Y / rd, 1, 0
    disc = math.sqrt(max(half_b * half_b - a_coef * c, 0.0))
    tau = -c / (half_b + disc) if half_b > 0.0 else (disc - half_b) / a_coef
    reach = rd + tau * rho
    # primary iff cos s > ρ_v and τ <= τ_s (τ sin s <= cos s), both times reach > 0
    along = Y + tau
    slack = along - tau * X
    tol = TRANSITION_TOL * (1.0 + rd) * reach
    if (along > rho * reach and slack >= -tol) or tau == 0.0:
        on = 2 if (abs(slack) <= tol and tau > 0.0) else 0
        if not full:
            return tau, math.nan, 0.0, tau, math.nan, 1 + on, 0
        cos_p = along / reach
        return tau, math.atan2(X / reach, cos_p), 0.0, tau, cos_p, 1 + on, 0
    return math.nan, math.nan, 0.0, 0.0, math.nan, -1, 0


def fold_many(X, Y, R, rd: float, rho: float, s_c: float, s_d: float, table, value, angle,
              rotation, translation, cosine, flags):
    """:func:`fold_one` over 1-D arrays, written into the output arrays.

    Returns ``(rotation states, residual evaluations)``. With ``angle`` of size 0 only
    the value is written (the other outputs are then ignored, and may be empty).
    """
    full = angle.size > 0
    evaluations = 0
    rotating = 0
    for n in range(X.size):
        v, s, rt, tt, cs, fl, ev = fold_one(X[n], Y[n], R[n], rd, rho, s_c, s_d, table, full)
        value[n] = v
        evaluations += ev
        if fl & 1 == 0:
            rotating += 1
        if full:
            angle[n] = s
            rotation[n] = rt
            translation[n] = tt
            cosine[n] = math.cos(s) if fl & 1 == 0 else cs
            flags[n] = fl
    return rotating, evaluations


def radius(X: float, Y: float) -> float:
    """√(X² + Y²), m, as both kernels compute it (an overflow gives inf: far outside)."""
    return math.sqrt(X * X + Y * Y)


def onto_circle_one(X: float, Y: float, r: float, rd: float):
    """(X, Y, r) of a point within rounding outside the circle, moved onto it."""
    scale = rd / r
    X = X * scale
    Y = Y * scale
    if radius(X, Y) > rd:
        X = math.nextafter(X, 0.0)
    return X, Y, radius(X, Y)


def value_many(x, y, b: float, rd: float, rho: float, s_c: float, s_d: float, table,
               time_unit: float, out):
    """V(x, y) in s of 1-D arrays of reduced states (m), from start to end, into ``out``.

    Fold, solve (:func:`fold_one`) and scale, as :func:`ddr_escape.solution._value.value`:
    NaN for a non-finite state, 0 outside the disk (beyond CIRCLE_ULPS ulps of r_d), and
    points within rounding outside the circle moved onto it. ``rd`` is r_d in m, ``rho``
    is ρ_v, ``time_unit`` is b/V_r; ``s_c``, ``s_d`` and ``table`` belong to the game
    (:mod:`._rotation`, :mod:`ddr_escape.solution._guess`). Returns ``(rotation states,
    residual evaluations)``.
    """
    evaluations = 0
    rotating = 0
    rdu = rd / b
    lim = 2.0 * rd
    circle = rd * (1.0 + CIRCLE_ULPS * EPS)
    # Pass 1, without branches (so that the compiler can vectorise it): the primary
    # closed form of fold_one for every state; those that pass its test away from the
    # circle are done, bit for bit as fold_one would do them.
    a_coef = (1.0 - rho) * (1.0 + rho)
    near = NEAR_CIRCLE * rdu
    tol_base = TRANSITION_TOL * (1.0 + rdu)
    pending = np.empty(x.size, dtype=np.bool_)
    for n in range(x.size):
        ax = abs(x[n])
        ay = abs(y[n])
        X = ax / b
        Y = ay / b
        ru = radius(X, Y)  # in the game's units, so that a rescaled game is the same game
        half_b = Y - rdu * rho
        c = (ru - rdu) * (ru + rdu)  # < 0 for the states this pass keeps
        disc = math.sqrt(max(half_b * half_b - a_coef * c, 0.0))
        # both roots' forms, then the stable one (no branch; the 1.0 keeps the unused
        # form's denominator from vanishing on the circle)
        far = -c / (half_b + disc + (1.0 if half_b <= 0.0 else 0.0))
        close = (disc - half_b) / a_coef
        tau = far if half_b > 0.0 else close
        reach = rdu + tau * rho
        along = Y + tau
        slack = along - tau * X
        done = (ru <= near) & (along > rho * reach) & (slack >= -tol_base * reach)
        out[n] = tau * time_unit
        pending[n] = not done
    # Pass 2: the rest, one by one (rotation, next to or outside the circle, non-finite).
    for n in range(x.size):
        if not pending[n]:
            continue
        xn = x[n]
        yn = y[n]
        if not (math.isfinite(xn) and math.isfinite(yn)):
            out[n] = math.nan
            continue
        X = abs(xn)
        Y = abs(yn)
        if X > lim or Y > lim:
            out[n] = 0.0
            continue
        r = radius(X, Y)
        if r > circle:
            out[n] = 0.0
            continue
        if r > rd:
            X, Y, r = onto_circle_one(X, Y, r, rd)
        X = X / b
        Y = Y / b
        v, _, _, _, _, fl, ev = fold_one(X, Y, radius(X, Y), rdu, rho, s_c, s_d, table, False)
        out[n] = v * time_unit
        evaluations += ev
        if fl & 1 == 0:
            rotating += 1
    return rotating, evaluations


def play_one(x: float, y: float, vr: float, vd: float, b: float, rd: float, rho: float,
             s_c: float, s_d: float, upper: bool, table):
    """(value, region, u1, u2, v1, v2, T, s) at one reduced state (x, y), m: the optimal play.

    ``vr``, ``vd`` in m/s, ``b`` and ``rd`` in m; ``rho`` = ρ_v; ``upper`` chooses the
    play on the dispersal surface (see :func:`ddr_escape.solution.solve`); ``table``
    as :func:`fold_one`. ``value`` in s (0 where the game is over, NaN for non-finite
    input); ``region`` a :class:`~ddr_escape.solution.Region` code (the measure-zero
    primary side of the transition surface counts as primary); the controls as
    :func:`ddr_escape.feedback` (m/s, m/s, m/s, rad); T the rotation
    time still to come (s) and s the terminal angle (rad; NaN where the game is over).
    """
    if not (math.isfinite(x) and math.isfinite(y)):
        return math.nan, -1, math.nan, math.nan, math.nan, math.nan, math.nan, math.nan
    X = abs(x)
    Y = abs(y)
    # a coordinate beyond 2 r_d is far outside, and skipping the radius there keeps huge
    # states from overflowing
    r = math.inf if X > 2.0 * rd or Y > 2.0 * rd else radius(X, Y)
    over = r > rd * (1.0 + CIRCLE_ULPS * EPS)
    value = 0.0
    s = 0.0
    phi = 0.0
    rot_t = 0.0
    flags = 0
    if not over:
        if r > rd:  # within rounding outside: onto the circle, as _folded.onto_circle
            X, Y, r = onto_circle_one(X, Y, r, rd)
        X = X / b
        Y = Y / b
        value, s, rot_t, _, _, flags, _ = fold_one(X, Y, radius(X, Y), rd / b, rho, s_c, s_d,
                                                   table)
        phi = s + rot_t  # the costate angle (eq. 21), the turn rate being 1 in these units
        value *= b / vr
        rot_t *= b / vr
        over = value <= 0.0
    if over:
        u = -vr if y > 0 else vr
        return 0.0, 0, u, u, vd, wrap(math.atan2(-x, -y)), 0.0, math.nan
    region, sx, sy = unfold(x, y, flags, rot_t, upper)
    s_un = math.atan2(sx * math.sin(s), sy * math.cos(s))
    v2 = wrap(math.atan2(sx * math.sin(phi), sy * math.cos(phi)) + math.pi)
    if rot_t > 0:
        w = -(vr / b) * math.copysign(1.0, math.sin(2 * s_un))
        return value, region, -w * b, w * b, vd, v2, rot_t, s_un
    u = -math.copysign(vr, math.cos(s_un))
    return value, region, u, u, vd, v2, rot_t, s_un



def play_controls_one(x: float, y: float, vr: float, vd: float, b: float, rd: float,
                      rho: float, s_c: float, s_d: float, upper: bool, table):
    """(u1, u2, v1, p_x, p_y, ψ): :func:`play_one`'s controls, the pursuer's heading as a vector.

    The optimal controls at the reduced state (x, y), m (arguments as :func:`play_one`):
    the evader's wheel speeds u1, u2 (m/s), the pursuer's speed v1 (m/s), and instead of
    its heading v2 (rad, clockwise from +y in the reduced frame) the unit vector
    (p_x, p_y) = (sin v2, cos v2) in that frame: what the equations of motion (eq. 3)
    read. For the simulators' inner loops, which then need no trigonometry to use it.
    The last, ψ (rad), is that vector's angle atan2(p_x, p_y) up to a multiple of 2π (v2
    to rounding, not wrapped) where it comes without an arctangent: in the rotation region
    from φ below, and play_one's v2 where its answer is taken; NaN in the primary region
    (there the caller takes atan2(p_x, p_y) if it needs it: the evader's stage does not).

    In the primary region away from the circle (closed form, :func:`primary_one`) the
    vector is the terminal direction's own: with τ eq. (18)'s root (units b, b/V_r) and
    sx, sy the signs of x, y (:func:`unfold`), the robot ends at (X, Y + τ) (folded), so
    (sin s, cos s) = (X, Y + τ)/|(X, Y + τ)| and the pursuer runs along
    -(sx sin s, sy cos s) (eq. 13), the evader straight at u = -sy V_r; no sine, cosine
    or arctangent is evaluated (:func:`play_one` takes s = atan2(...), then the sine and
    cosine of its unfolded s and v2: the same vector to rounding, within a few ulps).
    In the rotation region away from the circle, :func:`play_one`'s solve (s, T) and its
    signs without its angles: the pursuer runs along -(sx sin φ, sy cos φ), φ = s + T the
    costate angle (eq. 21), and the robot turns at the rate -(V_r/b) sx sy (the sign of
    sin 2s for the unfolded s, s in (0, π/2) folded), with sin φ and cos φ from the
    solve's own last iterate (:func:`~ddr_escape.solution._kernel_rotation.rotation_controls`:
    no sine or cosine, where :func:`play_one` takes three arctangents and three of each);
    s within 1e-6 rad of 0 or π/2, where a rounding
    could flip those signs, takes :func:`play_one`). Elsewhere (at or next to the circle,
    at the centre, outside, not finite, the game over) the answer is :func:`play_one`'s,
    with (p_x, p_y) = (sin v2, cos v2).
    """
    X = abs(x)
    Y = abs(y)
    rdu = rd / b
    if X <= rd and Y <= rd:  # (a NaN fails both: play_one's answer)
        Xu = X / b
        Yu = Y / b
        r = radius(Xu, Yu)
        if r <= NEAR_CIRCLE * rdu:  # away from the circle: primary_one's plain branch
            tau, _, _, _, _, flags, _ = primary_one(Xu, Yu, r, rdu, rho, False)
            if flags >= 1 and tau > 0.0:
                along = Yu + tau
                norm = math.sqrt(Xu * Xu + along * along)
                _, sx, sy = unfold(x, y, flags, 0.0, upper)
                u = -sy * vr
                px = -sx * (Xu / norm)
                py = -sy * (along / norm)
                return u, u, vd, px, py, math.nan  # (ψ: the caller's atan2, if it needs it)
            if flags < 0:  # the rotation region: the solve of play_one, then its signs
                beta, lo, s0 = _rotation_start(Xu, Yu, r, s_c, s_d, table)
                value, s, rot_t, flags, cs, root, dphi = rotation_controls(
                    r, beta, lo, s_d, s0, rdu, rho, excess_of(Xu, Yu, r, rdu))
                if value > 0.0 and SIGN_MARGIN < s < 0.5 * math.pi - SIGN_MARGIN:
                    _, sx, sy = unfold(x, y, flags, rot_t, upper)
                    # the costate angle φ = s + T (eq. 21): its sine and cosine, here in
                    # the inlined body (a caller that reads only the wheels pays for none)
                    if rot_t > 0.0 and abs(dphi) <= SMALL_MOVE and root > 0.0:
                        # r² (sin, cos) of the last iterate's φ = β − asin(c/r), turned by δ
                        a = Xu * root - Yu * cs
                        c = Yu * root + Xu * cs
                        if dphi != 0.0:
                            sd, cm = sin_cos_small(dphi)
                            a, c = a + (c * sd - a * cm), c - (c * cm + a * sd)
                        norm = math.sqrt(a * a + c * c)
                        px = -sx * (a / norm)
                        py = -sy * (c / norm)
                    else:  # snapped onto the surface (φ = s), or a long last move
                        px = -sx * math.sin(s + rot_t)
                        py = -sy * math.cos(s + rot_t)
                    # the vector's angle, atan2(p_x, p_y) mod 2π, from φ's own
                    phi = s + rot_t
                    heading = sx * phi + math.pi if sy > 0.0 else -sx * phi
                    if rot_t > 0.0:
                        w = -(vr / b) * (sx * sy)
                        return -w * b, w * b, vd, px, py, heading
                    u = -sy * vr
                    return u, u, vd, px, py, heading
    play = play_one(x, y, vr, vd, b, rd, rho, s_c, s_d, upper, table)
    return play[2], play[3], play[4], math.sin(play[5]), math.cos(play[5]), play[5]


def unfold(x: float, y: float, flags: int, rot_t: float, upper: bool):
    """(region, sx, sy) of a state solved folded: its region code and the signs of x and y.

    The region code is the ``Region`` value (4 on the x-axis, 1 primary, 2 rotating, 3 on
    the transition surface); on the x-axis (y = 0) ``upper`` says which side the dispersal
    surface's play takes.
    """
    region = 4 if y == 0.0 else (1 if flags & 1 else (2 if rot_t > 0 else 3))
    sx = -1.0 if x < 0 else 1.0
    if upper:
        sy = -1.0 if y < 0 else 1.0
    else:
        sy = 1.0 if y > 0 else -1.0
    return region, sx, sy


def wrap(angle: float) -> float:
    """angle (rad) reduced to [0, 2π), as :func:`ddr_escape.model.wrap_angle`."""
    w = angle % (2.0 * math.pi)
    return 0.0 if w >= 2.0 * math.pi else w
