"""The play engine: one loop over N plays, for every door of the package.

:func:`play` advances N plays of one :class:`~._pair.Pair` of strategies from
realistic states (N, 5) to their escape or their horizon, with one of three
integrators (the *method*):

* ``"exact"``: both players optimal, continuous feedback. The optimal play is a
  chain of closed-form segments (rotation in place, then full-speed translation;
  the pursuer on a straight line): each round solves all running plays at once,
  holds the controls for the remaining phase, and finds the exit as the root of a
  quadratic (:func:`~._arcs.exit_on_line_many`).
* ``"sampled"``: zero-order hold with period T: controls at t = kT held for T, the
  exact arc in between and the exit located inside the step (:func:`~._arcs.step_many`).
* ``"continuous"``: any strategies in continuous time. An adaptive Dormand-Prince
  step in the reduced frame (:mod:`._continuous`), with the switches of
  discontinuous feedback located exactly, sliding modes followed, and the escape
  refined on the integrator's own steps (:mod:`._events`).

Every play ends by the one escape rule (:mod:`ddr_escape.sim._escape`), clips its controls by the
one rule (:mod:`ddr_escape.model._controls`), and is limited in *work* (steps),
never in wall-clock time: the same input gives the same play on any machine.
With ``record=True`` each play's pieces of motion are kept
(:class:`~ddr_escape.sim._record.Track`), from
which :func:`~._simulator.simulate` samples its trajectory.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np

from ..model._policy import MAX_PLAY_STEPS, PROGRESS_STEPS
from ..solution._value import solve
from ._arcs import exit_on_line_many, propagate_many, step_many
from ._continuous import reduced_coordinates
from ._flow import Flow
from ._record import Out, Plays, controls_of, default_horizon
from ._strategies import optimal_many

if TYPE_CHECKING:
    from ..model._parameters import GameParameters as Game
    from ._pair import Pair

__all__ = ["METHODS", "Plays", "default_horizon", "play"]

METHODS: tuple[str, ...] = ("exact", "sampled", "continuous")
"""The engine's integrators (module docstring)."""
_ROUNDS = 64  # rounds of the exact integrator at most (a play needs 2)


# ---------------------------------------------------------------------------- exact
def _play_exact(game: Game, s0: np.ndarray, horizon: np.ndarray, pair: Pair,
                out: Out) -> None:
    n = s0.shape[0]
    state = s0.copy()
    t = out.t
    last = (s0.copy(), np.zeros((n, 4)), np.zeros(n))  # each row's last segment
    rows = np.nonzero(np.isnan(out.escape))[0]
    unit = game.half_axle / game.evader_speed
    for _ in range(_ROUNDS):
        rows = rows[t[rows] < horizon[rows]]
        if rows.size == 0:
            break
        s = state[rows]
        controls, sol, _, _ = optimal_many(game, s, pair.dispersal)
        over = ~(sol.value > 0)  # on the usable part (up to rounding): escaped now
        out.escape[rows[over]] = t[rows[over]]
        go = ~over
        rows, s, controls = rows[go], s[go], controls[go]
        rot, trans = sol.rotation_time[go], sol.translation_time[go]
        # the escape lies at the end of the translation, up to rounding
        dur = np.where(rot > 0, rot, trans * (1.0 + 1e-9) + 1e-12 * unit)
        dur = np.minimum(dur, horizon[rows] - t[rows])
        hit = exit_on_line_many(game, s, controls, dur)
        got = ~np.isnan(hit)
        length = np.where(got, hit, dur)
        out.phases(rows, controls, length)
        out.arcs(rows, t[rows], s, controls, length)
        last[0][rows], last[1][rows], last[2][rows] = s, controls, t[rows]
        state[rows] = propagate_many(game, s, controls, length)
        t[rows] = t[rows] + length
        out.escape[rows[got]] = t[rows[got]]
        rows = rows[~got]
    rows = rows[t[rows] < horizon[rows]]
    if rows.size:  # out of rounds: the last segment goes on to the horizon
        state[rows] = propagate_many(game, last[0][rows], last[1][rows],
                                     horizon[rows] - last[2][rows])
        out.phases(rows, last[1][rows], horizon[rows] - t[rows])
        if out.tracks is not None:
            for r in rows:
                out.tracks[r].pieces[-1].duration = float(horizon[r] - last[2][r])
        out.steps[rows] -= 1
        t[rows] = horizon[rows]
    out.final[:] = state


# ---------------------------------------------------------------------------- sampled
def _play_sampled(game: Game, s0: np.ndarray, horizon: np.ndarray, pair: Pair,
                  period: float, out: Out, progress=None) -> None:
    state = s0.copy()
    rows = np.nonzero(np.isnan(out.escape))[0]
    k = 0
    while rows.size:
        t = k * period
        rows = rows[t < horizon[rows]]
        if rows.size == 0:
            break
        s = state[rows]
        controls = controls_of(pair, np.full(rows.size, t), s)
        length = np.minimum(period, horizon[rows] - t)
        new, elapsed, hit = step_many(game, s, controls, length)
        out.phases(rows, controls, elapsed)
        out.arcs(rows, np.full(rows.size, t), s, controls, elapsed)
        state[rows] = new
        out.t[rows] = t + elapsed
        out.escape[rows[hit]] = out.t[rows[hit]]
        rows = rows[~hit]
        k += 1
        if progress is not None and k % PROGRESS_STEPS == 0 and rows.size:
            progress(k * period, float(np.max(horizon[rows])))
    out.final[:] = state


def play(game: Game, s0: np.ndarray, pair: Pair, *, max_time: float | None = None,
         control_period: float | None = None, method: str | None = None,
         record: bool = False, max_steps: int = MAX_PLAY_STEPS,
         progress: Callable[[float, float], None] | None = None) -> Plays:
    """Play N games from realistic states ``s0`` (N, 5) to their escape or horizon.

    Parameters
    ----------
    game : Game
    s0 : ndarray, shape (N, 5)
        Checked realistic starts (m, m, m, m, rad).
    pair : Pair
        Both strategies.
    max_time : float, optional
        The horizon of every play, s; default :func:`default_horizon` of each play,
        capped at ``MAX_PLAY_STEPS`` control periods in the sampled method.
    control_period : float, optional
        Zero-order-hold period, s; None for continuous feedback.
    method : {"exact", "sampled", "continuous"}, optional
        Default: "sampled" with a period, else "exact" for the optimal pair, else
        "continuous".
    record : bool
        Keep each play's pieces (:class:`~ddr_escape.sim._record.Track`).
    max_steps : int
        The work limit of the continuous method: iterations of its loop (a ``ValueError``
        beyond; the same input stops at the same step on any machine).
    progress : callable, optional
        ``progress(t, horizon)`` (s, s) every :data:`~ddr_escape.model._policy.PROGRESS_STEPS`
        steps of a long play (continuous and sampled methods): the earliest time of the
        plays still running and their latest horizon.
    """
    if method is None:
        method = ("sampled" if control_period is not None
                  else "exact" if pair.exact else "continuous")
    n = s0.shape[0]
    out = Out(game, s0, record)
    zc = reduced_coordinates(s0)
    v0 = solve(game, zc[:, 0], zc[:, 1], dispersal=pair.dispersal).value if n else np.zeros(0)
    if max_time is None:
        horizon = default_horizon(game, v0)
        if control_period is not None:
            horizon = np.minimum(horizon, MAX_PLAY_STEPS * control_period)
    else:
        horizon = np.full(n, float(max_time))
    out.escape[~(v0 > 0)] = 0.0  # over before it starts (V = 0)
    if method == "exact":
        _play_exact(game, s0, horizon, pair, out)
    elif method == "sampled":
        _play_sampled(game, s0, horizon, pair, float(control_period), out,  # type: ignore
                      progress)
    else:
        Flow(game, pair, s0, horizon, out, max_steps, progress).run()
    return out.result(horizon)
