"""Closed-loop simulation of the game in realistic space (eq. 1).

:func:`simulate` plays an evader strategy against a pursuer strategy from a
realistic state ``(x_p, y_p, x_e, y_e, θ_e)`` (m, m, m, m, rad) and returns a
:class:`SimulationResult`. Strategies are names or callables
(see :mod:`ddr_escape.sim.strategies`).

**Escape.** The game ends at the first time the reduced distance
sqrt(x² + y²) (eq. 2) reaches r_d on the usable part of the circle,
|y| / r_d > ρ_v (eqs. 4, 7): there the evader can increase the distance
whatever the pursuer does. Reaching r_d on the non-usable part without leaving
the disk does not end the game. One extension of the paper's rule: if a
(non-optimal) pursuer lets the state *cross* the circle outward on the
non-usable part, the evader has left the detection region and the game also
ends there; :attr:`SimulationResult.escape_on_usable_part` is then False. (The
optimal or chasing pursuer never allows this: against them every outward
crossing is on the usable part.) A state that starts outside the disk, or on
its usable part, has escaped at t = 0 (the value is 0 there). The instant is
located by root-finding on the exact motion (bracketed, to about 1e-14 s), or by
the ODE solver's event location (to its tolerance), never rounded to a step.

**Three integrators**, chosen automatically:

* ``"exact"`` (optimal vs optimal, continuous feedback): optimal controls are
  piecewise constant (rotation in place, then full-speed translation; the
  pursuer on one straight line), so the play is a chain of closed-form
  segments. The phase switch comes from :func:`ddr_escape.solution.value.solve`
  (``rotation_time``); the controls are re-evaluated by feedback at each switch,
  and the escape is the root of a quadratic, refined by ``brentq``.
* ``"sampled"`` (any strategies, ``control_period=T``): a sampled-data
  controller with zero-order hold. Controls are evaluated at t = kT and held;
  in between, the motion is exact: with constant wheel speeds the robot moves on
  a circular arc (see :func:`propagate`).
* ``"ode"`` (general callables, continuous feedback): ``scipy.integrate.solve_ivp``
  (DOP853, rtol 1e-11, atol 1e-12) with the escape as a terminal event, restarted
  at the strategies' ``breakpoints``. The local error control resolves the jumps
  of bang-bang feedback (steps shrink to about 1e-10 s around each switch).
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from ..model.dynamics import propagate, realistic_rate
from ..model.frames import realistic_to_reduced, wrap_angle
from ..model.validation import check_real_scalar
from ..solution.feedback import solution_controls
from ..solution.value import Region, solve, value
from .result import SimulationResult
from .strategies import (
    OptimalEvader,
    OptimalPursuer,
    evader_strategy,
    pursuer_strategy,
)

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

    from ..model.parameters import GameParameters as Game

__all__ = ["SimulationResult", "propagate", "simulate"]

TWO_PI = 2.0 * np.pi
def _reduced(state: np.ndarray) -> tuple[float, float]:
    xp, yp, xe, ye, th = state
    dx, dy = xp - xe, yp - ye
    s, c = math.sin(th), math.cos(th)
    return dx * s - dy * c, dx * c + dy * s


def _gap(game: Game, states: np.ndarray) -> np.ndarray:
    """x² + y² - r_d² (m²) of realistic states: < 0 inside the detection disk."""
    states = np.asarray(states, dtype=float)
    d2 = (states[..., 0] - states[..., 2]) ** 2 + (states[..., 1] - states[..., 3]) ** 2
    return d2 - game.detection_radius**2


def _on_usable_part(game: Game, state: np.ndarray) -> bool:
    x, y = _reduced(state)
    return abs(y) > game.rho_v * math.hypot(x, y)


def _escaped_at_start(game: Game, state: np.ndarray) -> bool:
    """Over before it starts: the same rule as ``game.value`` (V = 0), so that states
    within rounding of the non-usable arc are still in play."""
    return not float(value(game, *_reduced(state))) > 0


def _escape_in_segment(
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

    return brentq(f, a, b, xtol=1e-15, rtol=4 * np.finfo(float).eps, maxiter=200)


# ---------------------------------------------------------------------------- validation
def _check_positive(name: str, value: object) -> float:
    out = check_real_scalar(name, value)
    if out <= 0:
        raise ValueError(f"{name} must be finite and > 0, got {out!r}")
    return out


def _check_state(initial_state: object) -> np.ndarray:
    rule = "initial_state must be 5 finite real numbers (xp, yp, xe, ye, theta_e)"
    try:
        arr = np.asarray(initial_state)
    except Exception as exc:
        raise ValueError(rule) from exc
    if arr.dtype.kind not in "iuf" or arr.shape != (5,):
        raise ValueError(f"{rule}, got {initial_state!r}")
    arr = arr.astype(float)
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{rule}, got {initial_state!r}")
    return arr


def _name_of(strategy: object) -> str:
    name = getattr(strategy, "name", None)
    if isinstance(name, str):
        return name
    return getattr(strategy, "__name__", type(strategy).__name__)


def _resolve(game: Game, spec: object, role: str, dispersal: str) -> Callable:
    if isinstance(spec, str):
        if role == "evader":
            return evader_strategy(game, spec, dispersal=dispersal)
        return pursuer_strategy(game, spec, dispersal=dispersal)
    if callable(spec):
        return spec
    raise ValueError(f"{role} must be a strategy name or a callable, got {spec!r}")


class _Controller:
    """Both strategies, with validation and clipping of their outputs."""

    def __init__(self, game: Game, evader: Callable, pursuer: Callable) -> None:
        self.game = game
        self.evader = evader
        self.pursuer = pursuer
        self.evader_name = _name_of(evader)
        self.pursuer_name = _name_of(pursuer)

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
class _Segment:
    t0: float
    state: np.ndarray
    controls: np.ndarray
    duration: float


def _optimal_controls(game: Game, state: np.ndarray, dispersal: str):
    """Optimal controls at a state, and how long they stay constant (s).

    Returns (controls, duration, rotating): during a rotation the duration is the
    remaining rotation time; during the translation, the remaining time to escape.
    """
    x, y = _reduced(state)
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


def _run_exact(game: Game, state0: np.ndarray, max_time: float, dispersal: str):
    segments: list[_Segment] = []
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
            dur = dur * (1.0 + 1e-9) + 1e-12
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
    hit = _escape_in_segment(game, state, controls, dur)
    if hit is not None:
        segments.append(_Segment(t, state, controls, hit))
        return state, t + hit
    segments.append(_Segment(t, state, controls, dur))
    return propagate(game, state, controls, dur), None


def _run_sampled(game: Game, state0: np.ndarray, ctrl: _Controller, max_time: float, period: float):
    segments: list[_Segment] = []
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


def _segment_piece(game: Game, seg: _Segment) -> _Piece:
    def motion(ts, seg=seg):
        return propagate(game, seg.state, seg.controls, np.asarray(ts) - seg.t0)

    return _Piece(seg.t0, seg.t0 + seg.duration, motion, seg.controls)


def _transposed(dense) -> Callable[[np.ndarray], np.ndarray]:
    """A dense-output interpolant as times -> states of shape (n, 5)."""

    def motion(ts):
        return np.asarray(dense(np.asarray(ts, dtype=float))).T

    return motion


# ODE settings: DOP853 with tight tolerances. _CHATTER_STEPS consecutive steps
# spanning less than _CHATTER_SPAN s mean a sliding mode (e.g. the optimal pursuer
# dithering on the dispersal surface against an evader that does not commit to a
# side): the play then goes on for a window of _SLIDE_SAMPLES periods under
# zero-order hold, which follows the Filippov solution to O(period). While the
# sliding lasts (the next ODE stretch chatters again within _CALM_TIME s) the
# period doubles up to _SLIDE_PERIOD_MAX and the window doubles too.
_RTOL = 1e-11
_ATOL = 1e-12
_CHATTER_SPAN = 1e-6
_CHATTER_STEPS = 30
_SLIDE_PERIOD = 1e-5
_SLIDE_PERIOD_MAX = 1e-3
_SLIDE_SAMPLES = 400
_CALM_TIME = 0.1


def _run_ode(game: Game, state0: np.ndarray, ctrl: _Controller, max_time: float):
    """DOP853 between breakpoints with an escape event; returns (pieces, escape, breaks, slides).

    ``slides`` lists (start time, period) in s of the zero-order-hold windows
    used for sliding modes.
    """
    # deferred: scipy.integrate and scipy.optimize are heavy to import
    from scipy.integrate import DOP853
    from scipy.optimize import brentq

    breaks = sorted(
        set(_breakpoints(ctrl.evader, max_time)) | set(_breakpoints(ctrl.pursuer, max_time))
    )
    edges = [*breaks, max_time]
    max_step = 0.05 * game.detection_radius / (game.evader_speed + game.pursuer_speed)
    pieces: list[_Piece] = []
    slides: list[float] = []
    t, state = 0.0, state0
    escape = None
    period = _SLIDE_PERIOD
    window = _SLIDE_SAMPLES * period

    def rhs(tt, y):
        return realistic_rate(game, ctrl(tt, y), y)

    def gap_at(dense, tt):
        return float(_gap(game, dense(tt)))

    while escape is None and t < max_time:
        t_bound = next(e for e in edges if e > t)
        solver = DOP853(rhs, t, state, t_bound, max_step=max_step, rtol=_RTOL, atol=_ATOL)
        recent: deque[float] = deque([t], maxlen=_CHATTER_STEPS + 1)
        t_start = t
        g_old = float(_gap(game, state))
        chatter = False
        while solver.status == "running":
            msg = solver.step()
            if solver.status == "failed":
                raise RuntimeError(f"the ODE integration failed at t = {solver.t!r} s: {msg}")
            t_old, t_new = solver.t_old, solver.t
            dense = solver.dense_output()
            g_new = float(_gap(game, solver.y))
            if g_old <= 0 < g_new:
                root = brentq(lambda tt, d=dense: gap_at(d, tt), t_old, t_new, xtol=1e-15,
                              rtol=4 * np.finfo(float).eps, maxiter=200)
                escape = root
                final = dense(root)
                pieces.append(_Piece(t_old, root, _transposed(dense)))
                state = final
                t = root
                break
            pieces.append(_Piece(t_old, t_new, _transposed(dense)))
            g_old = g_new
            t, state = t_new, solver.y.copy()
            recent.append(t_new)
            if len(recent) > _CHATTER_STEPS and t_new - recent[0] < _CHATTER_SPAN:
                chatter = True
                break
        if not chatter or t - t_start > _CALM_TIME:
            # a normal stretch: the next sliding starts fine again
            period = _SLIDE_PERIOD
            window = _SLIDE_SAMPLES * period
        if escape is None and chatter:
            slides.append((t, period))
            window_end = min(t + window, t_bound)
            while t < window_end and escape is None:
                controls = ctrl(t, state)
                dur = min(period, window_end - t)
                hit = _escape_in_segment(game, state, controls, dur)
                seg = _Segment(t, state, controls, dur if hit is None else hit)
                pieces.append(_segment_piece(game, seg))
                if hit is not None:
                    escape = t + hit
                    state = propagate(game, state, controls, hit)
                    t = escape
                    break
                state = propagate(game, state, controls, dur)
                t += dur
            period = min(2 * period, _SLIDE_PERIOD_MAX)
            window *= 2
    kept = np.asarray([b for b in breaks if b < t])
    return pieces, escape, kept, state, slides


# ---------------------------------------------------------------------------- sampling
def _sample_times(t_end: float, samples: int, extra: np.ndarray) -> np.ndarray:
    grid = np.linspace(0.0, t_end, samples) if t_end > 0 else np.zeros(1)
    times = np.union1d(grid, np.asarray(extra, dtype=float))
    return times[(times >= 0) & (times <= t_end)]


def _phases(game: Game, reduced: np.ndarray, dispersal: str) -> tuple[str, ...]:
    codes = solve(game, reduced[:, 0], reduced[:, 1], dispersal=dispersal).region
    names = {int(r): r.name.lower() for r in Region}
    return tuple(names[int(c)] for c in codes)


def _from_segments(game: Game, segments: list[_Segment], t_end: float, samples: int):
    starts = np.array([s.t0 for s in segments])
    changes = [segments[0].t0] if segments else []
    for prev, seg in zip(segments[:-1], segments[1:], strict=False):
        if not np.allclose(prev.controls, seg.controls, rtol=0.0, atol=1e-9):
            changes.append(seg.t0)
    switch = np.asarray(changes[1:], dtype=float)
    times = _sample_times(t_end, samples, np.append(switch, t_end))
    idx = np.clip(np.searchsorted(starts, times, side="right") - 1, 0, len(segments) - 1)
    states = np.empty((times.size, 5))
    controls = np.empty((times.size, 4))
    for k in np.unique(idx):
        sel = idx == k
        seg = segments[k]
        states[sel] = propagate(game, seg.state, seg.controls, times[sel] - seg.t0)
        controls[sel] = seg.controls
    return times, states, controls, switch


def _default_max_time(game: Game, state0: np.ndarray, dispersal: str) -> float:
    x, y = _reduced(state0)
    v0 = float(solve(game, x, y, dispersal=dispersal).value)
    return 10.0 * v0 + game.detection_radius / (game.evader_speed - game.pursuer_speed)


# ---------------------------------------------------------------------------- public API
def simulate(
    game: Game,
    initial_state: ArrayLike,
    evader: str | Callable = "optimal",
    pursuer: str | Callable = "optimal",
    max_time: float | None = None,
    control_period: float | None = None,
    *,
    samples: int = 400,
    dispersal: str = "upper",
) -> SimulationResult:
    """Play the game in realistic space (eq. 1) until the escape or ``max_time``.

    Parameters
    ----------
    game : Game
    initial_state : array_like, shape (5,)
        (x_p, y_p, x_e, y_e, θ_e): pursuer position (m), evader position (m)
        and heading (rad, counter-clockwise from the world x-axis).
    evader : str or callable, optional
        A name of :data:`~ddr_escape.sim.strategies.EVADER_STRATEGIES`
        ("optimal", "flee", "straight") or a callable ``(t, state) -> (u1, u2)``
        returning wheel speeds in m/s.
    pursuer : str or callable, optional
        A name of :data:`~ddr_escape.sim.strategies.PURSUER_STRATEGIES`
        ("optimal", "chase", "stationary") or a callable
        ``(t, state) -> (speed, heading)``: m/s and world heading in rad.
    max_time : float, optional
        Horizon, s (> 0, finite). Default: 10 V(x_0) + r_d / (V_r - V_d), with V
        the value of the initial reduced state.
    control_period : float, optional
        Zero-order-hold period T, s (> 0, finite): controls are evaluated at
        t = kT and held. None (default) for continuous feedback.
    samples : int, optional
        Number of evenly spaced output samples (>= 2, default 400), to which the
        exact switch and escape instants are added.
    dispersal : {"upper", "lower"}, optional
        Choice of the named optimal strategies on the dispersal surface y = 0.

    Returns
    -------
    SimulationResult

    Raises
    ------
    ValueError
        For an invalid ``initial_state``, ``max_time``, ``control_period``,
        ``samples`` or ``dispersal``; an unknown strategy name (the message
        lists the valid names); or a strategy returning NaN (the message names
        the strategy and the time).

    Notes
    -----
    Controls outside the admissible sets are clipped: wheel speeds to
    [-V_r^max, V_r^max], the pursuer's speed to [0, V_d^max]. With both
    players optimal and continuous feedback the play is integrated exactly
    (escape time equal to ``game.value`` to about 1e-13 s); see the module
    docstring for the escape rule and the other integrators.

    Examples
    --------
    >>> from ddr_escape import Game
    >>> game = Game.paper()
    >>> res = simulate(game, (1.0, 0.5, 0.0, 0.0, 1.2))
    >>> x, y = res.reduced[0]
    >>> abs(res.escape_time - float(game.value(x, y))) < 1e-9
    True
    """
    state0 = _check_state(initial_state)
    if dispersal not in ("upper", "lower"):
        raise ValueError(f"dispersal must be 'upper' or 'lower', got {dispersal!r}")
    if max_time is None:
        max_time = _default_max_time(game, state0, dispersal)
    max_time = _check_positive("max_time", max_time)
    if control_period is not None:
        control_period = _check_positive("control_period", control_period)
    if isinstance(samples, bool) or not isinstance(samples, int | np.integer) or samples < 2:
        raise ValueError(f"samples must be an integer >= 2, got {samples!r}")
    ev = _resolve(game, evader, "evader", dispersal)
    pu = _resolve(game, pursuer, "pursuer", dispersal)
    ctrl = _Controller(game, ev, pu)

    exact = (
        control_period is None
        and isinstance(ev, OptimalEvader)
        and isinstance(pu, OptimalPursuer)
        and ev.game == game
        and pu.game == game
        and ev.dispersal == pu.dispersal
    )
    phase_dispersal = ev.dispersal if isinstance(ev, OptimalEvader) else dispersal
    extra: dict[str, Any] = {}

    if _escaped_at_start(game, state0):
        times = np.zeros(1)
        states = state0[None, :].copy()
        controls = ctrl(0.0, state0)[None, :]
        escape: float | None = 0.0
        switch = np.zeros(0)
        method = "exact" if exact else ("sampled" if control_period else "ode")
    elif exact or control_period is not None:
        if exact:
            segments, escape = _run_exact(game, state0, max_time, ev.dispersal)
            method = "exact"
        else:
            segments, escape = _run_sampled(game, state0, ctrl, max_time, control_period)
            method = "sampled"
        t_end = escape if escape is not None else max_time
        times, states, controls, switch = _from_segments(game, segments, t_end, samples)
    else:
        pieces, escape, switch, final, slides = _run_ode(game, state0, ctrl, max_time)
        extra["sliding_windows"] = slides
        method = "ode"
        t_end = escape if escape is not None else pieces[-1].t1
        times = _sample_times(t_end, samples, np.append(switch, t_end))
        states = np.empty((times.size, 5))
        controls = np.empty((times.size, 4))
        starts = np.array([p.t0 for p in pieces])
        idx = np.clip(np.searchsorted(starts, times, side="right") - 1, 0, len(pieces) - 1)
        for k in np.unique(idx):
            sel = idx == k
            states[sel] = pieces[k].motion(times[sel])
            if pieces[k].controls is not None:
                controls[sel] = pieces[k].controls
            else:
                for j in np.nonzero(sel)[0]:
                    controls[j] = ctrl(float(times[j]), states[j])
        states[0] = state0
        states[-1] = final  # the exact event state
        if escape is not None and times.size > 1:
            controls[-1] = controls[-2]  # the controls in force just before the escape

    xr, yr = realistic_to_reduced(states[:, 0], states[:, 1], states[:, 2], states[:, 3],
                                  states[:, 4])
    reduced = np.column_stack([xr, yr])
    angle = usable = None
    if escape is not None:
        last = states[-1]
        x, y = _reduced(last)
        angle = float(np.mod(math.atan2(x, y), TWO_PI))
        usable = bool(_on_usable_part(game, last))
    return SimulationResult(
        times=times,
        states=states,
        reduced=reduced,
        controls=controls,
        phases=_phases(game, reduced, phase_dispersal),
        escape_time=escape,
        escape_angle=angle,
        escape_on_usable_part=usable,
        switch_times=np.asarray(switch, dtype=float),
        game=game,
        evader=ctrl.evader_name,
        pursuer=ctrl.pursuer_name,
        method=method,
        control_period=control_period,
        max_time=max_time,
        extra=extra,
    )
