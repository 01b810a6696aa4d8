"""Many plays at once on arrays: :func:`simulate_many`, the batched twin of ``simulate``.

:func:`simulate_many` plays N games from an (N, 5) array of realistic states
``(x_p, y_p, x_e, y_e, θ_e)`` (m, m, m, m, rad, eq. 1) and returns a
:class:`~ddr_escape.sim.BatchPlays`: escape times, phase times and final
states, one entry per play. Play by play it gives the escape times of
:func:`ddr_escape.sim.simulate` (same rule, same integrators, tested to
1e-9 s relative); it is faster because each step is one numpy operation on all the
plays still running instead of one Python call per play.

**The play engine** (:func:`ddr_escape.sim.play`) plays them, with the method
``simulate`` would choose: ``"exact"`` (both optimal, continuous feedback: closed-form
segments, the escape time equal to the value to about 1e-13 s times b/V_r, for ρ_v
away from 1: docs/benchmarks.md, "Accuracy at the edges"), ``"sampled"``
(``control_period=T``: zero-order hold, exact arcs, the same batched step as the
reinforcement-learning vector environment's) or ``"continuous"`` (any other
strategies in continuous time; docs/game.md, "The play engine"). Each step is one
numpy operation on all the plays still running instead of one Python call per play.
The plays are processed in chunks of :data:`CHUNK` rows, so that the memory does not
grow with N beyond the result.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np

from ..model._constants import TWO_PI
from ..model._controls import check_dispersal
from ..model._policy import MAX_PLAY_STEPS
from . import _engine as engine
from ._continuous import reduced_coordinates
from ._many_result import BatchPlays
from ._pair import Pair
from ._simulator import _check_period, _check_positive

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

    from ..model._parameters import GameParameters as Game

__all__ = ["CHUNK", "BatchPlays", "simulate_many"]

CHUNK = 16384
"""Plays stepped together at most (rows of one chunk); the memory is O(CHUNK)."""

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
        ``initial_state`` of :func:`~ddr_escape.sim.simulate`. N may be 0.
    evader : str or callable, optional
        "optimal", "flee", "straight" (vectorised), a strategy object of
        :mod:`ddr_escape.sim._strategies`, or a callable ``(t, state) -> (u1, u2)``
        (m/s), called once per play and step; a callable with a true attribute
        ``vectorized`` is called once per step as ``(t, states (M, 5)) -> (M, 2)``
        (see :mod:`ddr_escape.sim._many_strategies`).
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
        ``max_time`` beyond ``MAX_PLAY_STEPS`` control periods, or a
        strategy returning anything but real controls (the message names it and the
        time).

    Notes
    -----
    The escape rule, the clipping of the controls and the phase labels are those of
    ``simulate`` (:mod:`ddr_escape.sim._simulator`, :data:`ddr_escape.sim._result.PHASES`).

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
    check_dispersal(dispersal)
    if max_time is not None:
        max_time = _check_positive("max_time", max_time)
    if control_period is not None:
        control_period = _check_period(game, control_period)
        if max_time is not None and max_time / control_period > MAX_PLAY_STEPS:
            raise ValueError(
                f"max_time must be at most {MAX_PLAY_STEPS} steps of {control_period:.6g} s "
                f"({MAX_PLAY_STEPS * control_period:.6g} s; "
                f"ddr_escape.model._policy.MAX_PLAY_STEPS), got {max_time!r}"
            )
    pair = Pair(game, evader, pursuer, dispersal)
    method = ("sampled" if control_period is not None
              else "exact" if pair.exact else "continuous")
    n = s0.shape[0]
    out = {name: np.zeros(n) for name in _FIELDS}
    out["steps"] = np.zeros(n, dtype=np.int64)
    final = s0.copy()
    for i in range(0, n, CHUNK):
        j = min(n, i + CHUNK)
        part = engine.play(game, s0[i:j], pair, max_time=max_time,
                           control_period=control_period, method=method)
        out["escape_time"][i:j] = part.escape_time
        out["end_time"][i:j] = part.end_time
        out["rotation_time"][i:j] = part.rotation_time
        out["translation_time"][i:j] = part.translation_time
        out["other_time"][i:j] = part.other_time
        out["steps"][i:j] = part.steps
        out["max_time"][i:j] = part.horizon
        final[i:j] = part.final
    escaped = ~np.isnan(out["escape_time"])
    z = reduced_coordinates(final)
    x, y = z[:, 0], z[:, 1]
    angle = np.where(escaped, np.mod(np.arctan2(x, y), TWO_PI), np.nan)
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
        evader=pair.evader_name,
        pursuer=pair.pursuer_name,
        method=method,
        control_period=control_period,
        dispersal=pair.dispersal,
    )
