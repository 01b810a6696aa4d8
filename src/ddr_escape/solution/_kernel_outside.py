"""The optimal pursuer's heading continued outside the disk, for an integrator's stages.

One function, in what numba compiles (floats and ``math``, as
:mod:`ddr_escape.solution._kernel`, whose primary closed form it continues):
:func:`outside_heading_one`, read by the optimal strategies of :mod:`ddr_escape.sim`
(their ``one`` and ``many`` and the compiled stage, :mod:`ddr_escape.sim._stage_controls`)
where the game is over, so that the stages of a
step that leaves the disk read one smooth field. The game's feedback and value outside
(:func:`._kernel.play_one`: the pursuer heads at the robot) are not changed.
"""

from __future__ import annotations

import math

from ..model._policy import CIRCLE_ULPS, EPS
from ._compensated import circle_gap, product_difference
from ._kernel import radius, unfold

__all__ = ["outside_heading_one"]


def outside_heading_one(x: float, y: float, b: float, rd: float, rho: float,
                        upper: bool):
    """(p_x, p_y): the primary region's pursuer heading continued outside the disk, or NaNs.

    For the stages of an integrator's step that leaves the disk (:mod:`ddr_escape.sim`),
    not for the play: at a reduced state (x, y), m, beyond the circle (where
    :func:`._kernel.play_one` says the game is over and heads the pursuer at the robot,
    -(x, y)/r, which meets the inside field with a kink), the closed form of
    :func:`._kernel.play_controls_one`'s primary branch with eq. (18)'s root continued past
    τ = 0: with X, Y = |x|/b, |y|/b and c = X² + Y² − r_d² > 0, the root
    τ = −c/(h + √(h² − (1 − ρ_v²) c)) < 0, h = Y − r_d ρ_v (units b, compensated as
    :func:`._kernel.primary_one` does next to the circle), the same analytic function of the state
    as inside, so a step's stages on both sides read one smooth field. At the circle it is
    -(x, y)/r, play_one's answer there. Defined next to the usable part (h > 0, a real
    root, Y + τ > 0, |x|, |y| <= 2 r_d) and only beyond play_one's rounding of the circle
    (r > r_d (1 + CIRCLE_ULPS ε)); elsewhere (NaN, NaN): the caller keeps play_one's. ``rd``
    in m, ``rho`` = ρ_v, ``upper`` the dispersal choice (:func:`._kernel.unfold`'s signs).
    """
    X = abs(x)
    Y = abs(y)
    # play_one's test: beyond 2 r_d (or not finite), or within rounding of the circle
    if not (X <= 2.0 * rd and Y <= 2.0 * rd) or radius(X, Y) <= rd * (1.0 + CIRCLE_ULPS * EPS):
        return math.nan, math.nan
    X = X / b
    Y = Y / b
    rdu = rd / b
    half_b = product_difference(Y, rdu, rho)
    c = circle_gap(X, Y, rdu)
    d2 = half_b * half_b - (1.0 - rho) * (1.0 + rho) * c
    if not (half_b > 0.0 and c >= 0.0 and d2 > 0.0):
        return math.nan, math.nan
    along = Y - c / (half_b + math.sqrt(d2))
    if not along > 0.0:
        return math.nan, math.nan
    norm = math.sqrt(X * X + along * along)
    _, sx, sy = unfold(x, y, 1, 0.0, upper)
    return -sx * (X / norm), -sy * (along / norm)
