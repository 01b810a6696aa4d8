"""The result of many plays at once: :class:`BatchPlays`, arrays with one entry per play.

Returned by :func:`ddr_escape.sim.simulate_many`. Every array is read-only, and
the i-th entry of each belongs to the i-th input state.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from ..model._parameters import GameParameters as Game

__all__ = ["BatchPlays"]


@dataclass(frozen=True)
class BatchPlays:
    """N plays of the game, one entry per play (all arrays of shape (N,) unless noted).

    Attributes
    ----------
    escape_time : ndarray
        When the evader escaped, s; **NaN** where it did not escape within
        ``max_time`` (0 for a play that starts escaped). Equal, play by play, to
        ``simulate(...).escape_time`` (None there).
    escaped : ndarray of bool
        Whether the play ended in an escape.
    end_time : ndarray
        Where the play stopped, s: the escape time, else the horizon ``max_time``.
    rotation_time : ndarray
        Time the evader spent rotating in place (u1 = -u2 != 0), s.
    translation_time : ndarray
        Time spent translating (u1 = u2 != 0), s.
    other_time : ndarray
        Time spent on arcs or stopped (any other wheel speeds), s; the three phase
        times add up to ``end_time``. Phases are read off the applied wheel speeds,
        with equalities to 1e-9 V_r, as :data:`ddr_escape.sim._result.PHASES`.
    final_states : ndarray, shape (N, 5)
        (x_p, y_p, x_e, y_e, θ_e) at ``end_time`` (m, m, m, m, rad).
    escape_angle : ndarray
        Terminal angle s in [0, 2π) (rad, clockwise from the robot's heading) of the
        reduced state at the escape; NaN where the play did not escape.
    escape_on_usable_part : ndarray of bool
        The escape was on the usable part |y| > ρ_v r_d (eqs. 4, 7); False where the
        play did not escape (see :mod:`ddr_escape.sim._simulator` for the other escapes).
    steps : ndarray of int
        Segments of constant controls the play took (``extra["steps"]`` of ``simulate``;
        0 for a play that starts escaped).
    max_time : ndarray
        The horizon of each play, s (the default depends on the start).
    game : Game
    evader, pursuer : str
        The strategies' names.
    method : {"exact", "sampled"}
        The integrator: closed-form segments of optimal play, or zero-order hold.
    control_period : float or None
        The hold period T, s (None for ``"exact"``).
    dispersal : str
        The optimal strategies' choice on the dispersal surface.
    """

    escape_time: np.ndarray
    escaped: np.ndarray
    end_time: np.ndarray
    rotation_time: np.ndarray
    translation_time: np.ndarray
    other_time: np.ndarray
    final_states: np.ndarray
    escape_angle: np.ndarray
    escape_on_usable_part: np.ndarray
    steps: np.ndarray
    max_time: np.ndarray
    game: Game
    evader: str
    pursuer: str
    method: str
    control_period: float | None
    dispersal: str

    def __post_init__(self) -> None:
        for value in self.__dict__.values():
            if isinstance(value, np.ndarray):
                value.flags.writeable = False

    def __len__(self) -> int:
        """N, the number of plays."""
        return int(self.escape_time.shape[0])

    def summary(self) -> dict[str, float | int]:
        """Counts and means over the plays: a quick look at a batch.

        Returns
        -------
        dict
            ``plays``, ``escaped`` (counts), ``mean_escape_time`` (s, over the
            escaped plays; NaN if none), ``mean_rotation_time`` and
            ``mean_translation_time`` (s, over all plays; NaN if there are none).
        """
        n = len(self)
        hit = self.escape_time[self.escaped]
        return {
            "plays": n,
            "escaped": int(self.escaped.sum()),
            "mean_escape_time": float(hit.mean()) if hit.size else float("nan"),
            "mean_rotation_time": float(self.rotation_time.mean()) if n else float("nan"),
            "mean_translation_time": float(self.translation_time.mean()) if n else float("nan"),
        }
