"""The game of several detection regions: :class:`MultiGame`, its parameters and its bounds.

One differential-drive robot (wheel speeds in [-V_r, V_r], half-axle b) and N
detection regions; region i has radius r_i and its centre moves at speed at
most V_i < V_r. The robot is under surveillance while it is inside at least one
region and escapes when it is outside all of them at once; it minimises the
escape time and the regions together maximise it (docs/multi.md).

The reduced state is the N centres in the robot's frame of eq. (2) (robot at the
origin heading +y, x to its right), an array of shape (..., N, 2). Region i on
its own is the single-region game ``GameParameters(V_r, V_i, b, r_i)`` of the
paper, solved exactly by :mod:`ddr_escape.solution`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..model._parameters import GameParameters
from ..model._validation import as_real_array, check_real_scalar
from ._bounds import OpenLoopPlan, certified_bounds, lower_bound, open_loop_plan
from ._numerical import NumericalValue, numerical_value

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

__all__ = ["MultiGame"]


@dataclass(frozen=True, init=False)
class MultiGame:
    """A robot escaping N cooperating circular detection regions.

    Parameters
    ----------
    evader_speed : float
        V_r, the robot's largest wheel speed (and translational speed), m/s; > 0.
    half_axle : float
        b, the robot's half-axle, m; > 0.
    regions : sequence of (speed, radius)
        For each region its largest speed V_i (m/s, 0 <= V_i < V_r) and its radius
        r_i (m, r_i > b). At least one region. Each must be a valid single-region
        game of the supported range (:mod:`ddr_escape.model._policy`).

    Raises
    ------
    ValueError
        Naming the parameter (``regions[i].speed``, ``regions[i].radius``, ...)
        and the rule it breaks.

    Attributes
    ----------
    games : tuple of GameParameters
        Region i on its own: ``GameParameters(V_r, V_i, b, r_i)``.
    """

    evader_speed: float
    half_axle: float
    regions: tuple[tuple[float, float], ...]
    games: tuple[GameParameters, ...]

    def __init__(
        self, evader_speed: float, half_axle: float, regions: Sequence[Sequence[float]]
    ) -> None:
        vr = check_real_scalar("evader_speed", evader_speed)
        b = check_real_scalar("half_axle", half_axle)
        if vr <= 0:
            raise ValueError(f"evader_speed must be > 0, got {vr!r}")
        if b <= 0:
            raise ValueError(f"half_axle must be > 0, got {b!r}")
        if isinstance(regions, np.ndarray):
            regions = regions.tolist()
        if isinstance(regions, str | bytes) or not isinstance(regions, Sequence):
            raise ValueError(
                "regions must be a sequence of (speed, radius) pairs, got "
                f"{type(regions).__name__}"
            )
        if len(regions) == 0:
            raise ValueError("regions must hold at least one (speed, radius) pair, got none")
        pairs: list[tuple[float, float]] = []
        games: list[GameParameters] = []
        for i, region in enumerate(regions):
            if isinstance(region, np.ndarray):
                region = region.tolist()
            if isinstance(region, str | bytes) or not isinstance(region, Sequence) or len(
                region
            ) != 2:
                raise ValueError(f"regions[{i}] must be a (speed, radius) pair, got {region!r}")
            speed = check_real_scalar(f"regions[{i}].speed", region[0])
            radius = check_real_scalar(f"regions[{i}].radius", region[1])
            try:
                game = GameParameters(vr, speed, b, radius)
            except ValueError as exc:
                message = str(exc)
                message = message.replace("pursuer_speed", f"regions[{i}].speed")
                message = message.replace("detection_radius", f"regions[{i}].radius")
                raise ValueError(message) from None
            pairs.append((speed, radius))
            games.append(game)
        object.__setattr__(self, "evader_speed", vr)
        object.__setattr__(self, "half_axle", b)
        object.__setattr__(self, "regions", tuple(pairs))
        object.__setattr__(self, "games", tuple(games))

    # ------------------------------------------------------------------ properties
    @property
    def n_regions(self) -> int:
        """N, the number of regions."""
        return len(self.regions)

    @property
    def speeds(self) -> np.ndarray:
        """V_i of every region, m/s, shape (N,)."""
        return np.array([s for s, _ in self.regions])

    @property
    def radii(self) -> np.ndarray:
        """r_i of every region, m, shape (N,)."""
        return np.array([r for _, r in self.regions])

    @property
    def turn_rate(self) -> float:
        """V_r / b, the robot's largest rate of rotation in place, rad/s."""
        return self.evader_speed / self.half_axle

    def as_dict(self) -> dict[str, object]:
        """The parameters by name, e.g. for JSON output."""
        return {
            "evader_speed": self.evader_speed,
            "half_axle": self.half_axle,
            "regions": [{"speed": s, "radius": r} for s, r in self.regions],
        }

    # ------------------------------------------------------------------ input
    def check_centres(self, centres: ArrayLike, name: str = "centres") -> np.ndarray:
        """``centres`` as a float64 array of shape (..., N, 2), or ``ValueError``."""
        arr = as_real_array(name, centres)
        n = self.n_regions
        if arr.ndim < 2 or arr.shape[-2:] != (n, 2):
            raise ValueError(
                f"{name} must have shape (..., {n}, 2) (the reduced (x, y) of each of the "
                f"{n} regions' centres, m), got shape {arr.shape}"
            )
        return arr

    # ------------------------------------------------------------------ bounds
    def single_values(self, centres: ArrayLike) -> np.ndarray:
        """V_i(p_i): each region's exact single-region value, s, shape (..., N)."""
        return lower_bound(self, self.check_centres(centres), reduce=False)

    def lower_bound(self, centres: ArrayLike) -> np.ndarray:
        """max_i V_i(p_i), s, shape (...): a lower bound on the value (docs/multi.md)."""
        return lower_bound(self, self.check_centres(centres))

    def plan(self, centres: ArrayLike) -> OpenLoopPlan:
        """The best open-loop plan "turn in place by α, then drive straight at full speed".

        Its time is the upper bound on the value; see
        :func:`ddr_escape.multi.open_loop_plan`.
        """
        return open_loop_plan(self, self.check_centres(centres))

    def upper_bound(self, centres: ArrayLike) -> np.ndarray:
        """The open-loop plan's guaranteed escape time, s, shape (...)."""
        return self.plan(centres).time

    def bounds(self, centres: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """Certified bounds (lower, upper) on the value at reduced states, s.

        Parameters
        ----------
        centres : array_like, shape (..., N, 2)
            Reduced positions of the N centres, m.

        Returns
        -------
        lower, upper : ndarray, shape (...)
            ``lower = max_i V_i(p_i)`` (the regions playing their single-region
            optima guarantee it) and ``upper`` (the open-loop plan of
            :meth:`plan` guarantees it against any regions). NaN for non-finite
            input. Both are rounded outward by
            :data:`~ddr_escape.model._policy.BOUND_ULPS` ulps, so that
            ``lower <= upper`` always holds (:func:`._bounds.certified_bounds`).
            Proofs in docs/multi.md.
        """
        return certified_bounds(self, self.check_centres(centres))

    # ------------------------------------------------------------------ value
    def numerical_value(self, grid_points: int | None = None, *,
                        backend: str = "numpy") -> NumericalValue:
        """The numerical value on a grid, inside the certified bounds (N = 1 or 2).

        A thin call of :func:`ddr_escape.multi._numerical.numerical_value` (monotone
        semi-Lagrangian scheme, Dirichlet data where the bounds agree, projection
        into them elsewhere; docs/multi.md, "The numerical value"). ``grid_points``
        is the number of nodes per axis (odd); None is the default grid, the one
        that meets the targets of the convergence study. The result's
        ``value(centres)`` takes centres of shape (..., N, 2) and its ``error`` is
        the stated error, s. ``backend``: ``"numpy"`` (default) or ``"jax"`` (the
        same solve in ``jax.numpy``, on a GPU if jax sees one; the ``hji`` extra;
        docs/multi.md, "GPU").
        """
        return numerical_value(self, grid_points, backend=backend)
