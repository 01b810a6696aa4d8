"""The front door: :class:`Game`, the game's parameters with the whole solution as methods.

``Game`` is a :class:`~ddr_escape.model.parameters.GameParameters` (the four
physical parameters of the paper's Section III, validated once) whose methods
delegate to the layer where each equation lives: :mod:`ddr_escape.model.terminal`,
:mod:`ddr_escape.solution.construction`, :mod:`ddr_escape.solution.value`,
:mod:`ddr_escape.solution.feedback` and :mod:`ddr_escape.solution.regions`. It is
a thin facade at the top of the house and imports only downward.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from .model import terminal
from .model.parameters import GameParameters
from .solution import construction, feedback, regions
from .solution import value as _value

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

    from .solution.value import Solution

__all__ = ["Game"]


@dataclass(frozen=True)
class Game(GameParameters):
    """A differential-drive robot escaping a circular detection region: the whole solution.

    ``Game(evader_speed, pursuer_speed, half_axle, detection_radius)`` takes
    V_r^max (m/s), V_d^max (m/s), b (m) and r_d (m), with the rules, units and
    supported range of :class:`~ddr_escape.model.parameters.GameParameters`, and
    raises ``ValueError`` naming the parameter that breaks one.

    Examples
    --------
    >>> game = Game(evader_speed=1.0, pursuer_speed=0.6, half_axle=1.0, detection_radius=2.0)
    >>> round(game.rho_v, 3), game.rho_l
    (0.6, 2.0)
    """

    # ------------------------------------------------------------------ terminal (Sec. IV)
    def usable_part(self) -> list[tuple[float, float]]:
        """Intervals of the terminal angle s in [0, 2π) that form the usable part (eq. 7).

        See :func:`ddr_escape.model.terminal.usable_part`.
        """
        return terminal.usable_part(self)

    def usable_part_boundary(self) -> np.ndarray:
        """The terminal angles s of the boundary of the usable part (eq. 8), in rad.

        See :func:`ddr_escape.model.terminal.usable_part_boundary`.
        """
        return terminal.usable_part_boundary(self)

    def in_usable_part(self, s: ArrayLike) -> np.ndarray:
        """Whether terminal angles s (rad) lie in the usable part (eq. 7)."""
        return terminal.in_usable_part(self, s)

    # ------------------------------------------------------------------ construction (Sec. V)
    def switch_time(self, s: ArrayLike) -> np.ndarray:
        """τ_s(s) of eq. (20), in s.

        See :func:`ddr_escape.solution.construction.switch_time`.
        """
        return construction.switch_time(self, s)

    def intersection_time(self, s: ArrayLike) -> np.ndarray:
        """τ_i(s) of eq. (19), in s.

        See :func:`ddr_escape.solution.construction.intersection_time`.
        """
        return construction.intersection_time(self, s)

    def retro_state(self, s: ArrayLike, tau: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """Reduced state (x, y) in m, ``tau`` s before the end at angle s (eqs. 18, 22).

        See :func:`ddr_escape.solution.construction.retro_state`.
        """
        return construction.retro_state(self, s, tau)

    def retro_costate(self, s: ArrayLike, tau: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """Costate (λ_x, λ_y), scaled so that H = 0 (eqs. 15, 21), in s/m.

        See :func:`ddr_escape.solution.construction.retro_costate`.
        """
        return construction.retro_costate(self, s, tau)

    def end_of_validity(self, s: ArrayLike) -> np.ndarray:
        """Retro time (s) at which the trajectory ending at s stops being optimal.

        See :func:`ddr_escape.solution.construction.end_of_validity`.
        """
        return construction.end_of_validity(self, s)

    # ------------------------------------------------------------------ value (forward)
    def value(self, x: ArrayLike, y: ArrayLike) -> np.ndarray:
        """Time to escape under optimal play from reduced state (x, y), in s.

        See :func:`ddr_escape.solution.value.value`.
        """
        return _value.value(self, x, y)

    def value_and_gradient(
        self, x: ArrayLike, y: ArrayLike, *, dispersal: str = "upper"
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Value (s) and its gradient (∂V/∂x, ∂V/∂y) in s/m: the costate.

        See :func:`ddr_escape.solution.value.value_and_gradient`.
        """
        return _value.value_and_gradient(self, x, y, dispersal=dispersal)

    def solve(self, x: ArrayLike, y: ArrayLike, *, dispersal: str = "upper") -> Solution:
        """Everything about optimal play from (x, y).

        See :func:`ddr_escape.solution.value.solve`.
        """
        return _value.solve(self, x, y, dispersal=dispersal)

    def region(self, x: ArrayLike, y: ArrayLike) -> np.ndarray | _value.Region:
        """Region labels of reduced states (a :class:`~ddr_escape.solution.value.Region` for
        scalars). See :func:`ddr_escape.solution.value.region`."""
        return _value.region(self, x, y)

    def evader_control(
        self, x: ArrayLike, y: ArrayLike, **kwargs
    ) -> tuple[np.ndarray, np.ndarray]:
        """Optimal wheel speeds (u1, u2) in m/s.

        See :func:`ddr_escape.solution.feedback.evader_control`.
        """
        return feedback.evader_control(self, x, y, **kwargs)

    def pursuer_control(
        self, x: ArrayLike, y: ArrayLike, **kwargs
    ) -> tuple[np.ndarray, np.ndarray]:
        """Optimal (v1, v2) in reduced space.

        See :func:`ddr_escape.solution.feedback.pursuer_control`.
        """
        return feedback.pursuer_control(self, x, y, **kwargs)

    # ------------------------------------------------------------------ characterization (Sec. VI)
    def region_fractions(self) -> dict[str, float]:
        """Area fractions of the disk by region (``rotation``, ``primary``).

        See :func:`ddr_escape.solution.regions.region_fractions`.
        """
        return regions.region_fractions(self)
