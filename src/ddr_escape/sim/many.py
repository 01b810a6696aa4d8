"""Many plays at once on arrays: :func:`simulate_many`, the batched twin of ``simulate``.

:func:`simulate_many` plays N games from an (N, 5) array of realistic states
``(x_p, y_p, x_e, y_e, θ_e)`` (m, m, m, m, rad, eq. 1) and returns a
:class:`~ddr_escape.sim.many_result.BatchPlays`: escape times, phase times and final
states, one entry per play. Play by play it gives the escape times of
:func:`ddr_escape.sim.simulator.simulate` (same rule, same integrators, tested to
1e-9 s relative); it is faster because each step is one numpy operation on all the
plays still running instead of one Python call per play.

**Two integrators**, as ``simulate`` chooses them:

* ``"exact"`` (both players optimal, continuous feedback): optimal play is a
  rotation in place, then a full-speed translation, with the pursuer on one straight
  line, so each play is a chain of closed-form segments. Every round solves the
  states of all the plays still running at once (:func:`ddr_escape.solution.value.solve`),
  holds the optimal controls for the remaining rotation time (or the translation
  time), and finds the exit of each segment as the root of a quadratic
  (:func:`ddr_escape.sim.batch.exit_on_line_many`). A play usually takes two rounds (one in the
  primary region), and the escape time equals the value to about 1e-13 s (measured on
  10^5 random starts of every parameter set of the tests by ``benchmarks/bench_many.py
  --accuracy``; up to about 1e-11 s within 1e-6 r_d of the circle, where the exit can
  be nearly tangential and the rounding of the start shows).
* ``"sampled"`` (any strategies, ``control_period=T``): zero-order hold. At t = kT
  the controls of every running play are evaluated at once
  (:class:`~ddr_escape.sim.many_strategies.ManyController`) and held for T; the motion
  in between is the exact arc and the escape is located inside the step by
  :func:`ddr_escape.sim.batch.step_many`, the same batched step as the reinforcement
  learning vector environment's (:class:`ddr_escape.envs.vector.EscapeVectorEnv`).

There is no ODE integrator here: other strategies with continuous feedback need a
``control_period`` (or ``simulate``). The plays are processed in chunks of
:data:`CHUNK` rows, so that the memory does not grow with N beyond the result.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np

from ..model.policy import MAX_PLAY_STEPS
from ..solution.value import solve
from .batch import exit_on_line_many, propagate_many, step_many
from .many_result import BatchPlays
from .many_strategies import ManyController, optimal_controls, reduced_many
from .simulator import _check_positive

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

    from ..model.parameters import GameParameters as Game

__all__ = ["CHUNK", "BatchPlays", "simulate_many"]

CHUNK = 16384
"""Plays stepped together at most (rows of one chunk); the memory is O(CHUNK)."""

_ROUNDS = 64  # rounds of the exact integrator at most (as simulate's; a play needs 2)
_TWO_PI = 2.0 * np.pi
_FIELDS = ("escape_time", "end_time", "rotation_time", "translation_time", "other_time",
           "steps", "max_time")


def _check_states(states: object) -> np.ndarray:
    rule = ("states must be an array of shape (N, 5) of finite real numbers, one row "
            "(xp, yp, xe, ye, theta_e) per play")
    try:
        arr = np.asarray(states)
    except Exception as exc:
        raise ValueError(rule) from exc
    if arr.dtype.kind not in "iuf" or arr.ndim != 2 or arr.shape[1] != 5:
        raise ValueError(f"{rule}, got {arr.dtype} of shape {arr.shape}")
    arr = arr.astype(float)
    with np.errstate(over="ignore", invalid="ignore"):
        dist = np.hypot(arr[:, 0] - arr[:, 2], arr[:, 1] - arr[:, 3])
    bad = np.nonzero(~np.isfinite(arr).all(axis=1) | ~np.isfinite(dist))[0]
    if bad.size:
        i = int(bad[0])
        raise ValueError(f"{rule} (and a finite distance between the pursuer and the "
                         f"evader), got row {i}: {arr[i].tolist()!r}")
    return arr


def _add_phases(game: Game, out: dict, rows: np.ndarray, controls: np.ndarray,
                length: np.ndarray) -> None:
    """Add each segment's ``length`` (s) to the phase time its wheel speeds say."""
    tol = 1e-9 * game.evader_speed
    still = np.abs(controls[:, 0] + controls[:, 1]) <= tol
    straight = np.abs(controls[:, 0] - controls[:, 1]) <= tol
    rotating = still & ~straight
    translating = straight & ~still
    out["rotation_time"][rows] += np.where(rotating, length, 0.0)
    out["translation_time"][rows] += np.where(translating, length, 0.0)
    out["other_time"][rows] += np.where(rotating | translating, 0.0, length)
    out["steps"][rows] += 1


def _blank(n: int, max_time: float | None) -> dict:
    out = {name: np.zeros(n) for name in _FIELDS}
    out["steps"] = np.zeros(n, dtype=np.int64)
    out["escape_time"][:] = np.nan
    out["max_time"][:] = np.nan if max_time is None else max_time
    return out


def _default_horizon(game: Game, v0: np.ndarray) -> np.ndarray:
    """simulate's default horizon, s: 10 V(x_0) + r_d / (V_r - V_d)."""
    return 10.0 * v0 + game.detection_radius / (game.evader_speed - game.pursuer_speed)


def _play_exact(game: Game, s0: np.ndarray, max_time: float | None, dispersal: str):
    """The exact integrator on one chunk: (fields, final states)."""
    n = s0.shape[0]
    out = _blank(n, max_time)
    state = s0.copy()
    t, horizon, escape = out["end_time"], out["max_time"], out["escape_time"]
    last = (s0.copy(), np.zeros((n, 4)), np.zeros(n))  # each row's last segment
    rows = np.arange(n)
    unit = game.half_axle / game.evader_speed
    for k in range(_ROUNDS):
        if k:
            rows = rows[t[rows] < horizon[rows]]
        if rows.size == 0:
            break
        s = state[rows]
        controls, sol, _, _ = optimal_controls(game, s, dispersal)
        if k == 0 and max_time is None:
            horizon[:] = _default_horizon(game, sol.value)
        over = ~(sol.value > 0)  # on the usable part (up to rounding): escaped now
        escape[rows[over]] = t[rows[over]]
        go = ~over
        rows, s, controls = rows[go], s[go], controls[go]
        rot, trans = sol.rotation_time[go], sol.translation_time[go]
        # the escape lies at the end of the translation, up to rounding (as simulate)
        dur = np.where(rot > 0, rot, trans * (1.0 + 1e-9) + 1e-12 * unit)
        dur = np.minimum(dur, horizon[rows] - t[rows])
        hit = exit_on_line_many(game, s, controls, dur)
        got = ~np.isnan(hit)
        length = np.where(got, hit, dur)
        _add_phases(game, out, rows, controls, length)
        last[0][rows], last[1][rows], last[2][rows] = s, controls, t[rows]
        state[rows] = propagate_many(game, s, controls, length)
        t[rows] = t[rows] + length
        escape[rows[got]] = t[rows[got]]
        rows = rows[~got]
    rows = rows[t[rows] < horizon[rows]]
    if rows.size:  # out of rounds: the last segment goes on to the horizon, as in simulate
        extra = horizon[rows] - t[rows]
        state[rows] = propagate_many(game, last[0][rows], last[1][rows],
                                     horizon[rows] - last[2][rows])
        _add_phases(game, out, rows, last[1][rows], extra)
        out["steps"][rows] -= 1
        t[rows] = horizon[rows]
    return out, state


def _play_sampled(game: Game, s0: np.ndarray, ctrl: ManyController, period: float,
                  max_time: float | None):
    """The sampled-data integrator on one chunk: (fields, final states)."""
    n = s0.shape[0]
    out = _blank(n, max_time)
    x, y = reduced_many(s0)
    v0 = solve(game, x, y, dispersal=ctrl.dispersal).value
    t_end, horizon, escape = out["end_time"], out["max_time"], out["escape_time"]
    if max_time is None:
        horizon[:] = np.minimum(_default_horizon(game, v0), MAX_PLAY_STEPS * period)
    start = ~(v0 > 0)  # over before it starts (V = 0), as simulate
    escape[start] = 0.0
    state = s0.copy()
    rows = np.nonzero(~start)[0]
    k = 0
    while rows.size:
        t = k * period
        rows = rows[t < horizon[rows]]
        if rows.size == 0:
            break
        s = state[rows]
        controls = ctrl(t, s)
        new, elapsed, hit = step_many(game, s, controls, np.minimum(period, horizon[rows] - t))
        _add_phases(game, out, rows, controls, elapsed)
        state[rows] = new
        t_end[rows] = t + elapsed
        escape[rows[hit]] = t_end[rows[hit]]
        rows = rows[~hit]
        k += 1
    return out, state


def simulate_many(
    game: Game,
    states: ArrayLike,
    evader: str | Callable = "optimal",
    pursuer: str | Callable = "optimal",
    max_time: float | None = None,
    control_period: float | None = None,
    *,
    dispersal: str = "upper",
) -> BatchPlays:
    """Play N games at once from the realistic states ``states``, as N calls of ``simulate``.

    Parameters
    ----------
    game : Game
    states : array_like, shape (N, 5)
        One start per row, (x_p, y_p, x_e, y_e, θ_e): pursuer position (m), evader
        position (m) and heading (rad, counter-clockwise from the world x-axis), as
        ``initial_state`` of :func:`~ddr_escape.sim.simulator.simulate`. N may be 0.
    evader : str or callable, optional
        "optimal", "flee", "straight" (vectorised), a strategy object of
        :mod:`ddr_escape.sim.strategies`, or a callable ``(t, state) -> (u1, u2)``
        (m/s), called once per play and step; a callable with a true attribute
        ``vectorized`` is called once per step as ``(t, states (M, 5)) -> (M, 2)``
        (see :mod:`ddr_escape.sim.many_strategies`).
    pursuer : str or callable, optional
        "optimal", "chase", "stationary", or a callable ``(t, state) -> (speed,
        heading)`` (m/s, world heading in rad), likewise.
    max_time : float, optional
        Horizon of every play, s (> 0, finite). Default: each play's own
        10 V(x_0) + r_d / (V_r - V_d), as ``simulate`` (capped at ``MAX_PLAY_STEPS``
        control periods in the sampled mode).
    control_period : float, optional
        Zero-order-hold period T, s (> 0, finite). None (default): continuous
        feedback, which ``simulate_many`` integrates only for optimal against optimal.
    dispersal : {"upper", "lower"}, optional
        Choice of the named optimal strategies on the dispersal surface y = 0.

    Returns
    -------
    BatchPlays
        Escape times (NaN where a play did not escape within ``max_time``), phase
        times, final states, one entry per row of ``states``.

    Raises
    ------
    ValueError
        For ``states`` not of shape (N, 5) of finite reals (the message names the
        first bad row), an invalid ``max_time``, ``control_period`` or
        ``dispersal``, an unknown strategy name (the message lists the valid names),
        continuous feedback (no ``control_period``) with strategies other than optimal
        against optimal, ``max_time`` beyond ``MAX_PLAY_STEPS`` control periods, or a
        strategy returning anything but real controls (the message names it and the
        time).

    Notes
    -----
    The escape rule, the clipping of the controls and the phase labels are those of
    ``simulate`` (:mod:`ddr_escape.sim.simulator`, :data:`ddr_escape.sim.result.PHASES`).

    Examples
    --------
    >>> from ddr_escape import Game, realistic_to_reduced
    >>> game = Game.paper()
    >>> plays = simulate_many(game, [(1.0, 0.5, 0.0, 0.0, 1.2), (0.3, -1.0, 0.0, 0.0, 0.0)])
    >>> x, y = realistic_to_reduced(1.0, 0.5, 0.0, 0.0, 1.2)
    >>> bool(abs(plays.escape_time[0] - game.value(x, y)) < 1e-9)
    True
    """
    s0 = _check_states(states)
    if dispersal not in ("upper", "lower"):
        raise ValueError(f"dispersal must be 'upper' or 'lower', got {dispersal!r}")
    if max_time is not None:
        max_time = _check_positive("max_time", max_time)
    if control_period is not None:
        control_period = _check_positive("control_period", control_period)
        if max_time is not None and max_time / control_period > MAX_PLAY_STEPS:
            raise ValueError(
                f"max_time must be at most {MAX_PLAY_STEPS} steps of {control_period:.6g} s "
                f"({MAX_PLAY_STEPS * control_period:.6g} s; "
                f"ddr_escape.model.policy.MAX_PLAY_STEPS), got {max_time!r}"
            )
    ctrl = ManyController(game, evader, pursuer, dispersal)
    exact = control_period is None
    if exact and not ctrl.exact:
        raise ValueError(
            "control_period is needed for these strategies: simulate_many integrates "
            "continuous feedback only for optimal against optimal (with one dispersal "
            f"choice), got evader {ctrl.evader_name!r} and pursuer {ctrl.pursuer_name!r}; "
            "give a control_period, or use simulate (its ODE integrator)"
        )
    n = s0.shape[0]
    out = _blank(n, max_time)
    final = s0.copy()
    for i in range(0, n, CHUNK):
        j = min(n, i + CHUNK)
        if exact:
            part, end = _play_exact(game, s0[i:j], max_time, ctrl.dispersal)
        else:
            part, end = _play_sampled(game, s0[i:j], ctrl, control_period, max_time)
        for name in _FIELDS:
            out[name][i:j] = part[name]
        final[i:j] = end
    escaped = ~np.isnan(out["escape_time"])
    x, y = reduced_many(final)
    angle = np.where(escaped, np.mod(np.arctan2(x, y), _TWO_PI), np.nan)
    usable = escaped & (np.abs(y) > game.rho_v * np.hypot(x, y))
    return BatchPlays(
        escape_time=out["escape_time"],
        escaped=escaped,
        end_time=out["end_time"],
        rotation_time=out["rotation_time"],
        translation_time=out["translation_time"],
        other_time=out["other_time"],
        final_states=final,
        escape_angle=angle,
        escape_on_usable_part=usable,
        steps=out["steps"],
        max_time=out["max_time"],
        game=game,
        evader=ctrl.evader_name,
        pursuer=ctrl.pursuer_name,
        method="exact" if exact else "sampled",
        control_period=control_period,
        dispersal=ctrl.dispersal,
    )
