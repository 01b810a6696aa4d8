"""Terminal conditions, Section IV: the target set, the usable part and its boundary.

The target set (eq. 4) is the circle x² + y² = r_d², parametrised by the terminal
angle s (clockwise from +y): (x, y) = r_d (sin s, cos s), with inward normal
n = (-sin s, -cos s). Along it, min_u max_v n·f = V_d^max - V_r^max |cos s|
(eqs. 5-6), so the usable part (eq. 7) is |cos s| > ρ_v and its boundary (eq. 8)
is |cos s| = ρ_v.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ._constants import TWO_PI
from ._validation import as_real_array, quiet

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

    from ._parameters import GameParameters as Game

__all__ = [
    "in_usable_part",
    "normal_velocity",
    "terminal_point",
    "usable_part",
    "usable_part_boundary",
    "usable_half_width",
]



@quiet
def usable_half_width(game: Game) -> float:
    """arccos(ρ_v): the half-width (rad) of each usable arc, centred at s = 0 and s = π."""
    return float(np.arccos(game.rho_v))


@quiet
def terminal_point(game: Game, s: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """The point r_d (sin s, cos s) of the target set (eq. 4), in m."""
    s = as_real_array("s", s)
    r = game.detection_radius
    return r * np.sin(s), r * np.cos(s)


@quiet
def normal_velocity(game: Game, s: ArrayLike) -> np.ndarray:
    """min_u max_v n·f at terminal angle s, m/s: V_d^max - V_r^max |cos s| (eqs. 5-6).

    The minimum is attained with u1 = u2 = -sgn(cos s) V_r^max and the maximum with
    v1 = V_d^max pointing along n. Negative values are the usable part.
    """
    s = as_real_array("s", s)
    return game.pursuer_speed - game.evader_speed * np.abs(np.cos(s))


@quiet
def in_usable_part(game: Game, s: ArrayLike) -> np.ndarray:
    """Boolean array: whether terminal angle s (rad) is in the usable part, eq. (7)."""
    s = as_real_array("s", s)
    return np.abs(np.cos(s)) > game.rho_v


@quiet
def usable_part(game: Game) -> list[tuple[float, float]]:
    """The usable part as open intervals of s in [0, 2π), eq. (7).

    The arcs |cos s| > ρ_v are centred at s = 0 and s = π with half-width
    a = arccos ρ_v. The one around 0 is split at 0/2π, so the list is
    ``[(0, a), (π - a, π + a), (2π - a, 2π)]``, in increasing order. The endpoints
    0 and 2π denote the same point, which belongs to the usable part; the other
    endpoints form the boundary of the usable part. With ρ_v = 0, a = π/2 and the
    usable part is the whole circle but the two points s = π/2 and 3π/2.
    """
    a = usable_half_width(game)
    return [(0.0, a), (np.pi - a, np.pi + a), (TWO_PI - a, TWO_PI)]


@quiet
def usable_part_boundary(game: Game) -> np.ndarray:
    """The four angles of the boundary of the usable part (eq. 8), increasing, rad.

    ``[a, π - a, π + a, 2π - a]`` with a = arccos ρ_v. For ρ_v = 0 they are
    π/2, π/2, 3π/2, 3π/2: the boundary is the two points s = π/2 and 3π/2, where the
    usable arcs touch.
    """
    a = usable_half_width(game)
    return np.array([a, np.pi - a, np.pi + a, TWO_PI - a])
