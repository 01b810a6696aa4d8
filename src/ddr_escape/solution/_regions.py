"""Region geometry, Section VI: the rotation and primary regions as exact polygons and areas.

The paper's Section VI describes how the partition of the reduced space into the
primary region (blue) and the rotation region (golden) changes with the speed
ratio ρ_v = V_d^max / V_r^max and the size ratio ρ_l = r_d / b (Figs. 2-3). This
module makes that quantitative:

* :func:`rotation_lobe` and :func:`region_polygons` build the two regions as
  polygons from the exact geometry: the transition surface (the switch points of
  eq. 18 at τ_s of eq. 20), the x-axis (the dispersal surface) and arcs of the
  terminal circle (eq. 4);
* :func:`region_fractions` integrates the area of the rotation region by Green's
  theorem along that exact boundary (adaptive quadrature along the transition
  curve in closed form, exact on the arc and the axis).

Geometry used (the quadrant x >= 0, y >= 0; the rest by the two mirror
symmetries). The terminal angles s in (s_c, s_d) of
:func:`ddr_escape.solution.rotation_range` are the ones whose trajectories switch
to a rotation in place inside the disk. Their switch points, with
τ_s = b cos s / (V_r sin s) in eq. (18), are

    x_s(s) = r_d sin s + ρ_v b cos s,
    y_s(s) = r_d cos s - b cot s (1 - ρ_v cos s),

a curve from the x-axis (s = s_c) to the circle (s = s_d). The rotation region
is bounded by that curve, the arc of the circle from its end down to (r_d, 0),
and the x-axis back to the curve's foot. (Its rotation trajectories end on the
x-axis or leave the disk through that arc, which is not usable.) The primary
region is the rest of the disk.
"""

from __future__ import annotations

import math

import numpy as np

from ..model._parameters import GameParameters as Game
from ._construction import switch_state, switch_state_derivative
from ._rotation import rotation_range

__all__ = [
    "region_fractions",
    "region_polygons",
    "rotation_area",
    "rotation_lobe",
    "usable_fraction",
]


def _spaced(lo: float, hi: float, n: int) -> np.ndarray:
    """n points from lo to hi, clustered at both ends (Chebyshev-Lobatto spacing)."""
    t = 0.5 - 0.5 * np.cos(np.linspace(0.0, np.pi, n))
    return lo + (hi - lo) * t


def rotation_lobe(game: Game, n: int = 400) -> tuple[np.ndarray, np.ndarray] | None:
    """The rotation region in the quadrant x >= 0, y >= 0 as a closed polygon, m.

    The boundary is traversed foot of the transition surface -> transition
    surface (s from s_c to s_d, :func:`~ddr_escape.solution._construction.switch_state`) -> arc
    of the terminal
    circle down to (r_d, 0) -> x-axis back to the foot. The polygon is not
    repeated at its end.

    Parameters
    ----------
    game : Game
    n : int
        Points on the transition curve (the arc gets a proportional number).

    Returns
    -------
    (x, y) or None
        Vertex arrays, m; ``None`` if no trajectory rotates (s_c == s_d).
    """
    n = int(n)
    if n < 2:
        raise ValueError(f"n must be >= 2, got {n!r}")
    s_c, s_d = rotation_range(game)
    if s_d <= s_c:
        return None
    s = _spaced(s_c, s_d, n)
    x, y = switch_state(game, s)
    y[0] = 0.0  # the foot lies on the x-axis (y_s(s_c) = 0 up to rounding)
    # arc of the circle from the curve's end (clockwise angle β_d) to β = π/2
    rd = game.detection_radius
    beta_d = math.atan2(x[-1], y[-1])
    m = max(2, int(math.ceil(n * (np.pi / 2 - beta_d) / (np.pi / 2))))
    beta = np.linspace(beta_d, np.pi / 2, m)[1:]
    xa, ya = rd * np.sin(beta), rd * np.cos(beta)
    ya[-1] = 0.0
    return np.concatenate([x, xa]), np.concatenate([y, ya])


def region_polygons(game: Game, n: int = 400) -> dict[str, list[tuple[np.ndarray, np.ndarray]]]:
    """The primary and rotation regions of the whole disk as filled polygons, m.

    Parameters
    ----------
    game : Game
    n : int
        Points per quarter of the transition surface.

    Returns
    -------
    dict
        ``"rotation"``: two polygons (the lobes about the positive and the
        negative x-axis, each the union of two mirrored :func:`rotation_lobe`);
        ``"primary"``: one simple polygon, the disk minus both lobes (the whole
        disk if nothing rotates). Each polygon is a pair of vertex arrays (x, y),
        closed implicitly.
    """
    rd = game.detection_radius
    lobe = rotation_lobe(game, n)
    if lobe is None:
        t = np.linspace(0.0, 2 * np.pi, 4 * int(n), endpoint=False)
        return {"primary": [(rd * np.sin(t), rd * np.cos(t))], "rotation": []}
    s_c, s_d = rotation_range(game)
    s = _spaced(s_c, s_d, int(n))
    cx, cy = switch_state(game, s)  # Q1 transition curve, foot -> circle
    cy[0] = 0.0
    lx, ly = lobe
    # Right lobe: Q1 lobe boundary (foot -> curve -> arc -> (r_d, 0)) then the
    # mirror of the arc and curve below the axis back to the foot.
    arc_x, arc_y = lx[cx.size :], ly[cx.size :]  # arc without its first point, ends at (r_d, 0)
    right_x = np.concatenate([cx, arc_x, arc_x[-2::-1], cx[:0:-1]])
    right_y = np.concatenate([cy, arc_y, -arc_y[-2::-1], -cy[:0:-1]])
    rotation = [(right_x, right_y), (-right_x, right_y)]
    # Primary: from the Q1 circle point counter-clockwise over the top, down the
    # Q2 curve to its foot, the Q3 curve to the circle, under the bottom, up the
    # Q4 curve and the Q1 curve back. In clockwise angles β from +y:
    beta_d = math.atan2(cx[-1], cy[-1])
    m = max(2, int(math.ceil(2 * int(n) * beta_d / (np.pi / 2))))
    top = np.linspace(beta_d, -beta_d, m)[1:-1]  # over +y (β through 0)
    bottom = np.linspace(np.pi + beta_d, np.pi - beta_d, m)[1:-1]  # under -y (β through π)
    px = np.concatenate(
        [
            [cx[-1]],
            rd * np.sin(top),
            -cx[::-1],  # Q2 curve circle -> foot
            -cx[1:],  # Q3 curve foot -> circle
            rd * np.sin(bottom),
            cx[::-1],  # Q4 curve circle -> foot
            cx[1:-1],  # Q1 curve foot -> (just before) circle
        ]
    )
    py = np.concatenate(
        [
            [cy[-1]],
            rd * np.cos(top),
            cy[::-1],
            -cy[1:],
            rd * np.cos(bottom),
            -cy[::-1],
            cy[1:-1],
        ]
    )
    return {"primary": [(px, py)], "rotation": rotation}


def rotation_area(game: Game) -> float:
    """Area of the rotation region in the quadrant x >= 0, y >= 0, m².

    Green's theorem, A = |½ ∮ (x dy - y dx)|, along the boundary of
    :func:`rotation_lobe`: adaptive Gauss-Kronrod quadrature on the transition
    curve, whose derivative is in closed form
    (:func:`ddr_escape.solution._construction.switch_state_derivative`), plus
    the exact contribution ½ r_d² Δθ of the circular arc; the x-axis adds 0.
    The relative error is about 1e-12.
    """
    s_c, s_d = rotation_range(game)
    if s_d <= s_c:
        return 0.0

    def integrand(s: float) -> float:
        x, y = switch_state(game, s)
        dx, dy = switch_state_derivative(game, s)
        return 0.5 * (float(x) * dy - float(y) * dx)

    from scipy.integrate import quad  # deferred: scipy.integrate is heavy to import

    curve, _ = quad(integrand, s_c, s_d, epsabs=0.0, epsrel=1e-12, limit=200)
    xd, yd = switch_state(game, s_d)
    theta_d = math.atan2(max(float(yd), 0.0), float(xd))  # counter-clockwise from +x
    arc = -0.5 * game.detection_radius**2 * theta_d  # from θ_d down to 0
    return abs(curve + arc)


def region_fractions(game: Game) -> dict[str, float]:
    """Fractions of the disk x² + y² < r_d² covered by each region (Figs. 2-3).

    Parameters
    ----------
    game : Game

    Returns
    -------
    dict
        ``{"rotation": a, "primary": 1 - a}`` with a = 4 A / (π r_d²) and A the
        exact area of one quarter of the rotation region (:func:`rotation_area`).
        The transition and dispersal surfaces have zero area. Dimensionless; exact
        to about 1e-12.

    Examples
    --------
    >>> from ddr_escape import Game
    >>> round(region_fractions(Game.from_ratios(0.0, 4.0))["rotation"], 4)
    0.3366
    """
    a = 4.0 * rotation_area(game) / (np.pi * game.detection_radius**2)
    a = min(max(a, 0.0), 1.0)
    return {"rotation": a, "primary": 1.0 - a}


def usable_fraction(game: Game) -> float:
    """Fraction of the terminal circle that is usable part, eq. (7): 2 arccos(ρ_v) / π."""
    return 2.0 * math.acos(game.rho_v) / math.pi
