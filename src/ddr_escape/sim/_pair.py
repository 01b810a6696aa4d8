"""Both players of a play: their controls for one play and for many, on the admissible sets.

A :class:`Pair` holds the evader's and the pursuer's :class:`~ddr_escape.sim.Strategy`
and answers the one question every integrator asks: the controls
``(u1, u2, v_p, ψ_p)`` (m/s, m/s, m/s, rad) at a time and state, clipped by
:mod:`ddr_escape.model._controls`. :meth:`Pair.one` serves one play (plain floats),
:meth:`Pair.many` M plays ((M, 5) states in, (M, 4) controls out). Two strategies
that can compute their controls together (the optimal pair: one solve for both)
say so through :meth:`~ddr_escape.sim.Strategy.joint`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..model._controls import clip_many, clip_one
from ..model._policy import MAX_BREAKPOINTS
from ._strategies import KERNEL_FLEE, OptimalEvader, Strategy, as_strategy

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

    from ..model._parameters import GameParameters as Game

__all__ = ["Pair", "breakpoints"]


class Pair:
    """The evader's and the pursuer's strategies of a play (names, objects or callables).

    Parameters
    ----------
    game : Game
    evader, pursuer : str, Strategy or callable
        See :func:`~ddr_escape.sim.as_strategy`.
    dispersal : {"upper", "lower"}
        The built-in optimal strategies' choice on the dispersal surface.

    Attributes
    ----------
    evader, pursuer : Strategy
    exact : bool
        Both optimal for this game with one dispersal choice: the continuous-time play
        is a chain of closed-form segments (:mod:`._engine`).
    dispersal : str
        The optimal evader's dispersal choice (else the argument).
    """

    def __init__(self, game: Game, evader: object, pursuer: object,
                 dispersal: str = "upper") -> None:
        self.game = game
        self.evader: Strategy = as_strategy(game, evader, "evader", dispersal)
        self.pursuer: Strategy = as_strategy(game, pursuer, "pursuer", dispersal)
        self._joint = self.evader.joint(self.pursuer)
        self.exact = self._joint is not None and isinstance(self.evader, OptimalEvader)
        self.dispersal = getattr(self.evader, "dispersal", dispersal)
        self.timeless = bool(self.evader.timeless and self.pursuer.timeless)
        found: list = []
        for fn in (*self.evader.surfaces(), *self.pursuer.surfaces()):
            if fn not in found:
                found.append(fn)
        self.surfaces: tuple = tuple(found)
        """Both strategies' switching surfaces
        (:meth:`~ddr_escape.sim.Strategy.surfaces`)."""

    @property
    def evader_name(self) -> str:
        return self.evader.name

    @property
    def pursuer_name(self) -> str:
        return self.pursuer.name

    def one(self, t: float, state: ArrayLike) -> tuple[float, float, float, float]:
        """Both players' clipped controls (u1, u2, v_p, ψ_p) of one play at time t (s)."""
        if self._joint is not None:
            u1, u2, vp, psi = self._joint.one(t, state)
        else:
            u1, u2 = self.evader.one(t, state)
            vp, psi = self.pursuer.one(t, state)
        return clip_one(self.game, u1, u2, vp, psi)

    def __call__(self, t: float, state: ArrayLike) -> np.ndarray:
        return np.array(self.one(t, state))

    def many(self, t: float, states: np.ndarray) -> np.ndarray:
        """Both players' clipped controls (M, 4) of M plays (states (M, 5)) at time t (s)."""
        if self._joint is not None:
            out = np.array(self._joint.many(t, states), dtype=float)
        else:
            out = np.empty((states.shape[0], 4))
            out[:, :2] = self.evader.many(t, states)
            out[:, 2:] = self.pursuer.many(t, states)
        return clip_many(self.game, out)

    def kink_band(self) -> float:
        """The steering band (rad) of the pair's ``flee`` evader, whose feedback has a kink
        at its edges (:func:`._events.kink_time`), or 0 for any other evader."""
        form = self.evader.kernel_form() if self._joint is None else None
        return float(form[1][2]) if form is not None and form[0] == KERNEL_FLEE else 0.0

    def breakpoints(self, max_time: float) -> list[float]:
        """Both strategies' declared jump times in (0, max_time), s, sorted."""
        return sorted(set(breakpoints(self.evader, max_time))
                      | set(breakpoints(self.pursuer, max_time)))


def breakpoints(strategy: object, max_time: float) -> list[float]:
    """A strategy's declared jump times in (0, ``max_time``), s.

    Raises
    ------
    ValueError
        If it declares more than ``MAX_BREAKPOINTS`` (:mod:`ddr_escape.model._policy`).
    """
    bp = getattr(strategy, "breakpoints", None)
    if bp is None:
        return []
    arr = np.asarray(bp, dtype=float).ravel()
    if arr.size > MAX_BREAKPOINTS:
        raise ValueError(
            f"strategy {getattr(strategy, 'name', strategy)!r} declares {arr.size} "
            f"breakpoints; at most {MAX_BREAKPOINTS} are supported "
            "(ddr_escape.model._policy.MAX_BREAKPOINTS)"
        )
    return [float(v) for v in arr if 0 < v < max_time]
