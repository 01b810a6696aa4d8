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
ends there; ``SimulationResult.escape_on_usable_part`` is then False. (The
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
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np

from ..model.dynamics import propagate
from ..model.frames import realistic_to_reduced
from ..model.policy import MAX_PLAY_STEPS, MAX_SAMPLES
from ..model.validation import check_real_scalar
from ..solution.value import Region, solve
from . import escape as escape_rule
from . import integrators, ode
from .result import SimulationResult
from .strategies import OptimalEvader, OptimalPursuer, resolve_strategy

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

    from ..model.parameters import GameParameters as Game

__all__ = ["SimulationResult", "propagate", "simulate"]

TWO_PI = 2.0 * np.pi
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
    anything else an arc ("turning"); equalities to 1e-9 V_r (see ``result.PHASES``).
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


def _from_segments(game: Game, segments: list[integrators.Segment], t_end: float, samples: int):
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
    x, y = escape_rule.reduced_of(state0)
    v0 = float(solve(game, x, y, dispersal=dispersal).value)
    return 10.0 * v0 + game.detection_radius / (game.evader_speed - game.pursuer_speed)


def _step_length(game: Game, exact: bool, control_period: float | None) -> float | None:
    """The length (s) of one step of the play's integrator; None for the exact one."""
    if exact:
        return None
    return control_period if control_period is not None else ode.ode_max_step(game)


def _check_work(max_time: float, step: float | None, given: bool) -> float:
    """``max_time``, within the work limit of MAX_PLAY_STEPS steps (the default is capped)."""
    if step is None or max_time / step <= MAX_PLAY_STEPS:
        return max_time
    if not given:
        return MAX_PLAY_STEPS * step
    raise ValueError(
        f"max_time must be at most {MAX_PLAY_STEPS} steps of {step:.6g} s "
        f"({MAX_PLAY_STEPS * step:.6g} s; ddr_escape.model.policy.MAX_PLAY_STEPS), "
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
        lists the valid names); a strategy returning anything but two real
        numbers, or NaN (the message names the strategy and the time); or work
        beyond the limits of :mod:`ddr_escape.model.policy`: more than
        ``MAX_PLAY_STEPS`` steps (``max_time`` over the control period, or over
        the ODE's longest step; the default horizon is capped there instead),
        more than ``MAX_SAMPLES`` samples or ``MAX_BREAKPOINTS`` breakpoints.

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
    given = max_time is not None
    if given:
        max_time = _check_positive("max_time", max_time)
    if control_period is not None:
        control_period = _check_positive("control_period", control_period)
    if (isinstance(samples, bool) or not isinstance(samples, int | np.integer)
            or not 2 <= samples <= MAX_SAMPLES):
        raise ValueError(f"samples must be an integer in [2, {MAX_SAMPLES}], got {samples!r}")
    ev = resolve_strategy(game, evader, "evader", dispersal)
    pu = resolve_strategy(game, pursuer, "pursuer", dispersal)
    ctrl = integrators.Controller(game, ev, pu)

    exact = (
        control_period is None
        and isinstance(ev, OptimalEvader)
        and isinstance(pu, OptimalPursuer)
        and ev.game == game
        and pu.game == game
        and ev.dispersal == pu.dispersal
    )
    if not given:
        max_time = _default_max_time(game, state0, dispersal)
    max_time = _check_work(max_time, _step_length(game, exact, control_period), given)
    phase_dispersal = ev.dispersal if isinstance(ev, OptimalEvader) else dispersal
    extra: dict[str, Any] = {}

    if escape_rule.escaped_at_start(game, state0):
        times = np.zeros(1)
        states = state0[None, :].copy()
        controls = ctrl(0.0, state0)[None, :]
        escape: float | None = 0.0
        switch = np.zeros(0)
        method = "exact" if exact else ("sampled" if control_period else "ode")
    elif exact or control_period is not None:
        if exact:
            segments, escape = integrators.run_exact(game, state0, max_time, ev.dispersal)
            method = "exact"
        else:
            segments, escape = integrators.run_sampled(game, state0, ctrl, max_time, control_period)
            method = "sampled"
        extra["steps"] = len(segments)
        t_end = escape if escape is not None else max_time
        times, states, controls, switch = _from_segments(game, segments, t_end, samples)
    else:
        pieces, escape, switch, final, slides = ode.run_ode(game, state0, ctrl, max_time)
        extra["sliding_windows"] = slides
        extra["steps"] = len(pieces)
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
        x, y = escape_rule.reduced_of(last)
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
        evader=ctrl.evader_name,
        pursuer=ctrl.pursuer_name,
        method=method,
        control_period=control_period,
        max_time=max_time,
        extra=extra,
    )
