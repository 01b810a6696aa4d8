"""The game's parameters: the ``Game`` object that every other module works from.

A ``Game`` holds the four physical parameters of the paper's Section III,
V_r^max, V_d^max, b and r_d, validates them once, and offers the whole solution as
methods that delegate to the module where each equation lives (``terminal``,
``construction``, ``surfaces``, ``value``, ``feedback``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ._validation import check_real_scalar

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

__all__ = ["Game"]


@dataclass(frozen=True)
class Game:
    """A differential-drive robot escaping a circular detection region.

    Parameters
    ----------
    evader_speed : float
        V_r^max, the largest wheel speed of the robot (the evader), in m/s. It is
        also the robot's largest translational speed. Must be > 0.
    pursuer_speed : float
        V_d^max, the largest speed of the detection region's centre (the
        pursuer), in m/s. Must satisfy 0 <= pursuer_speed < evader_speed.
    half_axle : float
        b, the distance from the robot's centre to each wheel, in m. Must be > 0.
    detection_radius : float
        r_d, the radius of the detection region, in m. Must exceed ``half_axle``.

    Raises
    ------
    ValueError
        If a parameter is not a finite real number or breaks its rule.

    Examples
    --------
    >>> game = Game(evader_speed=1.0, pursuer_speed=0.6, half_axle=1.0, detection_radius=2.0)
    >>> round(game.rho_v, 3), game.rho_l
    (0.6, 2.0)
    """

    evader_speed: float
    pursuer_speed: float
    half_axle: float
    detection_radius: float

    def __post_init__(self) -> None:
        names = ("evader_speed", "pursuer_speed", "half_axle", "detection_radius")
        for name in names:
            object.__setattr__(self, name, check_real_scalar(name, getattr(self, name)))
        if self.evader_speed <= 0:
            raise ValueError(f"evader_speed must be > 0, got {self.evader_speed!r}")
        if self.pursuer_speed < 0:
            raise ValueError(f"pursuer_speed must be >= 0, got {self.pursuer_speed!r}")
        if self.pursuer_speed >= self.evader_speed:
            raise ValueError(
                "pursuer_speed must be < evader_speed (the region must be slower than the "
                f"robot), got pursuer_speed={self.pursuer_speed!r} >= "
                f"evader_speed={self.evader_speed!r}"
            )
        if self.half_axle <= 0:
            raise ValueError(f"half_axle must be > 0, got {self.half_axle!r}")
        if self.detection_radius <= self.half_axle:
            raise ValueError(
                "detection_radius must be > half_axle (r_d > b), got "
                f"detection_radius={self.detection_radius!r} <= half_axle={self.half_axle!r}"
            )

    # ------------------------------------------------------------------ constructors
    @classmethod
    def from_ratios(
        cls,
        rho_v: float,
        rho_l: float,
        evader_speed: float = 1.0,
        half_axle: float = 1.0,
    ) -> Game:
        """Build a game from the paper's ratios.

        Parameters
        ----------
        rho_v : float
            rho_v = V_d^max / V_r^max, in [0, 1).
        rho_l : float
            rho_l = r_d / b, > 1.
        evader_speed : float, optional
            V_r^max in m/s (default 1).
        half_axle : float, optional
            b in m (default 1).
        """
        rho_v = check_real_scalar("rho_v", rho_v)
        rho_l = check_real_scalar("rho_l", rho_l)
        if not 0 <= rho_v < 1:
            raise ValueError(f"rho_v must be in [0, 1), got {rho_v!r}")
        if rho_l <= 1:
            raise ValueError(f"rho_l must be > 1, got {rho_l!r}")
        evader_speed = check_real_scalar("evader_speed", evader_speed)
        half_axle = check_real_scalar("half_axle", half_axle)
        return cls(evader_speed, rho_v * evader_speed, half_axle, rho_l * half_axle)

    @classmethod
    def paper(cls) -> Game:
        """The game of the paper's Section VII: V_r=1 m/s, V_d=0.6 m/s, b=1 m, r_d=2 m."""
        return cls(1.0, 0.6, 1.0, 2.0)

    # ------------------------------------------------------------------ ratios
    @property
    def rho_v(self) -> float:
        """rho_v = V_d^max / V_r^max, the players' speed ratio (dimensionless)."""
        return self.pursuer_speed / self.evader_speed

    @property
    def rho_l(self) -> float:
        """rho_l = r_d / b, the detection radius over the half-axle (dimensionless)."""
        return self.detection_radius / self.half_axle

    @property
    def turn_rate(self) -> float:
        """V_r^max / b, the robot's largest rate of rotation in place, in rad/s."""
        return self.evader_speed / self.half_axle

    # ------------------------------------------------------------------ terminal (Sec. IV)
    def usable_part(self) -> list[tuple[float, float]]:
        """Intervals of the terminal angle s in [0, 2π) that form the usable part (eq. 7).

        See :func:`ddr_escape.terminal.usable_part`.
        """
        from .terminal import usable_part

        return usable_part(self)

    def usable_part_boundary(self) -> np.ndarray:
        """The terminal angles s of the boundary of the usable part (eq. 8), in rad.

        See :func:`ddr_escape.terminal.usable_part_boundary`.
        """
        from .terminal import usable_part_boundary

        return usable_part_boundary(self)

    def in_usable_part(self, s: ArrayLike) -> np.ndarray:
        """Whether terminal angles s (rad) lie in the usable part (eq. 7)."""
        from .terminal import in_usable_part

        return in_usable_part(self, s)

    # ------------------------------------------------------------------ construction (Sec. V)
    def switch_time(self, s: ArrayLike) -> np.ndarray:
        """τ_s(s) of eq. (20), in s. See :func:`ddr_escape.construction.switch_time`."""
        from .construction import switch_time

        return switch_time(self, s)

    def intersection_time(self, s: ArrayLike) -> np.ndarray:
        """τ_i(s) of eq. (19), in s. See :func:`ddr_escape.construction.intersection_time`."""
        from .construction import intersection_time

        return intersection_time(self, s)

    def retro_state(self, s: ArrayLike, tau: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """Reduced state (x, y) in m, ``tau`` s before the end at angle s (eqs. 18, 22).

        See :func:`ddr_escape.construction.retro_state`.
        """
        from .construction import retro_state

        return retro_state(self, s, tau)

    def retro_costate(self, s: ArrayLike, tau: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """Costate (λ_x, λ_y), scaled so that H = 0 (eqs. 15, 21), in s/m.

        See :func:`ddr_escape.construction.retro_costate`.
        """
        from .construction import retro_costate

        return retro_costate(self, s, tau)

    def end_of_validity(self, s: ArrayLike) -> np.ndarray:
        """Retro time (s) at which the trajectory ending at s stops being optimal.

        See :func:`ddr_escape.construction.end_of_validity`.
        """
        from .construction import end_of_validity

        return end_of_validity(self, s)

    # ------------------------------------------------------------------ value (forward)
    def value(self, x: ArrayLike, y: ArrayLike) -> np.ndarray:
        """Time to escape under optimal play from reduced state (x, y), in s.

        See :func:`ddr_escape.value.value`.
        """
        from .value import value

        return value(self, x, y)

    def value_and_gradient(
        self, x: ArrayLike, y: ArrayLike, *, dispersal: str = "upper"
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Value (s) and its gradient (∂V/∂x, ∂V/∂y) in s/m: the costate.

        See :func:`ddr_escape.value.value_and_gradient`.
        """
        from .value import value_and_gradient

        return value_and_gradient(self, x, y, dispersal=dispersal)

    def solve(self, x: ArrayLike, y: ArrayLike, *, dispersal: str = "upper"):
        """Everything about optimal play from (x, y). See :func:`ddr_escape.value.solve`."""
        from .value import solve

        return solve(self, x, y, dispersal=dispersal)

    def region(self, x: ArrayLike, y: ArrayLike) -> np.ndarray:
        """Region labels of reduced states. See :func:`ddr_escape.value.region`."""
        from .value import region

        return region(self, x, y)

    def evader_control(self, x: ArrayLike, y: ArrayLike, **kwargs) -> tuple[np.ndarray, np.ndarray]:
        """Optimal wheel speeds (u1, u2) in m/s. See :func:`ddr_escape.feedback.evader_control`."""
        from .feedback import evader_control

        return evader_control(self, x, y, **kwargs)

    def pursuer_control(
        self, x: ArrayLike, y: ArrayLike, **kwargs
    ) -> tuple[np.ndarray, np.ndarray]:
        """Optimal (v1, v2) in reduced space. See :func:`ddr_escape.feedback.pursuer_control`."""
        from .feedback import pursuer_control

        return pursuer_control(self, x, y, **kwargs)

    # ------------------------------------------------------------------ characterization (Sec. VI)
    def region_fractions(self) -> dict[str, float]:
        """Area fractions of the disk by region (``rotation``, ``primary``).

        See :func:`ddr_escape.characterization.region_fractions`.
        """
        from .characterization import region_fractions

        return region_fractions(self)
