"""The simulator's three integrators: exact closed-form segments, sampled data, and ODE.

* :func:`run_exact` chains the closed-form segments of optimal play (rotation in
  place, then full-speed translation; the pursuer on one straight line);
* :func:`run_sampled` holds the controls for each period and moves exactly
  in between (:func:`ddr_escape.model.dynamics.propagate`);
* :func:`run_ode` integrates general feedback with DOP853 and an escape event,
  restarted at the strategies' breakpoints, with a zero-order hold for sliding modes.

Each returns the pieces of motion that :mod:`.simulator` samples into a
:class:`~ddr_escape.sim.result.SimulationResult`. The escape is located on the
exact motion (:func:`escape_in_segment`) or by the solver's event, never rounded
to a step.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..model.dynamics import propagate, realistic_rate
from ..model.frames import wrap_angle
from ..solution.feedback import solution_controls
from ..solution.value import solve, value

__all__ = [
    "Controller",
    "Segment",
    "escape_in_segment",
    "escaped_at_start",
    "name_of",
    "on_usable_part",
    "reduced_of",
    "run_exact",
    "run_ode",
    "run_sampled",
]

if TYPE_CHECKING:
    from ..model.parameters import GameParameters as Game


TWO_PI = 2.0 * np.pi


def reduced_of(state: np.ndarray) -> tuple[float, float]:
    """The reduced state (x, y) of eq. (2), m, of a realistic state (scalar, ``math`` only)."""
    xp, yp, xe, ye, th = state
    dx, dy = xp - xe, yp - ye
    s, c = math.sin(th), math.cos(th)
    return dx * s - dy * c, dx * c + dy * s


def _gap(game: Game, states: np.ndarray) -> np.ndarray:
    """x² + y² - r_d² (m²) of realistic states: < 0 inside the detection disk."""
    states = np.asarray(states, dtype=float)
    d2 = (states[..., 0] - states[..., 2]) ** 2 + (states[..., 1] - states[..., 3]) ** 2
    return d2 - game.detection_radius**2


def on_usable_part(game: Game, state: np.ndarray) -> bool:
    x, y = reduced_of(state)
    return abs(y) > game.rho_v * math.hypot(x, y)


def escaped_at_start(game: Game, state: np.ndarray) -> bool:
    """Over before it starts: the same rule as ``game.value`` (V = 0), so that states
    within rounding of the non-usable arc are still in play."""
    return not float(value(game, *reduced_of(state))) > 0


def escape_in_segment(
    game: Game, state: np.ndarray, controls: np.ndarray, duration: float
) -> float | None:
    """First dt in [0, duration] at which the state leaves the disk, or None.

    The exact motion is sampled finely enough (relative displacement at most
    r_d/100 and turn at most 0.05 rad per interval) that only a grazing chord
    shorter than that could be missed; the first sign change of x² + y² - r_d²
    from <= 0 to > 0 is then located by brentq to about 1e-14 s.
    """
    if duration <= 0:
        return None
    u1, u2, vp, _ = controls
    speed = 0.5 * abs(u1 + u2) + vp
    w = abs(u2 - u1) / (2.0 * game.half_axle)
    h = math.inf
    if speed > 0:
        h = 0.01 * game.detection_radius / speed
    if w > 0:
        h = min(h, 0.05 / w)
    n = 1 if not math.isfinite(h) else max(1, math.ceil(duration / h))
    grid = np.linspace(0.0, duration, n + 1)
    g = _gap(game, propagate(game, state, controls, grid))
    out = np.nonzero((g[:-1] <= 0) & (g[1:] > 0))[0]
    if out.size == 0:
        return None
    k = int(out[0])

    def f(dt: float) -> float:
        return float(_gap(game, propagate(game, state, controls, dt)))

    a, b = float(grid[k]), float(grid[k + 1])
    if g[k] == 0:
        return a
    from scipy.optimize import brentq  # deferred: scipy.optimize is heavy to import

    unit = game.half_axle / game.evader_speed
    return brentq(f, a, b, xtol=1e-15 * unit, rtol=4 * np.finfo(float).eps, maxiter=200)


def name_of(strategy: object) -> str:
    name = getattr(strategy, "name", None)
    if isinstance(name, str):
        return name
    return getattr(strategy, "__name__", type(strategy).__name__)


class Controller:
    """Both strategies, with validation and clipping of their outputs."""

    def __init__(self, game: Game, evader: Callable, pursuer: Callable) -> None:
        self.game = game
        self.evader = evader
        self.pursuer = pursuer
        self.evader_name = name_of(evader)
        self.pursuer_name = name_of(pursuer)

    @staticmethod
    def _pair(out: object, role: str, name: str, t: float) -> tuple[float, float]:
        try:
            a, b = out  # type: ignore[misc]
            a, b = float(a), float(b)
        except (TypeError, ValueError) as exc:
            raise ValueError(
                f"{role} strategy {name!r} must return two real numbers, got {out!r} at t = {t!r} s"
            ) from exc
        if math.isnan(a) or math.isnan(b):
            raise ValueError(f"{role} strategy {name!r} returned a NaN control at t = {t!r} s")
        return a, b

    def __call__(self, t: float, state: np.ndarray) -> np.ndarray:
        g = self.game
        u1, u2 = self._pair(self.evader(t, state), "evader", self.evader_name, t)
        vp, psi = self._pair(self.pursuer(t, state), "pursuer", self.pursuer_name, t)
        if not math.isfinite(psi):
            raise ValueError(
                f"pursuer strategy {self.pursuer_name!r} returned a non-finite heading "
                f"at t = {t!r} s"
            )
        vr = g.evader_speed
        return np.array(
            [
                min(max(u1, -vr), vr),
                min(max(u2, -vr), vr),
                min(max(vp, 0.0), g.pursuer_speed),
                psi % TWO_PI,
            ]
        )


# ---------------------------------------------------------------------------- integrators
@dataclass
class Segment:
    t0: float
    state: np.ndarray
    controls: np.ndarray
    duration: float


def _optimal_controls(game: Game, state: np.ndarray, dispersal: str):
    """Optimal controls at a state, and how long they stay constant (s).

    Returns (controls, duration, rotating): during a rotation the duration is the
    remaining rotation time; during the translation, the remaining time to escape.
    """
    x, y = reduced_of(state)
    sol = solve(game, x, y, dispersal=dispersal)
    if not float(sol.value) > 0:
        return None, 0.0, False  # on the usable part (up to rounding): escaped now
    u1, u2, v1, v2 = (float(c) for c in solution_controls(game, sol, x, y))
    psi = float(wrap_angle(state[4] - v2))
    # solve() already counts a rotation shorter than rounding as over
    rot = float(sol.rotation_time)
    if rot > 0:
        return np.array([u1, u2, v1, psi]), rot, True
    return np.array([u1, u2, v1, psi]), float(sol.translation_time), False


def run_exact(game: Game, state0: np.ndarray, max_time: float, dispersal: str):
    segments: list[Segment] = []
    t, state = 0.0, state0
    escape = None
    for _ in range(64):
        if t >= max_time:
            break
        controls, dur, rotating = _optimal_controls(game, state, dispersal)
        if controls is None:
            escape = t
            break
        if not rotating:
            # the escape lies at the end of the translation, up to rounding
            dur = dur * (1.0 + 1e-9) + 1e-12 * game.half_axle / game.evader_speed
        dur = min(dur, max_time - t)
        state, escape = _advance(game, segments, t, state, controls, dur)
        if escape is not None:
            break
        t += dur
    return segments, escape


def _advance(game: Game, segments: list, t: float, state: np.ndarray, controls, dur: float):
    """Hold ``controls`` for ``dur`` s from (t, state): append the segment, stop at an escape.

    Returns (state at the end of the segment, escape time or None).
    """
    hit = escape_in_segment(game, state, controls, dur)
    if hit is not None:
        segments.append(Segment(t, state, controls, hit))
        return state, t + hit
    segments.append(Segment(t, state, controls, dur))
    return propagate(game, state, controls, dur), None


def run_sampled(game: Game, state0: np.ndarray, ctrl: Controller, max_time: float, period: float):
    segments: list[Segment] = []
    state = state0
    escape = None
    k = 0
    while True:
        t = k * period
        if t >= max_time:
            break
        controls = ctrl(t, state)
        state, escape = _advance(game, segments, t, state, controls, min(period, max_time - t))
        if escape is not None:
            break
        k += 1
    return segments, escape


def _breakpoints(strategy: object, max_time: float) -> list[float]:
    bp = getattr(strategy, "breakpoints", None)
    if bp is None:
        return []
    arr = np.asarray(bp, dtype=float).ravel()
    return [float(v) for v in arr if 0 < v < max_time]


@dataclass
class _Piece:
    """A stretch of the play: [t0, t1] and the exact or interpolated motion on it."""

    t0: float
    t1: float
    motion: Callable[[np.ndarray], np.ndarray]  # times (s) -> states (n, 5)
    controls: np.ndarray | None = None  # held controls (ZOH pieces), None for ODE pieces


def _segment_piece(game: Game, seg: Segment) -> _Piece:
    def motion(ts, seg=seg):
        return propagate(game, seg.state, seg.controls, np.asarray(ts) - seg.t0)

    return _Piece(seg.t0, seg.t0 + seg.duration, motion, seg.controls)


def _transposed(dense) -> Callable[[np.ndarray], np.ndarray]:
    """A dense-output interpolant as times -> states of shape (n, 5)."""

    def motion(ts):
        return np.asarray(dense(np.asarray(ts, dtype=float))).T

    return motion


# ODE settings: DOP853 with tight tolerances. Every time and length below is in the
# game's own units, b/V_r and b (times are multiplied by the time unit, positions'
# absolute tolerance by b), so that a play and its rescaled copy take the same steps.
# _CHATTER_STEPS consecutive steps spanning less than _CHATTER_SPAN mean a sliding
# mode (e.g. the optimal pursuer dithering on the dispersal surface against an evader
# that does not commit to a side): the play then goes on for a window of
# _SLIDE_SAMPLES periods under zero-order hold, which follows the Filippov solution to
# O(period). While the sliding lasts (the next ODE stretch chatters again within
# _CALM_TIME) the period doubles up to _SLIDE_PERIOD_MAX and the window doubles too.
# A step across which a control jumps by more than _JUMP of its range (a bang-bang
# switch, seen at the step's end or at the _INSIDE fractions of it) is redone with
# steps 16 times shorter, down to _JUMP_STEP, so that no step straddles a switch: the
# solver's error estimate does not see a jump that falls between its stages. Steps are
# at most _MAX_STEP time units (and 5 % of the time to cross the disk), so that a whole
# rotation of the evader cannot hide between the points that are looked at. Every
# stretch starts with a step of _FIRST_STEP time units.
_RTOL = 1e-11
_ATOL = 1e-12
_CHATTER_SPAN = 1e-6
_CHATTER_STEPS = 30
_SLIDE_PERIOD = 1e-5
_SLIDE_PERIOD_MAX = 1e-3
_SLIDE_SAMPLES = 400
_CALM_TIME = 0.1
_JUMP = 0.25
_JUMP_STEP = 1e-11
_JUMP_REFINE = 16.0
_FIRST_STEP = 1e-4
_MAX_STEP = 1.0
_INSIDE = np.array([0.25, 0.5, 0.75])


def _first_step(unit: float, room: float) -> float:
    """The solver's first step: _FIRST_STEP time units (scipy's own guess is not scale-free)."""
    return min(_FIRST_STEP * unit, room)


def _jumped(game: Game, before: np.ndarray, after: np.ndarray) -> bool:
    """Whether a control changed by more than _JUMP of its range between two evaluations."""
    vr = game.evader_speed
    if abs(after[0] - before[0]) > 2 * _JUMP * vr or abs(after[1] - before[1]) > 2 * _JUMP * vr:
        return True
    if game.pursuer_speed > 0 and abs(after[2] - before[2]) > _JUMP * game.pursuer_speed:
        return True
    turn = abs(math.remainder(after[3] - before[3], TWO_PI))
    return after[2] > 0 and before[2] > 0 and turn > _JUMP * math.pi


def run_ode(game: Game, state0: np.ndarray, ctrl: Controller, max_time: float):
    """DOP853 between breakpoints with an escape event; returns (pieces, escape, breaks, slides).

    ``slides`` lists (start time, period) in s of the zero-order-hold windows
    used for sliding modes.
    """
    from scipy.integrate import DOP853  # deferred: scipy.integrate is heavy to import
    from scipy.optimize import brentq  # deferred: scipy.optimize is heavy to import

    unit = game.half_axle / game.evader_speed  # the game's time unit b/V_r, s
    atol = _ATOL * np.array([game.half_axle] * 4 + [1.0])  # m, m, m, m, rad
    breaks = sorted(
        set(_breakpoints(ctrl.evader, max_time)) | set(_breakpoints(ctrl.pursuer, max_time))
    )
    edges = [*breaks, max_time]
    max_step = min(
        0.05 * game.detection_radius / (game.evader_speed + game.pursuer_speed),
        _MAX_STEP * unit,
    )
    pieces: list[_Piece] = []
    slides: list[float] = []
    t, state = 0.0, state0
    escape = None
    period = _SLIDE_PERIOD * unit
    window = _SLIDE_SAMPLES * period

    def rhs(tt, y):
        return realistic_rate(game, ctrl(tt, y), y)

    def gap_at(dense, tt):
        return float(_gap(game, dense(tt)))

    while escape is None and t < max_time:
        t_bound = next(e for e in edges if e > t)
        step = max_step
        solver = DOP853(rhs, t, state, t_bound, max_step=step, rtol=_RTOL, atol=atol,
                        first_step=_first_step(unit, t_bound - t))
        recent: deque[float] = deque([t], maxlen=_CHATTER_STEPS + 1)
        t_start = t
        g_old = float(_gap(game, state))
        c_old = ctrl(t, state)
        chatter = False
        while solver.status == "running":
            msg = solver.step()
            if solver.status == "failed":
                raise RuntimeError(f"the ODE integration failed at t = {solver.t!r} s: {msg}")
            t_old, t_new = solver.t_old, solver.t
            c_new = ctrl(t_new, solver.y)
            jump = _jumped(game, c_old, c_new)
            if not jump and t_new - t_old > _JUMP_STEP * unit:
                # a switch and a switch back inside one step: look inside it too
                dense = solver.dense_output()
                jump = any(
                    _jumped(game, c_old, ctrl(tt, dense(tt)))
                    for tt in t_old + (t_new - t_old) * _INSIDE
                )
            if jump and t_new - t_old > _JUMP_STEP * unit:
                # a switch inside the step: redo it with shorter steps, down to _JUMP_STEP
                step = (t_new - t_old) / _JUMP_REFINE
                solver = DOP853(rhs, t_old, state, t_bound, max_step=step,
                                first_step=min(step, t_bound - t_old), rtol=_RTOL, atol=atol)
                continue
            dense = solver.dense_output()
            y_new = solver.y.copy()
            if jump and step < max_step and t_new < t_bound:
                # across the switch in a step of at most _JUMP_STEP: back to full-length steps
                step = max_step
                solver = DOP853(rhs, t_new, y_new, t_bound, max_step=step, rtol=_RTOL, atol=atol,
                                first_step=_first_step(unit, t_bound - t_new))
            c_old = c_new
            g_new = float(_gap(game, y_new))
            if g_old <= 0 < g_new:
                root = brentq(lambda tt, d=dense: gap_at(d, tt), t_old, t_new,
                              xtol=1e-15 * unit, rtol=4 * np.finfo(float).eps, maxiter=200)
                escape = root
                final = dense(root)
                pieces.append(_Piece(t_old, root, _transposed(dense)))
                state = final
                t = root
                break
            pieces.append(_Piece(t_old, t_new, _transposed(dense)))
            g_old = g_new
            t, state = t_new, y_new
            recent.append(t_new)
            if len(recent) > _CHATTER_STEPS and t_new - recent[0] < _CHATTER_SPAN * unit:
                chatter = True
                break
        if not chatter or t - t_start > _CALM_TIME * unit:
            # a normal stretch: the next sliding starts fine again
            period = _SLIDE_PERIOD * unit
            window = _SLIDE_SAMPLES * period
        if escape is None and chatter:
            slides.append((t, period))
            window_end = min(t + window, t_bound)
            while t < window_end and escape is None:
                controls = ctrl(t, state)
                dur = min(period, window_end - t)
                hit = escape_in_segment(game, state, controls, dur)
                seg = Segment(t, state, controls, dur if hit is None else hit)
                pieces.append(_segment_piece(game, seg))
                if hit is not None:
                    escape = t + hit
                    state = propagate(game, state, controls, hit)
                    t = escape
                    break
                state = propagate(game, state, controls, dur)
                t += dur
            period = min(2 * period, _SLIDE_PERIOD_MAX * unit)
            window *= 2
    kept = np.asarray([b for b in breaks if b < t])
    return pieces, escape, kept, state, slides
