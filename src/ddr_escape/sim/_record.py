"""What the play engine records: per-play accumulators, pieces of motion, the controls asked.

:class:`Out` gathers, row by row, what :func:`~._engine.play` returns (:class:`Plays`):
escape and end times, final states, step counts and the time spent in each phase
(read off the wheel speeds as :data:`~._result.PHASES` says), and, when asked, each
play's :class:`Track` of :class:`Piece` s (held arcs or Runge-Kutta steps) from which
:func:`~._simulator.simulate` samples its trajectory. :func:`controls_of` asks a
:class:`~._pair.Pair` for the controls of M plays, each at its own time.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from ..model._parameters import GameParameters as Game
    from ._pair import Pair

__all__ = ["Out", "Piece", "Plays", "Track", "controls_of", "default_horizon"]

_ONE_BY_ONE = 2  # at most this many rows: strategies are asked one play at a time


@dataclass
class Piece:
    """A stretch [t0, t0 + duration] of one play with its motion.

    ``kind`` "arc": constant ``controls`` from the realistic ``state``; "hold": the same,
    one period of the short holds that follow a sliding mode (its control changes are
    the sliding mode's chattering, not switches); "rk": a Runge-Kutta step, ``state`` and
    ``end`` its reduced coordinates and ``rates`` the rates at both ends (Hermite
    interpolation).
    """

    kind: str
    t0: float
    duration: float
    state: np.ndarray
    controls: np.ndarray | None = None
    end: np.ndarray | None = None
    rates: tuple[np.ndarray, np.ndarray] | None = None


@dataclass
class Track:
    """The recorded pieces of one play, and the switch instants (s) of its controls."""

    pieces: list[Piece] = field(default_factory=list)
    switches: list[float] = field(default_factory=list)
    holds: list[tuple[float, float]] = field(default_factory=list)


@dataclass
class Plays:
    """What :func:`~ddr_escape.sim.play` returns: arrays with one entry per play."""

    escape_time: np.ndarray  # s, NaN where none
    end_time: np.ndarray  # s
    final: np.ndarray  # (N, 5) realistic
    steps: np.ndarray  # int
    rotation_time: np.ndarray
    translation_time: np.ndarray
    other_time: np.ndarray
    horizon: np.ndarray
    tracks: list[Track] | None = None


def default_horizon(game: Game, v0: np.ndarray) -> np.ndarray:
    """The default horizon of plays from value ``v0`` (s): 10 V(x_0) + r_d / (V_r - V_d)."""
    return 10.0 * v0 + game.detection_radius / (game.evader_speed - game.pursuer_speed)


class Out:
    """The per-play accumulators of one call."""

    def __init__(self, game: Game, s0: np.ndarray, record: bool) -> None:
        n = s0.shape[0]
        self.game = game
        self.escape = np.full(n, np.nan)
        self.t = np.zeros(n)
        self.final = s0.copy()
        self.steps = np.zeros(n, dtype=np.int64)
        self.rot, self.trans, self.other = np.zeros(n), np.zeros(n), np.zeros(n)
        self.tracks = [Track() for _ in range(n)] if record else None

    def phases(self, rows: np.ndarray, controls: np.ndarray, length: np.ndarray) -> None:
        """Add each row's ``length`` (s) to the phase its wheel speeds say (_result.PHASES)."""
        tol = 1e-9 * self.game.evader_speed
        still = np.abs(controls[:, 0] + controls[:, 1]) <= tol
        straight = np.abs(controls[:, 0] - controls[:, 1]) <= tol
        rotating = still & ~straight
        translating = straight & ~still
        self.rot[rows] += np.where(rotating, length, 0.0)
        self.trans[rows] += np.where(translating, length, 0.0)
        self.other[rows] += np.where(rotating | translating, 0.0, length)
        self.steps[rows] += 1

    def phase_one(self, row: int, controls, length: float) -> None:
        """:meth:`phases` for one play, in floats (the same rule)."""
        tol = 1e-9 * self.game.evader_speed
        still = abs(controls[0] + controls[1]) <= tol
        straight = abs(controls[0] - controls[1]) <= tol
        if still and not straight:
            self.rot[row] += length
        elif straight and not still:
            self.trans[row] += length
        else:
            self.other[row] += length
        self.steps[row] += 1

    def arcs(self, rows, t, states, controls, length, kind: str = "arc") -> None:
        """Record held arcs (``kind`` "arc", or "hold" in a window of holds)."""
        if self.tracks is not None:
            for i, r in enumerate(rows):
                self.tracks[r].pieces.append(Piece(kind, float(t[i]), float(length[i]),
                                                   states[i].copy(), controls[i].copy()))

    def rk(self, rows, t, z0, z1, f0, f1, length) -> None:
        """Record accepted Runge-Kutta steps (reduced coordinates and end rates)."""
        if self.tracks is not None:
            for k, r in enumerate(rows):
                self.tracks[r].pieces.append(Piece("rk", float(t[k]), float(length[k]),
                                                   z0[k].copy(), None, z1[k].copy(),
                                                   (f0[k].copy(), f1[k].copy())))

    def result(self, horizon: np.ndarray) -> Plays:
        return Plays(self.escape, self.t, self.final, self.steps, self.rot, self.trans,
                     self.other, horizon, self.tracks)


def controls_of(pair: Pair, t: np.ndarray, states: np.ndarray) -> np.ndarray:
    """The pair's clipped controls (M, 4) of M plays at their own times t (M,)."""
    m = states.shape[0]
    if m <= _ONE_BY_ONE or not (pair.timeless or np.all(t == t[0])):
        out = np.empty((m, 4))
        for i in range(m):
            out[i] = pair.one(float(t[i]), states[i])
        return out
    return pair.many(float(t[0]) if m else 0.0, states)


