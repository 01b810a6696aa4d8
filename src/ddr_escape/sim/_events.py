"""The continuous-time engine's events: control switches, sliding modes, and the escape.

The controls of a play are smooth between *switches* (the bang-bang jumps of the
optimal feedback on its surfaces, of ``straight`` at y = 0, of a user's relay, the
time breakpoints of open-loop strategies). A Runge-Kutta step across a switch is
wrong to O(h) whatever its order, and its error estimate need not see it. So:

1. **Detection.** A step *contains a switch* when the controls at two neighbouring stages
   (the start of the step first; seven stages for Dormand-Prince, three for Radau) differ by
   more than :data:`JUMP` of their range: a wheel speed by JUMP 2 V_r, the pursuer's
   velocity vector by JUMP V_d (:func:`change` above 1).
   Breakpoints are hit exactly instead (the step ends there). Controls that change
   smoothly move by O(h) in a step: each switch-free step limits the next one so that
   they move by at most :data:`SMOOTH_SHARE` of the threshold (:func:`smooth_cap`), and
   a smooth change is never taken for a switch (a false alarm would cost a location).
2. **Location.** From a step that contains a switch and passes the error test, or that
   fails it and crosses a declared surface or jumps once and cleanly (:func:`clean_jump`),
   the step length is bisected (on a declared
   surface, one play's bracket is narrowed by regula falsi on σ instead): a trial step that
   contains no switch
   moves the lower end of the bracket, one that does the upper end, down to
   :data:`LOCATE_TOL` time units. The play then advances by the last switch-free
   trial (its own accurate step) and crosses the remaining sliver of the bracket at
   the controls in force (an error of the sliver's length times the jump, about
   1e-12 of the game's unit). The switch instant is exact to that tolerance, so
   every transversal crossing of a switching surface is integrated to the
   integrator's own accuracy: this is exact event handling (the convergence proof is
   in docs/game.md, "The play engine").
3. **Sliding modes.** Where the fields on both sides push the state into the
   surface, the crossings come back at once: :data:`ZENO_COUNT` switches within
   :data:`ZENO_GAP` time units of each other. The play is then on the surface, and
   Filippov's solution is the one on which the sampled plays converge: the engine
   follows a sliding mode on a surface that a strategy declares by Filippov's rule
   (:mod:`._flow`). On any other surface it falls back on zero-order hold at the short
   period :data:`HOLD_PERIOD` (exact arcs between samples, :mod:`._arcs`) for
   :data:`HOLD_STEPS` periods, then tries the Runge-Kutta step again (the period
   doubling, up to :data:`HOLD_GROWTH` times, while the sliding lasts). The hold's
   error is O(period) (Filippov 1988, Ch. 2).
4. **Escape.** The gap g = x² + y² - r_d² is looked at the end of each step and at
   three points of the step's continuous extension; a sign change from <= 0 to > 0
   brackets the escape, which is then refined by Newton's method on that extension
   (:func:`escape_in_step`), inside the bracket: no strategy is called again.

All thresholds are in the game's units (b and b/V_r), so a rescaled play takes the
same steps.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from ..model._policy import STIFF_RATIO_8
from ._continuous import dense_poly, dense_poly_rate

if TYPE_CHECKING:
    from ..model._parameters import GameParameters as Game

__all__ = [
    "HOLD_GROWTH",
    "HOLD_PERIOD",
    "HOLD_STEPS",
    "CLEAN",
    "EXTEND",
    "JUMP",
    "KINK_GAP",
    "KINK_STEP",
    "LOCATE_TOL",
    "ZENO_COUNT",
    "SMOOTH_SHARE",
    "ZENO_GAP",
    "change",
    "change_one",
    "clean_jump",
    "clean_jump_one",
    "escape_in_step",
    "gap",
    "band_stiff",
    "kink_caps",
    "kink_time",
    "smooth_cap",
    "smooth_cap_one",
]

JUMP = 0.25
"""A control moved by more than this fraction of its range between two stages: a switch."""
LOCATE_TOL = 1e-12
"""Switches are located to this many time units b/V_r."""
CLEAN = 0.25
"""A jump between one pair of neighbouring stages, the controls moving by at most this
fraction of the threshold between the others, is a clean switch (:func:`clean_jump`)."""
EXTEND = 0.125
"""A switch bracketed within this fraction of the last switch-free trial step beyond that
step's end is located on the step's continuous extension, extended past its end (the
compiled loop, :mod:`._flow_kernels`): one evaluation of the strategies per bisection
instead of a step."""
ZENO_COUNT = 6
"""This many switches, each within ZENO_GAP of the one before, are a sliding mode."""
ZENO_GAP = 1e-6
"""Time units b/V_r between switches that count toward ZENO_COUNT."""
HOLD_PERIOD = 2e-5
"""Time units b/V_r: the zero-order-hold period that follows a sliding mode."""
HOLD_STEPS = 500
"""Periods of hold per sliding window, after which the Runge-Kutta step is tried again."""
HOLD_GROWTH = 64
"""A sliding mode that resumes right after its window gets twice the period and twice the
window, up to this factor (a long sliding mode costs O(log) windows; its error grows to
O(64 periods))."""
SMOOTH_SHARE = 0.8
"""A switch-free step limits the next one so that smooth controls move by at most this
share of the switch threshold (:func:`smooth_cap`)."""
_INSIDE = np.array([0.25, 0.5, 0.75])
_NEWTON = 30  # Newton's iterations on the extension (cheap: no strategy calls)


def gap(game: Game, z: np.ndarray) -> np.ndarray:
    """x² + y² - r_d² (m²) of reduced coordinates z (M, 5): < 0 inside the disk."""
    return z[:, 0] * z[:, 0] + z[:, 1] * z[:, 1] - game.detection_radius ** 2


def change(game: Game, before: np.ndarray, stages: list[np.ndarray]) -> np.ndarray:
    """How far (M,) the controls moved between neighbouring stages of steps, in thresholds.

    ``before`` (M, 4) are the controls at the steps' start and ``stages`` those at their
    stages, in the order of the stages' times (which both steps' nodes are). The largest,
    over neighbouring pairs (the start and the first stage included), of a wheel speed's
    move over :data:`JUMP` of its range (2 V_r) and of the pursuer's velocity vector's move
    over :data:`JUMP` of V_d (so that a heading that turns while the speed is nearly 0, as
    a Filippov combination's can, is no switch). Above 1 the step contains a switch. A
    jump shows whole between the two stages on either side of it; a smooth change is
    spread over the step, so that between neighbours it is about half its move over the
    step at most (the widest gap between nodes, 0.3 to 0.8 of the step for Dormand-Prince,
    0.16 to 0.64 for Radau IIA).
    """
    vr, vd = game.evader_speed, game.pursuer_speed
    c = np.stack(stages)
    p = np.concatenate([before[None], c[:-1]])
    out = np.max(np.abs(c[..., :2] - p[..., :2]), axis=(0, 2)) / (2 * JUMP * vr)
    if vd > 0:
        dvx = c[..., 2] * np.cos(c[..., 3]) - p[..., 2] * np.cos(p[..., 3])
        dvy = c[..., 2] * np.sin(c[..., 3]) - p[..., 2] * np.sin(p[..., 3])
        out = np.maximum(out, np.sqrt(np.max(dvx * dvx + dvy * dvy, axis=0)) / (JUMP * vd))
    return out


def change_one(game: Game, before, stages) -> float:
    """:func:`change` for one play, in floats (the same rule)."""
    vr2, vd = 2 * JUMP * game.evader_speed, JUMP * game.pursuer_speed
    p0, p1 = before[0], before[1]
    bx, by = before[2] * math.cos(before[3]), before[2] * math.sin(before[3])
    worst = 0.0
    for c in stages:
        worst = max(worst, abs(c[0] - p0) / vr2, abs(c[1] - p1) / vr2)
        p0, p1 = c[0], c[1]
        if vd > 0:
            cx, cy = c[2] * math.cos(c[3]), c[2] * math.sin(c[3])
            dvx, dvy = cx - bx, cy - by
            worst = max(worst, math.sqrt(dvx * dvx + dvy * dvy) / vd)
            bx, by = cx, cy
    return worst


def _pair_moves(game: Game, before: np.ndarray, stages: list[np.ndarray]) -> np.ndarray:
    """The controls' move (6, M) between each pair of neighbouring stages, in thresholds."""
    vr, vd = game.evader_speed, game.pursuer_speed
    c = np.stack(stages)
    p = np.concatenate([before[None], c[:-1]])
    out = np.max(np.abs(c[..., :2] - p[..., :2]), axis=2) / (2 * JUMP * vr)
    if vd > 0:
        dvx = c[..., 2] * np.cos(c[..., 3]) - p[..., 2] * np.cos(p[..., 3])
        dvy = c[..., 2] * np.sin(c[..., 3]) - p[..., 2] * np.sin(p[..., 3])
        out = np.maximum(out, np.sqrt(dvx * dvx + dvy * dvy) / (JUMP * vd))
    return out


def clean_jump(game: Game, before: np.ndarray, stages: list[np.ndarray]) -> np.ndarray:
    """Whether the steps' controls jump once (M,) bools: between one pair of neighbouring
    stages by more than a threshold (:func:`change`), and between every other pair by at
    most :data:`CLEAN` of it. Such a jump is a switch even where the step fails the error
    test (the error is the jump's): it is located, not left to the step's rejections
    (which would close in on it a factor 5 at a time, two trials a factor)."""
    d = _pair_moves(game, before, stages)
    big = d > 1.0
    return (big.sum(axis=0) == 1) & (np.max(np.where(big, 0.0, d), axis=0) <= CLEAN)


def clean_jump_one(game: Game, before, stages) -> bool:
    """:func:`clean_jump` for one play, in floats (the same rule)."""
    vr2, vd = 2 * JUMP * game.evader_speed, JUMP * game.pursuer_speed
    p0, p1 = before[0], before[1]
    bx, by = before[2] * math.cos(before[3]), before[2] * math.sin(before[3])
    big, rest = 0, 0.0
    for c in stages:
        d = max(abs(c[0] - p0), abs(c[1] - p1)) / vr2
        p0, p1 = c[0], c[1]
        if vd > 0:
            cx, cy = c[2] * math.cos(c[3]), c[2] * math.sin(c[3])
            d = max(d, math.sqrt((cx - bx) ** 2 + (cy - by) ** 2) / vd)
            bx, by = cx, cy
        if d > 1.0:
            big += 1
        else:
            rest = max(rest, d)
    return big == 1 and rest <= CLEAN


def smooth_cap(h: np.ndarray, moved: np.ndarray) -> np.ndarray:
    """The next step's longest length after a switch-free step of length h that moved
    the controls by ``moved`` thresholds (:func:`change`): :data:`SMOOTH_SHARE` / moved
    of it, so that controls that change smoothly (a pursuer's heading that turns with
    the robot) never reach the threshold and are never taken for a switch."""
    with np.errstate(divide="ignore"):
        return np.where(moved > 0, h * (SMOOTH_SHARE / moved), np.inf)


def smooth_cap_one(h: float, moved: float) -> float:
    """:func:`smooth_cap` for one play, in floats (the same rule)."""
    return h * (SMOOTH_SHARE / moved) if moved > 0 else math.inf


KINK_GAP = 1e-8
"""Time units b/V_r: a kink of the evader's feedback nearer than this is stepped across
(:func:`kink_time`)."""
KINK_STEP = 0.05
"""Of the band's time scale b band / V_r: the step after one cut at a kink, if the cut
left less than half of it to the kink (the step across the edge, into the band's fast
decay: otherwise twice what it left, or as the error test chooses if less), not grown
from the cut's (:func:`kink_time`)."""


def kink_caps(band: float, unit: float, z: np.ndarray, f: np.ndarray,
              rows: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """:func:`kink_time` of M plays at reduced z (M, 5) with rates f (M, 5), for those
    where ``rows`` (M,) is true (inf and 0 elsewhere, and everywhere if ``band`` is 0)."""
    out = np.full(z.shape[0], np.inf)
    left = np.zeros(z.shape[0])
    if band > 0:
        for i in np.nonzero(rows)[0]:
            out[i], left[i] = kink_time(band, unit, float(z[i, 0]), float(z[i, 1]),
                                        float(f[i, 0]), float(f[i, 1]), float(f[i, 2]))
    return out, left


def kink_time(band: float, unit: float, x: float, y: float, fx: float, fy: float,
              ft: float) -> tuple[float, float]:
    """The step (s) to just short of the edge of ``flee``'s steering band, or inf.

    The heading error of the ``flee`` evader (:class:`~ddr_escape.sim._strategies.FleeEvader`) is
    e = atan2(x, -y) in the reduced frame; its feedback is continuous across
    |e| = ``band`` (rad) but its derivative jumps there, so a step across the edge errs
    by O(h²) of the jump, and the error test rejects it again and again. The step is
    cut instead short of the edge, at the earliest time |e| can reach it from its
    distance d and rate ė = ω_p - θ̇ at the step's start (``fx``, ``fy``, ``ft``: the
    reduced rate, m/s and rad/s; ω_p = (r × v) / r² the centre's angular rate about the
    robot, v = (ẋ - θ̇ y, ẏ + θ̇ x) its relative velocity): outside the band θ̇ is
    constant, so ë = ω̇_p, at most |a| / r + 2 |v| |ω_p| / r, the centre's acceleration
    |a| unknown (taken as |v|² / 2r); with twice that bound, B = 2 |v| (4 |ω_p| + |v| / r)
    / r, the cut is the root of d = |ė| t + B t² / 2, τ = d / |ė| on the linear
    prediction if B = 0 (a turn in place before a still centre: exact). The next step
    cuts again, from nearer. Inside the band the turn θ̇ = e / (``unit`` band) (``unit``
    = b / V_r, s) pulls e toward e* = ω_p ``unit`` band at the rate 1 / (unit band): the
    edge comes near only where |e*| does, so there is no cut while |e*| < band / 2 (the
    steps of a straight run stay long; a step that crosses anyway is only one the error
    test rejects); past that the same cut (the pull only slows |e| down). An edge
    nearer than :data:`KINK_GAP` units is crossed by the step (an error of the jump
    times its square, far below the tolerance), and so is one receding. Returns the cut
    and τ - cut (s).
    """
    r2 = x * x + y * y
    if not r2 > 0:
        return math.inf, 0.0
    e = math.atan2(x, -y)
    vx = fx - ft * y
    vy = fy + ft * x
    wp = (-y * vx + x * vy) / r2
    de = wp - ft
    if e < 0:
        e, de, wp = -e, -de, -wp  # |e| and its rate
    d = e - band
    if d > 0:
        tau = d / -de if de < 0 else math.inf  # outside, closing in
    elif abs(wp) * unit < 0.5:  # inside, the pull's e* well inside (above)
        tau = math.inf
    else:
        tau = -d / de if de > 0 else math.inf  # inside, heading out
    if not (tau > KINK_GAP * unit and tau < math.inf):
        return math.inf, 0.0
    r = math.sqrt(r2)
    v = math.hypot(vx, vy)
    s = tau * v * (4.0 * abs(wp) + v / r) / (r * abs(de))
    cut = 2.0 * tau / (1.0 + math.sqrt(1.0 + 4.0 * s))
    return cut, tau - cut


def band_stiff(band: float, unit: float, x: float, y: float, h: float) -> bool:
    """True if a ``flee`` play inside its steering band, at (x, y) (m), whose next explicit
    step is ``h`` (s), is to take the implicit step from now on.

    Inside the band the turn ω = (V_r / b) e / ``band`` pulls the heading error e to its
    rest at the rate λ = 1 / (``unit`` band) (``unit`` = b / V_r, s): a known stiff mode.
    Where h λ exceeds STIFF_RATIO_8 (the 8th-order step's stiffness bound) the explicit
    step would be held at its stability bound, which the stiffness test of
    :mod:`._stiff` learns only after STIFF_STEPS such steps and their rejected trials; the
    play turns stiff at once instead (the way back is the test's own).
    """
    return (abs(math.atan2(x, -y)) < band and x * x + y * y > 0
            and h > STIFF_RATIO_8 * unit * band)


def escape_in_step(game: Game, t: np.ndarray, z0: np.ndarray, z1: np.ndarray, q: np.ndarray,
                   h: np.ndarray, w: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """The escape inside accepted steps: (dt (M,) s from t, or NaN; state z at the escape).

    ``z0``, ``z1`` (M, 5) are the steps' ends, ``q`` (M, 4, 5) the coefficients of their
    continuous extensions (:func:`._continuous.dense_poly`: a Dormand-Prince step's or a
    Radau step's) and ``h`` (M,) their lengths. The gap g = x² + y² - r_d² is read at the
    step's end and at three fractions (1/4, 1/2, 3/4) of its continuous extension; the
    first bracket of a change from <= 0 to > 0 is refined by Newton's method on g along
    the extension (its slope from the extension's rate), falling back on bisection outside
    the bracket. No strategy is called: the extension is the step's own polynomial.
    ``w`` (M,) the rate ω0 of the steps' turning frame (Lawson's step,
    :mod:`._continuous`; None or 0 for none): the polynomial is the state in that frame,
    whose |(x, y)| is the actual one, so g and its slope are read on the polynomial and
    only the state at the escape is turned.
    A row that starts outside within rounding and moves out escapes at dt = 0.
    """
    m = z0.shape[0]
    dt = np.full(m, np.nan)
    g0 = gap(game, z0)
    g1 = gap(game, z1)
    # |d/dt (x, y)| <= V_r + V_d: a step that ends and starts well inside cannot get out
    rd = game.detection_radius
    reach = 0.5 * h * (game.evader_speed + game.pursuer_speed)
    near = np.sqrt(np.maximum(np.maximum(g0, g1) + rd * rd, 0.0)) + reach >= rd
    if not near.any():
        return dt, z1
    fr = np.concatenate([_INSIDE, [1.0]])
    gs = np.empty((m, fr.size))
    for j, f in enumerate(_INSIDE):
        gs[:, j] = gap(game, dense_poly(z0, q, h, np.full(m, f)))
    gs[:, -1] = g1
    prev = np.column_stack([g0, gs[:, :-1]])
    cross = (prev <= 0.0) & (gs > 0.0) & near[:, None]
    outward_at_start = (g0 > 0.0) & (gs[:, 0] > g0)
    zesc = z1.copy()
    dt[outward_at_start] = 0.0
    zesc[outward_at_start] = z0[outward_at_start]
    rows = np.nonzero(cross.any(axis=1) & ~outward_at_start)[0]
    if rows.size == 0:
        return dt, zesc
    kk = np.argmax(cross[rows], axis=1)
    lo = np.where(kk > 0, fr[np.maximum(kk - 1, 0)], 0.0)  # fractions of the step
    hi = fr[kk]
    zr, qr, hr, tr = z0[rows], q[rows], h[rows], t[rows]
    # start from the secant of g on the bracket's ends
    glo = np.where(kk > 0, prev[rows, kk], g0[rows])
    ghi = gs[rows, kk]
    th = lo + (hi - lo) * (-glo) / (ghi - glo)
    unit = game.half_axle / game.evader_speed
    for _ in range(_NEWTON):
        zt = dense_poly(zr, qr, hr, th)
        ft = dense_poly_rate(qr, th)
        g = gap(game, zt)
        slope = 2.0 * hr * (zt[:, 0] * ft[:, 0] + zt[:, 1] * ft[:, 1])
        lo = np.where(g <= 0.0, th, lo)
        hi = np.where(g > 0.0, th, hi)
        with np.errstate(divide="ignore", invalid="ignore"):
            new = th - g / slope
        # Newton's step where it stays in the bracket (its ends included: at the root
        # the step is 0 and th is an end), else bisection
        new = np.where((new >= lo) & (new <= hi), new, 0.5 * (lo + hi))
        # to rounding: g is known to a few ulps of r_d², the time to about 1e-15 of itself
        tol = 2e-15 * np.maximum(tr + th * hr, unit)
        done = (np.abs(new - th) * hr <= tol) | ((hi - lo) * hr <= tol)
        th = new
        if done.all():
            break
    dt[rows] = th * hr
    zesc[rows] = dense_poly(zr, qr, hr, th, None if w is None else w[rows])
    return dt, zesc
