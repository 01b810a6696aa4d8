"""Closed-loop simulation of the game in realistic space (eq. 1): one play, sampled.

:func:`simulate` plays an evader strategy against a pursuer strategy from a
realistic state ``(x_p, y_p, x_e, y_e, θ_e)`` (m, m, m, m, rad) and returns a
:class:`SimulationResult`. Strategies are names, :class:`~ddr_escape.sim.Strategy`
objects or callables (see :mod:`ddr_escape.sim._strategies`).

**Escape.** The game ends at the first time the reduced distance
sqrt(x² + y²) (eq. 2) reaches r_d on the usable part of the circle,
|y| / r_d > ρ_v (eqs. 4, 7): there the evader can increase the distance
whatever the pursuer does. Reaching r_d on the non-usable part without leaving
the disk does not end the game. One extension of the paper's rule: if a
(non-optimal) pursuer lets the state *cross* the circle outward on the
non-usable part, the evader has left the detection region and the game also
ends there; ``SimulationResult.escape_on_usable_part`` is then False. A state that
starts outside the disk, or on its usable part, has escaped at t = 0 (the value is
0 there). The instant is located on the exact motion (:mod:`._arcs`, :mod:`._events`),
never rounded to a step.

**The play** is the play engine's (:func:`ddr_escape.sim.play`, one play of
the N it can run), with one of its three methods, chosen automatically:
``"exact"`` (optimal against optimal, continuous feedback: closed-form segments),
``"sampled"`` (``control_period=T``: zero-order hold, exact arcs in between) and
``"continuous"`` (any other strategies in continuous time: an adaptive Runge-Kutta
step with switches located exactly and sliding modes followed by Filippov's rule;
docs/game.md, "The play engine"). This module samples the engine's record of the
play into the result.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np

from ..model._constants import TWO_PI
from ..model._controls import check_dispersal
from ..model._dynamics import propagate
from ..model._frames import realistic_to_reduced, reduced_one
from ..model._policy import MAX_PLAY_STEPS, MAX_SAMPLES, MIN_CONTROL_PERIOD
from ..model._validation import check_real_scalar
from ..solution._value import Region, solve
from . import _engine as engine
from . import _escape as escape_rule
from ._continuous import realistic_rows
from ._flow import MAX_MOVE
from ._pair import Pair
from ._result import SimulationResult
from ._turning import hermite

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

    from ..model._parameters import GameParameters as Game

__all__ = ["SimulationResult", "propagate", "simulate"]


# ---------------------------------------------------------------------------- validation
def _check_period(game: Game, value: object) -> float:
    """A control period (s): finite, > 0 and at least MIN_CONTROL_PERIOD b/V_r."""
    period = _check_positive("control_period", value)
    least = MIN_CONTROL_PERIOD * game.half_axle / game.evader_speed
    if period < least:
        raise ValueError(
            f"control_period must be at least {least:.6g} s ({MIN_CONTROL_PERIOD:g} b/V_r; "
            f"ddr_escape.model._policy.MIN_CONTROL_PERIOD), got {value!r}")
    return period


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
    with np.errstate(over="ignore"):
        gap = np.hypot(arr[0] - arr[2], arr[1] - arr[3])
    if not np.isfinite(gap):
        raise ValueError(
            "initial_state: the distance between the pursuer and the evader must be a finite "
            f"float, got {initial_state!r}"
        )
    return arr


# ---------------------------------------------------------------------------- sampling
def _sample_times(t_end: float, samples: int, extra: np.ndarray) -> np.ndarray:
    grid = np.linspace(0.0, t_end, samples) if t_end > 0 else np.zeros(1)
    times = np.union1d(grid, np.asarray(extra, dtype=float))
    return times[(times >= 0) & (times <= t_end)]


def _regions(game: Game, reduced: np.ndarray, dispersal: str) -> tuple[str, ...]:
    """The optimal partition's region of each reduced state (where the state is)."""
    codes = solve(game, reduced[:, 0], reduced[:, 1], dispersal=dispersal).region
    names = {int(r): r.name.lower() for r in Region}
    return tuple(names[int(c)] for c in codes)


def _phases(game: Game, controls: np.ndarray, escaped_at_start: bool) -> tuple[str, ...]:
    """What the evader does from each sample on, read off the applied wheel speeds.

    u1 = u2 != 0 is a translation, u1 = -u2 != 0 a rotation in place, both 0 a stop,
    anything else an arc ("turning"); equalities to 1e-9 V_r (see ``_result.PHASES``).
    """
    if escaped_at_start:
        return ("escaped",) * controls.shape[0]
    tol = 1e-9 * game.evader_speed
    u1, u2 = controls[:, 0], controls[:, 1]
    still = np.abs(u1 + u2) <= tol
    straight = np.abs(u1 - u2) <= tol
    labels = np.where(still & straight, "stopped",
                      np.where(straight, "translation", np.where(still, "rotation", "turning")))
    return tuple(str(v) for v in labels)


def _sample(game: Game, pair: Pair, track: engine.Track, t_end: float, samples: int,
            state0: np.ndarray):
    """Sample a recorded play: (times, states, controls, switch times)."""
    pieces = track.pieces
    changes = []
    for prev, piece in zip(pieces[:-1], pieces[1:], strict=False):
        if (piece.kind == "arc" and prev.kind == "arc"
                and not np.allclose(prev.controls, piece.controls, rtol=0.0, atol=1e-9)):
            changes.append(piece.t0)
    switch = np.asarray(sorted(set(changes) | set(track.switches)), dtype=float)
    switch = switch[(switch > 0) & (switch < t_end)]
    times = _sample_times(t_end, samples, np.append(switch, t_end))
    states = np.empty((times.size, 5))
    controls = np.empty((times.size, 4))
    if not pieces:
        states[:] = state0
        controls[:] = pair.one(0.0, state0)
        return times, states, controls, switch
    starts = np.array([p.t0 for p in pieces])
    idx = np.clip(np.searchsorted(starts, times, side="right") - 1, 0, len(pieces) - 1)
    for k in np.unique(idx):
        sel = idx == k
        piece = pieces[k]
        dt = times[sel] - piece.t0
        if piece.kind in ("arc", "hold"):
            states[sel] = propagate(game, piece.state, piece.controls, dt)
            controls[sel] = piece.controls
        else:
            m = int(sel.sum())
            frac = dt / piece.duration if piece.duration > 0 else np.zeros(m)
            z = hermite(np.tile(piece.state, (m, 1)), np.tile(piece.end, (m, 1)),
                        np.tile(piece.rates[0], (m, 1)), np.tile(piece.rates[1], (m, 1)),
                        np.full(m, piece.duration), frac)
            states[sel] = realistic_rows(z)
            for j in np.nonzero(sel)[0]:
                controls[j] = pair.one(float(times[j]), states[j])
    states[0] = state0
    return times, states, controls, switch


def _step_length(game: Game, exact: bool, control_period: float | None) -> float | None:
    """The shortest step (s) the work limit counts, or None for the exact method.

    A sampled play takes a step per control period; the continuous method moves the
    reduced state by at most MAX_MOVE r_d per step (:mod:`._flow`).
    """
    if exact:
        return None
    if control_period is not None:
        return control_period
    return MAX_MOVE * game.detection_radius / (game.evader_speed + game.pursuer_speed)


def _check_work(max_time: float, step: float | None, given: bool) -> float:
    """``max_time``, within the work limit of MAX_PLAY_STEPS steps (the default is capped)."""
    if step is None or max_time / step <= MAX_PLAY_STEPS:
        return max_time
    if not given:
        return MAX_PLAY_STEPS * step
    raise ValueError(
        f"max_time must be at most {MAX_PLAY_STEPS} steps of {step:.6g} s "
        f"({MAX_PLAY_STEPS * step:.6g} s; ddr_escape.model._policy.MAX_PLAY_STEPS), "
        f"got {max_time!r}"
    )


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
    max_steps: int = MAX_PLAY_STEPS,
    progress: Callable[[float, float], None] | None = None,
) -> SimulationResult:
    """Play the game in realistic space (eq. 1) until the escape or ``max_time``.

    Parameters
    ----------
    game : Game
    initial_state : array_like, shape (5,)
        (x_p, y_p, x_e, y_e, θ_e): pursuer position (m), evader position (m)
        and heading (rad, counter-clockwise from the world x-axis).
    evader : str or callable, optional
        A name of :data:`~ddr_escape.EVADER_STRATEGIES`
        ("optimal", "flee", "straight") or a callable ``(t, state) -> (u1, u2)``
        returning wheel speeds in m/s.
    pursuer : str or callable, optional
        A name of :data:`~ddr_escape.PURSUER_STRATEGIES`
        ("optimal", "chase", "stationary") or a callable
        ``(t, state) -> (speed, heading)``: m/s and world heading in rad.
    max_time : float, optional
        Horizon, s (> 0, finite). Default: 10 V(x_0) + r_d / (V_r - V_d), with V
        the value of the initial reduced state.
    control_period : float, optional
        Zero-order-hold period T, s (finite, at least ``MIN_CONTROL_PERIOD`` b/V_r):
        controls are evaluated at t = kT and held. None (default) for continuous
        feedback.
    samples : int, optional
        Number of evenly spaced output samples (>= 2, default 400), to which the
        exact switch and escape instants are added.
    dispersal : {"upper", "lower"}, optional
        Choice of the named optimal strategies on the dispersal surface y = 0.
    max_steps : int, optional
        Work limit of the continuous-time method: steps of its loop (1 to
        ``MAX_PLAY_STEPS``, the default). A play that needs more raises ``ValueError``:
        a limit on work, so the same input gives the same answer on any machine.
    progress : callable, optional
        ``progress(t, horizon)`` (s, s), called every
        :data:`~ddr_escape.model._policy.PROGRESS_STEPS` steps of a long play with the
        play's time and its horizon (the command line prints it on stderr).

    Returns
    -------
    SimulationResult

    Raises
    ------
    ValueError
        For an invalid ``initial_state``, ``max_time``, ``control_period``,
        ``samples`` or ``dispersal``; an unknown strategy name (the message
        lists the valid names); a strategy returning anything but two real
        numbers, or NaN (the message names the strategy and the time); or work
        beyond the limits of :mod:`ddr_escape.model._policy`: more than
        ``MAX_PLAY_STEPS`` steps (``max_time`` over the control period, or over
        the ODE's longest step; the default horizon is capped there instead),
        more than ``MAX_SAMPLES`` samples or ``MAX_BREAKPOINTS`` breakpoints.

    Notes
    -----
    Controls outside the admissible sets are clipped: wheel speeds to
    [-V_r^max, V_r^max], the pursuer's speed to [0, V_d^max]. With both
    players optimal and continuous feedback the play is integrated exactly
    (escape time equal to ``game.value`` to about 1e-13 s times b/V_r, for ρ_v away from
    1; at ρ_v = 1 − 1e-9 to about 1e-7 of V, docs/benchmarks.md); see the module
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
    check_dispersal(dispersal)
    if (isinstance(max_steps, bool) or not isinstance(max_steps, int | np.integer)
            or not 1 <= max_steps <= MAX_PLAY_STEPS):
        raise ValueError(f"max_steps must be an integer in [1, {MAX_PLAY_STEPS}], "
                         f"got {max_steps!r}")
    given = max_time is not None
    if given:
        max_time = _check_positive("max_time", max_time)
    if control_period is not None:
        control_period = _check_period(game, control_period)
    if (isinstance(samples, bool) or not isinstance(samples, int | np.integer)
            or not 2 <= samples <= MAX_SAMPLES):
        raise ValueError(f"samples must be an integer in [2, {MAX_SAMPLES}], got {samples!r}")
    pair = Pair(game, evader, pursuer, dispersal)
    exact = control_period is None and pair.exact
    method = "exact" if exact else ("sampled" if control_period is not None else "continuous")
    if not given:
        x0, y0 = reduced_one(state0)
        v0 = np.asarray(solve(game, x0, y0, dispersal=dispersal).value, dtype=float)
        max_time = float(engine.default_horizon(game, v0))
    max_time = _check_work(max_time, _step_length(game, exact, control_period), given)
    phase_dispersal = pair.dispersal
    extra: dict[str, Any] = {}
    plays = engine.play(game, state0[None, :], pair, max_time=max_time,
                        control_period=control_period, method=method, record=True,
                        max_steps=max_steps, progress=progress)
    track = plays.tracks[0]
    esc = float(plays.escape_time[0])
    escape: float | None = None if np.isnan(esc) else esc
    if escape == 0.0 and not track.pieces:
        times = np.zeros(1)
        states = state0[None, :].copy()
        controls = np.array(pair.one(0.0, state0))[None, :]
        switch = np.zeros(0)
    else:
        extra["steps"] = int(plays.steps[0])
        if method == "continuous":
            extra["switches"] = len(track.switches)
            extra["sliding_windows"] = track.holds
        t_end = escape if escape is not None else float(plays.end_time[0])
        times, states, controls, switch = _sample(game, pair, track, t_end, samples, state0)
        states[-1] = plays.final[0]
        if escape is not None and times.size > 1:
            controls[-1] = controls[-2]  # the controls in force just before the escape
    xr, yr = realistic_to_reduced(states[:, 0], states[:, 1], states[:, 2], states[:, 3],
                                  states[:, 4])
    reduced = np.column_stack([xr, yr])
    angle = usable = None
    if escape is not None:
        last = states[-1]
        x, y = reduced_one(last)
        angle = float(np.mod(math.atan2(x, y), TWO_PI))
        usable = bool(escape_rule.on_usable_part(game, last))
    return SimulationResult(
        times=times,
        states=states,
        reduced=reduced,
        controls=controls,
        phases=_phases(game, controls, escape == 0.0 and times.size == 1),
        regions=_regions(game, reduced, phase_dispersal),
        escape_time=escape,
        escape_angle=angle,
        escape_on_usable_part=usable,
        switch_times=np.asarray(switch, dtype=float),
        game=game,
        evader=pair.evader_name,
        pursuer=pair.pursuer_name,
        method=method,
        control_period=control_period,
        max_time=max_time,
        extra=extra,
    )
