"""The built-in strategies on arrays of plays, and the controller of many plays at once.

Each function here is the vectorised twin of a strategy of
:mod:`ddr_escape.sim.strategies`: it takes the realistic states of M plays as one
array of shape (M, 5), rows ``(x_p, y_p, x_e, y_e, θ_e)`` (m, m, m, m, rad, eq. 1),
and returns the controls of every row with the same formulas, in numpy:

* evaders return wheel speeds (u1, u2), m/s, shape (M, 2);
* pursuers return (speed, world heading) (v_p in m/s, ψ_p in rad counter-clockwise
  from the world x-axis), shape (M, 2).

:func:`optimal_controls` gives both players' optimal feedback from one vectorised
:func:`ddr_escape.solution.value.solve` (the controls of
:func:`ddr_escape.solution.feedback.realistic_feedback`). :class:`ManyController` asks
both strategies of a batch of plays for their controls and clips them to the
admissible sets exactly as :class:`ddr_escape.sim.integrators.Controller` does for one
play. Used by :func:`ddr_escape.sim.many.simulate_many` and by the reinforcement-learning
vector environment (:class:`ddr_escape.envs.vector.EscapeVectorEnv`).

**Callables.** A strategy that is not a built-in name (or a built-in strategy object
of :mod:`ddr_escape.sim.strategies`) is called in one of two ways:

* if it has an attribute ``vectorized`` that is true, once per step with the time
  t (s) and the read-only states (M, 5) of the plays still running (in the order of
  the input rows; ``simulate_many`` steps at most :data:`ddr_escape.sim.many.CHUNK`
  plays together, so a larger batch makes several calls per step); it must return an
  array of shape (M, 2);
* otherwise once per play and step, with one read-only state of shape (5,), as
  :func:`ddr_escape.sim.simulator.simulate` calls it (and with the same checks).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np

from ..model.frames import wrap_angle
from ..solution.feedback import solution_controls
from ..solution.value import Solution, solve
from .integrators import Controller, name_of
from .strategies import (
    ChasePursuer,
    FleeEvader,
    OptimalEvader,
    OptimalPursuer,
    StationaryPursuer,
    StraightEvader,
    evader_strategy,
    pursuer_strategy,
)

if TYPE_CHECKING:
    from ..model.parameters import GameParameters as Game

__all__ = [
    "ManyController",
    "chase_many",
    "flee_many",
    "optimal_controls",
    "reduced_many",
    "stationary_many",
    "straight_many",
]

TWO_PI = 2.0 * math.pi


def reduced_many(states: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The reduced states (x, y) of eq. (2), m, of realistic states of shape (M, 5)."""
    dx, dy = states[:, 0] - states[:, 2], states[:, 1] - states[:, 3]
    sn, cs = np.sin(states[:, 4]), np.cos(states[:, 4])
    return dx * sn - dy * cs, dx * cs + dy * sn


def optimal_controls(
    game: Game, states: np.ndarray, dispersal: str = "upper"
) -> tuple[np.ndarray, Solution, np.ndarray, np.ndarray]:
    """Both players' optimal feedback at M realistic states, from one vectorised solve.

    Parameters
    ----------
    game : Game
    states : ndarray, shape (M, 5)
        Realistic states (m, m, m, m, rad).
    dispersal : {"upper", "lower"}
        The choice on the dispersal surface y = 0 (see :func:`ddr_escape.solution.value.solve`).

    Returns
    -------
    controls : ndarray, shape (M, 4)
        (u1, u2, v_p, ψ_p): wheel speeds (m/s), pursuer speed V_d^max (m/s) and
        world heading ψ_p = θ_e - v2 in [0, 2π) (rad, eqs. 2, 13).
    solution : Solution
        ``solve`` at the reduced states.
    x, y : ndarray, shape (M,)
        The reduced states, m.
    """
    x, y = reduced_many(states)
    sol = solve(game, x, y, dispersal=dispersal)
    u1, u2, v1, v2 = solution_controls(game, sol, x, y)
    out = np.empty((states.shape[0], 4))
    out[:, 0], out[:, 1], out[:, 2] = u1, u2, v1
    out[:, 3] = wrap_angle(states[:, 4] - v2)
    return out, sol, x, y


def flee_many(game: Game, states: np.ndarray, band: float = 0.01) -> np.ndarray:
    """:class:`~ddr_escape.sim.strategies.FleeEvader` on M plays: wheel speeds (M, 2), m/s."""
    vr, b = game.evader_speed, game.half_axle
    dx, dy = states[:, 2] - states[:, 0], states[:, 3] - states[:, 1]
    e = np.pi - np.mod(np.pi - (np.arctan2(dy, dx) - states[:, 4]), TWO_PI)
    w = (vr / b) * np.clip(e / band, -1.0, 1.0)
    v = vr - b * np.abs(w)
    on_top = (dx == 0.0) & (dy == 0.0)
    return np.column_stack([np.where(on_top, vr, v - b * w), np.where(on_top, vr, v + b * w)])


def straight_many(game: Game, y: np.ndarray) -> np.ndarray:
    """:class:`~ddr_escape.sim.strategies.StraightEvader` on M plays of reduced ``y`` (m).

    Backward at full speed where the centre is ahead (y > 0), forward otherwise;
    wheel speeds (M, 2), m/s.
    """
    u = np.where(y > 0, -game.evader_speed, game.evader_speed)
    return np.column_stack([u, u])


def chase_many(game: Game, states: np.ndarray) -> np.ndarray:
    """:class:`~ddr_escape.sim.strategies.ChasePursuer` on M plays: (speed m/s, heading rad)."""
    dx, dy = states[:, 2] - states[:, 0], states[:, 3] - states[:, 1]
    on_top = (dx == 0.0) & (dy == 0.0)
    return np.column_stack([np.where(on_top, 0.0, game.pursuer_speed),
                            np.where(on_top, 0.0, np.mod(np.arctan2(dy, dx), TWO_PI))])


def stationary_many(game: Game, states: np.ndarray) -> np.ndarray:
    """:class:`~ddr_escape.sim.strategies.StationaryPursuer` on M plays: zeros (M, 2)."""
    return np.zeros((states.shape[0], 2))


def _builtin(game: Game, spec: object, role: str, dispersal: str) -> tuple[str, object] | None:
    """(kind, parameter) of a built-in name or built-in strategy object of ``game``, else None.

    ``kind`` is "optimal", "flee", "straight", "chase" or "stationary"; the parameter is
    the dispersal choice of "optimal" and the band of "flee".
    """
    if isinstance(spec, str):
        # unknown names raise the ValueError of strategies.py, which lists the valid ones
        spec = (evader_strategy if role == "evader" else pursuer_strategy)(
            game, spec, dispersal=dispersal)
    own = getattr(spec, "game", game) == game
    if role == "evader":
        if isinstance(spec, OptimalEvader) and own:
            return "optimal", spec.dispersal
        if isinstance(spec, FleeEvader) and own:
            return "flee", spec.band
        if isinstance(spec, StraightEvader) and own:
            return "straight", None
    else:
        if isinstance(spec, OptimalPursuer) and own:
            return "optimal", spec.dispersal
        if isinstance(spec, ChasePursuer) and own:
            return "chase", None
        if isinstance(spec, StationaryPursuer):
            return "stationary", None
    return None


class ManyController:
    """Both players' controls for M plays at once, checked and clipped (module docstring).

    Parameters
    ----------
    game : Game
    evader, pursuer : str or callable
        A built-in name (:data:`~ddr_escape.sim.strategies.EVADER_STRATEGIES`,
        :data:`~ddr_escape.sim.strategies.PURSUER_STRATEGIES`), a built-in strategy
        object, or a callable (module docstring).
    dispersal : {"upper", "lower"}
        The optimal strategies' choice on the dispersal surface.

    Attributes
    ----------
    exact : bool
        Both players optimal, for this game and with one dispersal choice: the play is
        piecewise closed form (:mod:`ddr_escape.sim.many`).
    evader_name, pursuer_name : str
    dispersal : str
        The dispersal choice of the optimal evader (else the argument).
    """

    def __init__(self, game: Game, evader: object, pursuer: object, dispersal: str = "upper"):
        self.game = game
        for role, spec in (("evader", evader), ("pursuer", pursuer)):
            if not isinstance(spec, str) and not callable(spec):
                raise ValueError(f"{role} must be a strategy name or a callable, got {spec!r}")
        self._ev = _builtin(game, evader, "evader", dispersal)
        self._pu = _builtin(game, pursuer, "pursuer", dispersal)
        self._ev_fn, self._pu_fn = evader, pursuer
        self.evader_name = self._ev[0] if self._ev else name_of(evader)
        self.pursuer_name = self._pu[0] if self._pu else name_of(pursuer)
        ev_opt = self._ev is not None and self._ev[0] == "optimal"
        pu_opt = self._pu is not None and self._pu[0] == "optimal"
        self.exact = ev_opt and pu_opt and self._ev[1] == self._pu[1]
        self.dispersal = self._ev[1] if ev_opt else dispersal

    # ------------------------------------------------------------------ one side
    def _evader(self, t: float, states: np.ndarray, opt) -> np.ndarray:
        kind, param = self._ev or (None, None)
        if kind == "optimal":
            return opt(param)[:, :2]
        if kind == "flee":
            return flee_many(self.game, states, param)
        if kind == "straight":
            return straight_many(self.game, reduced_many(states)[1])
        return _call(self._ev_fn, t, states, "evader", self.evader_name)

    def _pursuer(self, t: float, states: np.ndarray, opt) -> np.ndarray:
        kind, param = self._pu or (None, None)
        if kind == "optimal":
            return opt(param)[:, 2:]
        if kind == "chase":
            return chase_many(self.game, states)
        if kind == "stationary":
            return stationary_many(self.game, states)
        return _call(self._pu_fn, t, states, "pursuer", self.pursuer_name)

    def __call__(self, t: float, states: np.ndarray) -> np.ndarray:
        """Controls (M, 4) = (u1, u2, v_p, ψ_p) of M plays at time t (s), clipped as one play's.

        Wheel speeds to [-V_r^max, V_r^max], the speed to [0, V_d^max], the heading
        reduced to [0, 2π).
        """
        cache: dict[str, np.ndarray] = {}

        def opt(dispersal: str) -> np.ndarray:
            if dispersal not in cache:  # one solve for both optimal players
                cache[dispersal] = optimal_controls(self.game, states, dispersal)[0]
            return cache[dispersal]

        g = self.game
        out = np.empty((states.shape[0], 4))
        out[:, :2] = self._evader(t, states, opt)
        out[:, 2:] = self._pursuer(t, states, opt)
        vr = g.evader_speed
        np.clip(out[:, :2], -vr, vr, out=out[:, :2])
        np.clip(out[:, 2], 0.0, g.pursuer_speed, out=out[:, 2])
        out[:, 3] = np.mod(out[:, 3], TWO_PI)
        return out


def _call(fn: Callable, t: float, states: np.ndarray, role: str, name: str) -> np.ndarray:
    """The controls (M, 2) of a callable strategy, vectorised or one play at a time, checked."""
    if getattr(fn, "vectorized", False):
        seen = np.array(states, dtype=float)
        seen.flags.writeable = False
        out = fn(t, seen)
        rule = (f"{role} strategy {name!r} (vectorized) must return an array of shape "
                f"({states.shape[0]}, 2) of real numbers")
        try:
            arr = np.asarray(out)
        except Exception as exc:
            raise ValueError(f"{rule}, got {type(out).__name__} at t = {t!r} s") from exc
        if arr.shape != (states.shape[0], 2) or arr.dtype.kind not in "iuf":
            raise ValueError(f"{rule}, got {arr.dtype} of shape {arr.shape} at t = {t!r} s")
        arr = arr.astype(float)
    else:
        arr = np.empty((states.shape[0], 2))
        for i in range(states.shape[0]):
            seen = np.array(states[i], dtype=float)  # read-only, as simulate passes it
            seen.flags.writeable = False
            arr[i] = Controller._pair(fn(t, seen), role, name, t)
    if np.isnan(arr).any():
        raise ValueError(f"{role} strategy {name!r} returned a NaN control at t = {t!r} s")
    if role == "pursuer" and not np.isfinite(arr[:, 1]).all():
        raise ValueError(
            f"pursuer strategy {name!r} returned a non-finite heading at t = {t!r} s")
    return arr
