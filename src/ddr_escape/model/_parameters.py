"""The game's four physical parameters, their rules and the paper's two ratios.

:class:`GameParameters` holds V_r^max, V_d^max, b and r_d of the paper's
Section III, validates them once (the paper's rules and the supported ranges of
:mod:`ddr_escape.model._policy`) and derives ρ_v, ρ_l and the turn rate. Every
function of the lower layers takes one of these; :class:`ddr_escape.Game`, the
front door, is a ``GameParameters`` with the whole solution as methods.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from typing import Self

from . import _policy as policy
from ._validation import check_real_scalar

__all__ = ["GameParameters", "unit_game"]

_NAMES = ("evader_speed", "pursuer_speed", "half_axle", "detection_radius")


@dataclass(frozen=True)
class GameParameters:
    """A differential-drive robot escaping a circular detection region: the parameters.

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
        If a parameter is not a finite real number or breaks its rule, or the
        game lies outside the supported range: V_r^max, b and r_d in
        [:data:`~ddr_escape.model._policy.MIN_SCALE`, :data:`~ddr_escape.model._policy.MAX_SCALE`],
        ρ_v <= :data:`~ddr_escape.model._policy.MAX_RHO_V` and
        ρ_l <= :data:`~ddr_escape.model._policy.MAX_RHO_L`. The message names the
        parameter and the rule.
    """

    evader_speed: float
    pursuer_speed: float
    half_axle: float
    detection_radius: float

    def __post_init__(self) -> None:
        for name in _NAMES:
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
        self._check_supported()

    def _check_supported(self) -> None:
        """Refuse valid games outside the supported range (:mod:`ddr_escape.model._policy`)."""
        lo, hi = policy.MIN_SCALE, policy.MAX_SCALE
        for name in ("evader_speed", "half_axle", "detection_radius"):
            value = getattr(self, name)
            if not lo <= value <= hi:
                raise ValueError(
                    f"{name} must be between {lo:g} and {hi:g} (the supported range), "
                    f"got {value!r}"
                )
        # a ratio at its limit, built as limit x scale (from_ratios, the --rho-v flags),
        # reads back a few ulps off: within LIMIT_ULPS ulps counts as at the limit
        slack = 1.0 + policy.LIMIT_ULPS * policy.EPS
        if self.rho_v > policy.MAX_RHO_V * slack:
            raise ValueError(
                f"rho_v = pursuer_speed / evader_speed must be <= {policy.MAX_RHO_V!r} (the "
                "supported range: closer to 1 the times, ~1/(1 - rho_v), lose their "
                f"precision), got {self.rho_v!r}"
            )
        if self.rho_l > policy.MAX_RHO_L * slack:
            raise ValueError(
                f"rho_l = detection_radius / half_axle must be <= {policy.MAX_RHO_L:g} (the "
                f"supported range), got {self.rho_l!r}"
            )

    # ------------------------------------------------------------------ constructors
    @classmethod
    def from_ratios(
        cls,
        rho_v: float,
        rho_l: float,
        evader_speed: float = 1.0,
        half_axle: float = 1.0,
    ) -> Self:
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
    def paper(cls) -> Self:
        """The game of the paper's Section VII: V_r=1 m/s, V_d=0.6 m/s, b=1 m, r_d=2 m."""
        return cls(**policy.DEFAULT_GAME)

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

    def as_dict(self) -> dict[str, float]:
        """The four parameters by name (m/s, m/s, m, m), e.g. for JSON output."""
        return {name: getattr(self, name) for name in _NAMES}


@lru_cache(maxsize=256)
def unit_game(game: GameParameters) -> GameParameters:
    """The same game in units of b and b/V_r: V_r = 1, b = 1, V_d = ρ_v, r_d = ρ_l.

    The solution depends on the parameters only through ρ_v and ρ_l; solving in
    these units and scaling back (lengths by b, times by b/V_r) keeps every
    intermediate quantity of order one whatever the physical scale.
    """
    return GameParameters(1.0, game.rho_v, 1.0, game.rho_l)
