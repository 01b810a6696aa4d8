"""Singular surfaces: the transition surface, the dispersal surface and the barrier.

Geometry for the value function and for plots (Section V and Figs. 2-3):

* the **transition surface** is the curve of switch points (x_s, y_s) of eq. (18)
  at τ = τ_s (eq. 20) over the terminal angles whose trajectories switch before
  the x-axis and inside the disk, mirrored into all four quadrants;
* the **dispersal surface** is the x-axis inside the disk, where trajectories
  from the upper and lower usable arcs meet with equal time;
* the **barrier** would start at the boundary of the usable part; its retro-time
  integration leaves the disk at once (the paper's claim, checked here).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..model._validation import check_real_scalar
from ._characteristics import integrate_characteristic
from ._construction import switch_state
from ._value import rotation_range

if TYPE_CHECKING:
    from ..model._parameters import GameParameters as Game

__all__ = ["Barrier", "barrier", "dispersal_segments", "transition_surface"]


def transition_surface(game: Game, n: int = 400) -> list[tuple[np.ndarray, np.ndarray]]:
    """The transition surface as polylines (x, y) in m, one per quadrant.

    Parameters
    ----------
    game : Game
    n : int
        Points per quadrant.

    Returns
    -------
    list of (x, y) arrays
        Empty if no trajectory switches (the whole disk is primary). Each curve
        runs from the x-axis (s = s_c) to the circle (s = s_d), see
        :func:`ddr_escape.solution.rotation_range`.
    """
    if int(n) < 2:
        raise ValueError(f"n must be >= 2, got {n!r}")
    s_c, s_d = rotation_range(game)
    if s_d <= s_c:
        return []
    s = np.linspace(s_c, s_d, int(n))
    x, y = switch_state(game, s)
    return [(sx * x, sy * y) for sx in (1.0, -1.0) for sy in (1.0, -1.0)]


def dispersal_segments(game: Game) -> list[tuple[tuple[float, float], tuple[float, float]]]:
    """The dispersal surface: the segments of the x-axis inside the disk, m.

    Trajectories from s and from π - s (mirror images in the x-axis) reach every
    point of the x-axis with |x| < r_d at the same time: through the primary
    solution for |x| up to the point where the transition surface meets the axis
    and through the rotation beyond it. Returned as two segments, ((x0, 0), (x1, 0)),
    from the origin outward.
    """
    r = game.detection_radius
    return [((0.0, 0.0), (r, 0.0)), ((0.0, 0.0), (-r, 0.0))]


@dataclass(frozen=True)
class Barrier:
    """Result of the retro-time integration from the boundary of the usable part.

    Attributes
    ----------
    s : float
        The terminal angle of the boundary point (rad), in (0, π/2].
    tau, x, y : ndarray
        Retro times (s) and reduced states (m) of the integration.
    exits_at_once : bool
        Whether |x_R| > r_d for every τ > 0 integrated: the barrier leaves the
        playing space immediately.
    max_radius_excess : float
        max over τ > 0 of (|x_R| - r_d), m.
    """

    s: float
    tau: np.ndarray
    x: np.ndarray
    y: np.ndarray
    exits_at_once: bool
    max_radius_excess: float


def barrier(game: Game, duration: float | None = None, n: int = 200) -> Barrier:
    """Integrate the state and costate equations backward from the BUP (s = arccos ρ_v).

    The costate starts normal to the circle, λ = -(sin s, cos s), and the controls
    are picked from the switching functions at every instant
    (:func:`ddr_escape.model.optimal_evader_controls`). At the BUP the
    retro velocity is tangent to the circle (n·f = 0, eq. 8), and the circle is
    convex, so the trajectory goes outside. For ρ_v = 0 the BUP is s = π/2 on
    the x-axis, where τ_s = 0 and the evader rotates: the trajectory then stays
    on the circle itself (radius constant), which is also outside the open disk.

    Parameters
    ----------
    game : Game
    duration : float, optional
        Retro time to integrate, s; default min(r_d / V_r^max, τ_s at the BUP)
        (b / V_r^max for ρ_v = 0).
    n : int
        Output samples.
    """
    s = float(np.arccos(game.rho_v))
    rd = game.detection_radius
    if duration is None:
        # long enough to see it leave: up to its first switch (outside the disk the
        # characteristic has no meaning and its controls may chatter)
        duration = rd / game.evader_speed
        if game.rho_v > 0:
            duration = min(duration, game.half_axle * game.rho_v / (
                game.evader_speed * np.sqrt(1 - game.rho_v**2)))
        else:
            duration = min(duration, game.half_axle / game.evader_speed)
    duration = check_real_scalar("duration", duration)
    if not duration > 0:
        raise ValueError(f"duration must be finite and > 0 s, got {duration!r}")
    if isinstance(n, bool) or not isinstance(n, int | np.integer) or not 2 <= n <= 10**6:
        raise ValueError(f"n must be an integer in [2, 1000000], got {n!r}")
    tau = np.linspace(0.0, duration, int(n))
    init = None
    if game.rho_v == 0:
        # both switching functions vanish at s = π/2; the limit from inside the
        # usable part is the rotation (τ_s -> 0)
        init = (game.evader_speed, -game.evader_speed)
    sol = integrate_characteristic(game, s, tau, initial_controls=init, rtol=1e-11, atol=1e-12)
    radius = np.hypot(sol.x, sol.y)
    excess = radius[1:] - rd
    tol = 1e-9 * rd
    return Barrier(
        s=s,
        tau=sol.tau,
        x=sol.x,
        y=sol.y,
        exits_at_once=bool(np.all(excess >= -tol)),
        max_radius_excess=float(np.max(excess)),
    )
