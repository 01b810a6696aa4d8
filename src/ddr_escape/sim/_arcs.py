"""Held controls: the exact arc and its first exit from the disk, for one play and for many.

One *step* holds constant controls ``(u1, u2, v_p, ψ_p)`` (m/s, m/s, m/s, rad)
for a duration T (s) from a realistic state ``(x_p, y_p, x_e, y_e, θ_e)``
(m, m, m, m, rad, eq. 1). The motion is the closed-form arc of
:func:`ddr_escape.model.propagate` (robot on a circular arc, pursuer on a
straight line), and the escape is located exactly inside the step:

* :func:`propagate_many`, :func:`escape_many`, :func:`step_many` work on arrays of
  N states (shape (N, 5)) and controls (shape (N, 4)), with numpy;
  :func:`exit_on_line_many` is the closed-form exit of the segments on which the
  pursuer-evader offset moves on a straight line (a translation or a rotation in
  place), as :func:`ddr_escape.sim._escape.escape_in_segment` finds it for one play;
* :func:`propagate_one`, :func:`escape_one`, :func:`step_one` do the same for one
  play with the ``math`` module (no numpy per call), for control loops such as a
  reinforcement-learning environment.

**Escape rule** (that of :mod:`ddr_escape.sim._simulator`): the step ends at the
first time the reduced distance sqrt(x² + y²) (eq. 2) reaches r_d going outward,
that is, the first sign change from <= 0 to > 0 of the gap g(t) = x² + y² - r_d².
Against the optimal or a chasing pursuer this crossing is on the usable part
|y|/r_d > ρ_v (eqs. 4, 7); a pursuer that lets the state cross elsewhere has let
the robot leave the region, which also ends the game. (A tangential touch of the
circle without crossing, a set of measure zero, is not an escape.) A play that
starts a step on the circle but outside it by rounding (g > 0 at the level of the
roundings of r_d (sin s, cos s)) counts its crossing from there: it escapes at once if
it moves out, as the closed form of ``escape_in_segment`` says, and stays in play if
it moves in or stands still.

**How the instant is found.** Along the step |d/dt (p - e)| <= v_p + |v| with v
the robot's speed, so a step that starts at distance d_0 with
d_0 + (v_p + |v|) T < r_d cannot escape and costs one comparison. Otherwise the
exact motion is sampled as :func:`ddr_escape.sim._escape.escape_in_segment`
does (relative displacement at most r_d/100 and turn at most 0.05 rad per
interval), and the first bracket of a sign change is refined by a safeguarded
Newton iteration on g (derivative in closed form, bisection when Newton leaves
the bracket) until g is at its rounding level (|g| <= 4 ε r_d²) or t stops
moving by more than 2 ulps. The tests check both twins against
``escape_in_segment`` and against each other.

The module is a little over 400 lines because it is one concept, the exit of held
controls, with its one-play and many-play twins side by side (the same rule in floats
and in numpy), as the value's kernels are.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

    from ..model._parameters import GameParameters as Game

__all__ = [
    "arc_at",
    "escape_many",
    "exit_on_line_many",
    "escape_one",
    "gap_and_slope_at",
    "gap_many",
    "gap_one",
    "propagate_many",
    "propagate_one",
    "refine_exit",
    "sinc_one",
    "step_many",
    "step_one",
]

_EPS = 2.220446049250313e-16
_REJECT = 1e-12  # relative margin of the cheap "cannot escape in this step" test
_FLOOR = 4 * _EPS  # |g| <= this times r_d² is rounding: the root is found
_ITERATIONS = 100  # cap of the Newton-bisection refinement (it needs about 5-10)
_SMALL_HALF = 0.125
"""|a| (rad) up to which sinc(a) = sin(a)/a is its Taylor polynomial (the terms left out are
below 3e-21 there: the polynomial is within an ulp, as sin(a)/a is); beyond it sin(a)/a."""
_SINC = (-1.0 / 6.0, 1.0 / 120.0, -1.0 / 5040.0, 1.0 / 362880.0, -1.0 / 39916800.0)


def sinc_one(a: float) -> float:
    """sin(a)/a (1 at a = 0) of the arc's half-turn a (rad): by its Taylor polynomial for
    |a| <= 1/8 (a control period's turn: no libm call, a tenth of the fused step), else
    by libm; :func:`propagate_many` computes the same in numpy, bit for bit."""
    if abs(a) <= _SMALL_HALF:
        a2 = a * a
        return 1.0 + a2 * (_SINC[0] + a2 * (_SINC[1] + a2 * (_SINC[2] + a2 * (_SINC[3]
                                                                           + a2 * _SINC[4]))))
    return math.sin(a) / a


def _grid_count(game: Game, speed: float, w: float, duration: float) -> int:
    """Sub-intervals of a step: displacement <= r_d/100 and turn <= 0.05 rad each."""
    h = math.inf
    if speed > 0:
        h = 0.01 * game.detection_radius / speed
    if w > 0:
        h = min(h, 0.05 / w)
    return 1 if not math.isfinite(h) else max(1, math.ceil(duration / h))


# ---------------------------------------------------------------------------- one play
def propagate_one(
    game: Game, state: tuple[float, ...], controls: tuple[float, ...], dt: float
) -> tuple[float, float, float, float, float]:
    """The exact motion of eq. (1) under constant controls, ``dt`` s later (one play).

    The formula of :func:`ddr_escape.model.propagate` with ``math``:
    x_e += v dt sinc(ω dt/2) cos(θ_0 + ω dt/2) and likewise for y_e, with
    v = (u1+u2)/2 and ω = (u2-u1)/(2b); the pursuer on a straight line.

    Parameters
    ----------
    game : Game
    state : tuple of 5 floats
        (x_p, y_p, x_e, y_e, θ_e), m and rad.
    controls : tuple of 4 floats
        (u1, u2, v_p, ψ_p): m/s, m/s, m/s, rad.
    dt : float
        Elapsed time, s.

    Returns
    -------
    tuple of 5 floats
        The state dt later.
    """
    xp, yp, xe, ye, th = state
    u1, u2, vp, psi = controls
    v = 0.5 * (u1 + u2)
    half = 0.25 * (u2 - u1) / game.half_axle * dt
    chord = v * dt * sinc_one(half)
    mid = th + half
    return (
        xp + vp * dt * math.cos(psi),
        yp + vp * dt * math.sin(psi),
        xe + chord * math.cos(mid),
        ye + chord * math.sin(mid),
        th + 2.0 * half,
    )


def gap_one(game: Game, s: tuple[float, ...]) -> float:
    """|e − c|² − r_d² (m²) of one realistic state (x_p, y_p, x_e, y_e, θ): < 0 inside."""
    dx, dy = s[0] - s[2], s[1] - s[3]
    return dx * dx + dy * dy - game.detection_radius**2


def arc_at(xp: float, yp: float, xe: float, ye: float, th: float, u1: float, u2: float,
           cx: float, cy: float, vp: float, b: float, t: float):
    """:func:`propagate_one` in plain floats (for numba too), the pursuer's world velocity
    v_p (cx, cy) m/s with (cx, cy) its unit direction, b the half axle (m): the same
    operations, bit for bit (with cx = cos ψ_p, cy = sin ψ_p)."""
    v = 0.5 * (u1 + u2)
    half = 0.25 * (u2 - u1) / b * t
    chord = v * t * sinc_one(half)
    mid = th + half
    return (xp + vp * t * cx, yp + vp * t * cy, xe + chord * math.cos(mid),
            ye + chord * math.sin(mid), th + 2.0 * half)


def gap_and_slope_at(xp: float, yp: float, xe: float, ye: float, th: float, u1: float,
                     u2: float, cx: float, cy: float, vp: float, b: float, rd: float,
                     t: float) -> tuple[float, float]:
    """g(t) = |p - e|² - r_d² (m²) and dg/dt (m²/s) along the held controls of
    :func:`arc_at`, in plain floats."""
    s = arc_at(xp, yp, xe, ye, th, u1, u2, cx, cy, vp, b, t)
    v = 0.5 * (u1 + u2)
    dx = s[0] - s[2]
    dy = s[1] - s[3]
    rx = vp * cx - v * math.cos(s[4])
    ry = vp * cy - v * math.sin(s[4])
    return dx * dx + dy * dy - rd * rd, 2.0 * (dx * rx + dy * ry)


def refine_exit(xp: float, yp: float, xe: float, ye: float, th: float, u1: float, u2: float,
                cx: float, cy: float, vp: float, b: float, rd: float, lift: float,
                lo: float, hi: float) -> float:
    """The root of g - ``lift`` in [lo, hi] s (g(lo) - lift <= 0 < g(hi) - lift) by
    safeguarded Newton: the one refine of the exit instant, in plain floats.

    g is :func:`gap_and_slope_at`'s (m²) and ``lift`` the offset the caller measures it
    from (m²: 0 for :func:`escape_one`; a play that starts outside by rounding for
    :func:`ddr_escape.envs._period_kernel.exit_time`). Newton's step is kept in the
    bracket (bisection otherwise) until g is at its rounding level (|g| <= 4 ε r_d²)
    or t stops moving by more than 2 ulps; at most 100 steps (it needs about 5-10).
    Run by CPython for :func:`escape_one`, compiled by numba into the environments'
    fused one-period reply.
    """
    t = 0.5 * (lo + hi)
    floor = _FLOOR * (rd * rd)
    for _ in range(_ITERATIONS):
        g, slope = gap_and_slope_at(xp, yp, xe, ye, th, u1, u2, cx, cy, vp, b, rd, t)
        g -= lift
        if g < 0.0:
            lo = t
        elif g > 0.0:
            hi = t
        new = t - g / slope if slope != 0.0 else math.nan
        if abs(g) <= floor:  # g is at its rounding level: one last Newton step
            return new if lo <= new <= hi else t
        if not lo < new < hi:
            new = 0.5 * (lo + hi)
        if abs(new - t) <= 2.0 * _EPS * abs(t) or hi - lo <= 2.0 * _EPS * hi:
            return new
        t = new
    return t


def _refine_one(game: Game, state, controls, a: float, b: float) -> float:
    """The root of g in [a, b] (g(a) <= 0 < g(b)): :func:`refine_exit` of one play."""
    u1, u2, vp, psi = controls
    return refine_exit(*state, u1, u2, math.cos(psi), math.sin(psi), vp, game.half_axle,
                       game.detection_radius, 0.0, a, b)


def escape_one(
    game: Game, state: tuple[float, ...], controls: tuple[float, ...], duration: float
) -> float | None:
    """First dt in [0, ``duration``] s at which the held controls take the state out, or None.

    The one-play twin of :func:`escape_many` (same rule: the closed form on lines, the
    grid and Newton elsewhere); the state must start with g <= 0.
    """
    if duration <= 0.0:
        return None
    u1, u2, vp, _ = controls
    # the offset p - e moves at most at |v| + v_p: a segment that cannot reach the circle
    # needs no search (the common case, and the cheap one)
    speed = 0.5 * abs(u1 + u2) + vp
    dx, dy = state[0] - state[2], state[1] - state[3]
    rd = game.detection_radius
    if math.sqrt(dx * dx + dy * dy) + speed * duration < rd * (1.0 - _REJECT):
        return None
    if u1 == u2 or u1 == -u2:  # the offset moves on a line: the closed form
        hit = float(exit_on_line_many(game, np.array([state], dtype=float),
                                      np.array([controls], dtype=float), duration)[0])
        return None if math.isnan(hit) else hit
    w = abs(u2 - u1) / (2.0 * game.half_axle)
    n = _grid_count(game, speed, w, duration)
    # a play on the circle, outside by rounding: g is measured from where it starts
    lift = max(gap_one(game, state), 0.0)
    g_old = gap_one(game, state) - lift
    t_old = 0.0
    for k in range(1, n + 1):
        t = duration if k == n else duration * k / n
        g = gap_one(game, propagate_one(game, state, controls, t)) - lift
        if g_old <= 0.0 < g:
            if g_old == 0.0:
                return t_old
            return _refine_one(game, state, controls, t_old, t)
        g_old, t_old = g, t
    return None


def step_one(
    game: Game, state: tuple[float, ...], controls: tuple[float, ...], duration: float
) -> tuple[tuple[float, float, float, float, float], float, bool]:
    """Hold ``controls`` for ``duration`` s from ``state``, stopping at an escape.

    Returns
    -------
    state : tuple of 5 floats
        At the end of the step, or at the escape.
    elapsed : float
        ``duration``, or the time to the escape (s).
    escaped : bool
    """
    hit = escape_one(game, state, controls, duration)
    if hit is None:
        return propagate_one(game, state, controls, duration), duration, False
    return propagate_one(game, state, controls, hit), hit, True


# ---------------------------------------------------------------------------- many plays
def propagate_many(
    game: Game, states: ArrayLike, controls: ArrayLike, dt: ArrayLike
) -> np.ndarray:
    """:func:`propagate_one` for N plays: states (N, 5), controls (N, 4), dt (N,) or scalar, s.

    Returns an array of shape (N, 5).
    """
    s = np.asarray(states, dtype=float)
    c = np.asarray(controls, dtype=float)
    dt = np.asarray(dt, dtype=float)
    v = 0.5 * (c[:, 0] + c[:, 1])
    half = 0.25 * (c[:, 1] - c[:, 0]) / game.half_axle * dt
    a2 = half * half  # sinc_one's polynomial and its libm branch, element by element
    poly = 1.0 + a2 * (_SINC[0] + a2 * (_SINC[1] + a2 * (_SINC[2] + a2 * (_SINC[3]
                                                                       + a2 * _SINC[4]))))
    with np.errstate(invalid="ignore", divide="ignore"):
        ratio = np.where(np.abs(half) <= _SMALL_HALF, poly, np.sin(half) / half)
    chord = v * dt * ratio
    mid = s[:, 4] + half
    step = c[:, 2] * dt
    out = np.empty(s.shape)
    out[:, 0] = s[:, 0] + step * np.cos(c[:, 3])
    out[:, 1] = s[:, 1] + step * np.sin(c[:, 3])
    out[:, 2] = s[:, 2] + chord * np.cos(mid)
    out[:, 3] = s[:, 3] + chord * np.sin(mid)
    out[:, 4] = s[:, 4] + 2.0 * half
    return out


def gap_many(game: Game, states: ArrayLike) -> np.ndarray:
    """x² + y² - r_d² (m²) of realistic states (..., 5): < 0 inside the detection disk."""
    s = np.asarray(states, dtype=float)
    dx, dy = s[..., 0] - s[..., 2], s[..., 1] - s[..., 3]
    return dx * dx + dy * dy - game.detection_radius**2


def _refine_many(game: Game, states, controls, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """:func:`_refine_one` on arrays (every row has g(a) <= 0 < g(b))."""
    t = 0.5 * (a + b)
    out = t.copy()
    live = np.arange(t.size)
    v_all = 0.5 * (controls[:, 0] + controls[:, 1])
    for _ in range(_ITERATIONS):
        if live.size == 0:
            break
        st, ct, tt = states[live], controls[live], t[live]
        s = propagate_many(game, st, ct, tt)
        v = v_all[live]
        dx, dy = s[:, 0] - s[:, 2], s[:, 1] - s[:, 3]
        rx = ct[:, 2] * np.cos(ct[:, 3]) - v * np.cos(s[:, 4])
        ry = ct[:, 2] * np.sin(ct[:, 3]) - v * np.sin(s[:, 4])
        g = dx * dx + dy * dy - game.detection_radius**2
        slope = 2.0 * (dx * rx + dy * ry)
        al, bl = a[live], b[live]
        al = np.where(g < 0.0, tt, al)
        bl = np.where(g > 0.0, tt, bl)
        with np.errstate(invalid="ignore", divide="ignore"):
            new = tt - g / slope
        flat = np.abs(g) <= _FLOOR * game.detection_radius**2
        inside = (al <= new) & (new <= bl)
        last = np.where(inside, new, tt)
        new = np.where((al < new) & (new < bl), new, 0.5 * (al + bl))
        done = flat | (np.abs(new - tt) <= 2.0 * _EPS * np.abs(tt)) | (
            bl - al <= 2.0 * _EPS * bl
        )
        out[live] = np.where(flat, last, new)
        a[live], b[live], t[live] = al, bl, new
        live = live[~done]
    return out


def escape_many(
    game: Game, states: ArrayLike, controls: ArrayLike, duration: ArrayLike
) -> np.ndarray:
    """The first exit dt (s) of N held segments, NaN where none: the one exit rule.

    Rows whose controls are a translation (u1 = u2) or a rotation in place (u1 = -u2)
    move the offset p - e on a line: their exit is the closed form of
    :func:`exit_on_line_many`. Other arcs are bracketed on a grid and refined by
    Newton's method (module docstring).

    Parameters
    ----------
    game : Game
    states : array_like, shape (N, 5)
        Realistic states, each with g <= 0 (or outside by rounding).
    controls : array_like, shape (N, 4)
        (u1, u2, v_p, ψ_p) held in each row.
    duration : float or array_like, shape (N,)
        The step, s (one for all rows, or one per row).
    """
    s = np.asarray(states, dtype=float)
    c = np.asarray(controls, dtype=float)
    dur = np.broadcast_to(np.asarray(duration, dtype=float), (s.shape[0],))
    line = (c[:, 0] == c[:, 1]) | (c[:, 0] == -c[:, 1])
    out = np.full(s.shape[0], np.nan)
    if line.any():
        out[line] = exit_on_line_many(game, s[line], c[line], dur[line])
    if (~line).any():
        out[~line] = _escape_on_grid(game, s[~line], c[~line], dur[~line])
    return out


def _escape_on_grid(
    game: Game, states: ArrayLike, controls: ArrayLike, duration: ArrayLike
) -> np.ndarray:
    """:func:`escape_many` on arcs that are not lines: the grid, then Newton (module docstring)."""
    s = np.asarray(states, dtype=float)
    c = np.asarray(controls, dtype=float)
    n_rows = s.shape[0]
    dur = np.broadcast_to(np.asarray(duration, dtype=float), (n_rows,))
    out = np.full(n_rows, np.nan)
    if n_rows == 0:
        return out
    speed = 0.5 * np.abs(c[:, 0] + c[:, 1]) + c[:, 2]
    d0 = np.sqrt(gap_many(game, s) + game.detection_radius**2)
    near = np.nonzero((dur > 0.0) & (
        d0 + speed * dur >= game.detection_radius * (1.0 - _REJECT)))[0]
    if near.size == 0:
        return out
    sn, cn, dn = s[near], c[near], dur[near]
    w = np.abs(cn[:, 1] - cn[:, 0]) / (2.0 * game.half_axle)
    # the finest grid any row needs (as _grid_count, row by row)
    rate = np.maximum(speed[near] / (0.01 * game.detection_radius), w / 0.05)
    n = max(1, math.ceil(float(np.max(dn * rate))))
    g0 = gap_many(game, sn)
    lift = np.maximum(g0, 0.0)  # on the circle, outside by rounding: from the start
    # the grid in chunks of _CHUNK points, stopping once every row has its bracket, so
    # that the memory does not grow with the segment (a 1e6 s arc is fine)
    left = np.arange(near.size)
    g_prev = g0 - lift
    t_prev = np.zeros(near.size)
    for start in range(1, n + 1, _CHUNK):
        if left.size == 0:
            break
        ks = np.arange(start, min(n, start + _CHUNK - 1) + 1)
        times = dn[left, None] * ks / n
        times[:, ks == n] = dn[left, None]
        g = np.empty(times.shape)
        for j in range(ks.size):
            g[:, j] = gap_many(game, propagate_many(game, sn[left], cn[left], times[:, j]))
        g -= lift[left, None]
        before = np.column_stack([g_prev[left], g[:, :-1]])
        t_before = np.column_stack([t_prev[left], times[:, :-1]])
        cross = (before <= 0.0) & (g > 0.0)
        hit = cross.any(axis=1)
        if hit.any():
            rows = left[hit]
            k = np.argmax(cross[hit], axis=1)
            a, b = t_before[hit, k], times[hit, k]
            at_zero = before[hit, k] == 0.0
            root = _refine_many(game, sn[rows], cn[rows], a.copy(), b.copy())
            out[near[rows]] = np.where(at_zero, a, root)
        g_prev[left], t_prev[left] = g[:, -1], times[:, -1]
        left = left[~hit]
    return out


_CHUNK = 4096


def step_many(
    game: Game, states: ArrayLike, controls: ArrayLike, duration: ArrayLike
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`step_one` for N plays: (states (N, 5), elapsed (N,) s, escaped (N,) bool)."""
    s = np.asarray(states, dtype=float)
    hit = escape_many(game, s, controls, duration)
    escaped = ~np.isnan(hit)
    elapsed = np.where(escaped, hit, duration)
    return propagate_many(game, s, controls, elapsed), elapsed, escaped


def exit_on_line_many(
    game: Game, states: ArrayLike, controls: ArrayLike, duration: ArrayLike
) -> np.ndarray:
    """First exit dt (s) of N segments on which the offset p - e moves on a line; NaN if none.

    The vectorised twin of the closed form of :func:`ddr_escape.sim._escape.escape_in_segment`
    (same rule, same roundings): with the robot translating (u1 = u2) or rotating in
    place (u1 = -u2) and the pursuer on a straight line, the offset is d_0 + t w and
    g(t) = |w|² t² + 2 (d_0·w) t + g(0), whose larger root is the exit. A row that
    starts outside within rounding and moves out gives 0.

    Parameters
    ----------
    game : Game
    states : array_like, shape (N, 5)
        Realistic states (m, m, m, m, rad).
    controls : array_like, shape (N, 4)
        (u1, u2, v_p, ψ_p) held in each row, each a translation or a rotation in place.
    duration : float or array_like, shape (N,)
        The segments' lengths, s.
    """
    s = np.asarray(states, dtype=float)
    c = np.asarray(controls, dtype=float)
    dur = np.broadcast_to(np.asarray(duration, dtype=float), (s.shape[0],))
    v = 0.5 * (c[:, 0] + c[:, 1])
    wx = c[:, 2] * np.cos(c[:, 3]) - v * np.cos(s[:, 4])
    wy = c[:, 2] * np.sin(c[:, 3]) - v * np.sin(s[:, 4])
    dx, dy = s[:, 0] - s[:, 2], s[:, 1] - s[:, 3]
    a = wx * wx + wy * wy
    half_b = dx * wx + dy * wy
    g0 = dx**2 + dy**2 - game.detection_radius**2
    disc = half_b * half_b - a * g0
    with np.errstate(invalid="ignore", divide="ignore"):
        root = np.sqrt(disc)
        t_exit = np.where(half_b <= 0, (root - half_b) / a, -g0 / (half_b + root))
    # outside within rounding and moving out, or on a line that never enters the disk:
    # the crossing was at the start
    moving_out = (g0 > 0) & ((half_b > 0) | (disc < 0))
    within = (0.0 <= t_exit) & (t_exit <= dur)
    just_before = (0.0 > t_exit) & (t_exit > -1e-15 * (1.0 + dur))
    out = np.where(within, t_exit, np.where(just_before, 0.0, np.nan))
    out = np.where((disc >= 0.0) | moving_out, out, np.nan)
    out = np.where(moving_out, 0.0, out)
    return np.where((a != 0.0) & (dur > 0.0), out, np.nan)
