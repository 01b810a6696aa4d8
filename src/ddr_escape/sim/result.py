"""The result of a simulated play, and its files: CSV (one row per sample) and JSON."""

from __future__ import annotations

import csv
import json
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..model.parameters import GameParameters as Game

__all__ = ["SimulationResult"]

_CSV_COLUMNS = (
    "t",
    "xp",
    "yp",
    "xe",
    "ye",
    "theta_e",
    "x",
    "y",
    "u1",
    "u2",
    "pursuer_speed",
    "pursuer_heading",
    "phase",
)


@dataclass(frozen=True, eq=False)
class SimulationResult:
    """One simulated play.

    Attributes
    ----------
    times : ndarray, shape (N,)
        Sample times, s, increasing from 0. They include every exact switch
        instant (:attr:`switch_times`) and the escape instant.
    states : ndarray, shape (N, 5)
        Realistic states (x_p, y_p, x_e, y_e, θ_e) of eq. (1), m and rad.
    reduced : ndarray, shape (N, 2)
        Reduced states (x, y) of eq. (2), m.
    controls : ndarray, shape (N, 4)
        (u1, u2, v_p, ψ_p): wheel speeds (m/s), pursuer speed (m/s) and world
        heading (rad in [0, 2π)) in force from each sample on (at the escape
        instant, the controls in force just before it). Clipped to the
        admissible sets.
    phases : tuple of str
        Region of each sample's reduced state, :class:`~ddr_escape.solution.value.Region`
        names in lower case ("primary", "rotation", "transition", "dispersal",
        "escaped").
    escape_time : float or None
        Time of escape, s; None if the evader had not escaped by ``max_time``.
    escape_angle : float or None
        Terminal angle s (rad in [0, 2π), clockwise from +y, eq. 4) of the
        reduced state at the escape; None if no escape.
    escape_on_usable_part : bool or None
        Whether the escape point lies on the usable part (eq. 7). False only when
        a non-optimal pursuer let the state cross the circle elsewhere.
    switch_times : ndarray
        Instants (s) at which the controls changed: phase switches of the exact
        integrator, changes of the held value of the sampled one, strategy
        breakpoints of the ODE one.
    game : Game
    evader, pursuer : str
        The strategies' names.
    method : {"exact", "sampled", "ode"}
        The integrator used (see the module docstring).
    control_period : float or None
        The zero-order-hold period T (s), None for continuous feedback.
    max_time : float
        The horizon (s).
    """

    times: np.ndarray
    states: np.ndarray
    reduced: np.ndarray
    controls: np.ndarray
    phases: tuple[str, ...]
    escape_time: float | None
    escape_angle: float | None
    escape_on_usable_part: bool | None
    switch_times: np.ndarray
    game: Game
    evader: str
    pursuer: str
    method: str
    control_period: float | None
    max_time: float
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def escaped(self) -> bool:
        """Whether the evader escaped before ``max_time``."""
        return self.escape_time is not None

    def to_dict(self) -> dict[str, Any]:
        """A JSON-serialisable dict: metadata and one list per column (SI units)."""
        g = self.game
        return {
            "game": g.as_dict(),
            "evader": self.evader,
            "pursuer": self.pursuer,
            "method": self.method,
            "control_period": self.control_period,
            "max_time": self.max_time,
            "escape_time": self.escape_time,
            "escape_angle": self.escape_angle,
            "escape_on_usable_part": self.escape_on_usable_part,
            "switch_times": self.switch_times.tolist(),
            "times": self.times.tolist(),
            "states": self.states.tolist(),
            "reduced": self.reduced.tolist(),
            "controls": self.controls.tolist(),
            "phases": list(self.phases),
        }

    def to_json(self, path: str | Any) -> None:
        """Write :meth:`to_dict` as JSON to ``path``."""
        with open(path, "w", encoding="utf-8") as fh:
            json.dump(self.to_dict(), fh)

    def to_csv(self, path: str | Any) -> None:
        """Write one row per sample to ``path``.

        Columns: t (s), xp, yp, xe, ye (m), theta_e (rad), x, y (m, reduced),
        u1, u2 (m/s), pursuer_speed (m/s), pursuer_heading (rad), phase.
        """
        with open(path, "w", newline="", encoding="utf-8") as fh:
            w = csv.writer(fh)
            w.writerow(_CSV_COLUMNS)
            for k in range(self.times.size):
                w.writerow(
                    [
                        repr(float(self.times[k])),
                        *(repr(float(v)) for v in self.states[k]),
                        *(repr(float(v)) for v in self.reduced[k]),
                        *(repr(float(v)) for v in self.controls[k]),
                        self.phases[k],
                    ]
                )
