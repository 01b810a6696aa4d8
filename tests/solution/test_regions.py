"""Region geometry (Section VI): exact polygons and areas of the rotation and primary regions."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from matplotlib.path import Path as MplPath

from ddr_escape import Game, Region
from ddr_escape.solution._construction import switch_state, switch_state_derivative
from ddr_escape.solution._regions import (
    region_fractions,
    region_polygons,
    rotation_area,
    usable_fraction,
)
from ddr_escape.solution._rotation import rotation_range
from ddr_escape.solution._value import solve

from parameter_sets import GAMES, uniform_disk

RHO_V = st.floats(0.0, 0.97)
RHO_L = st.floats(1.02, 30.0)
FIG2 = [Game.from_ratios(rv, 4.0) for rv in (0.2, 0.4, 0.6, 0.8)]
FIG3 = [Game.from_ratios(0.0, rl) for rl in (2.0, 4.0, 6.0, 8.0)]


def shoelace(x: np.ndarray, y: np.ndarray) -> float:
    return 0.5 * abs(float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))))


# ---------------------------------------------------------------------- geometry


@settings(max_examples=40, deadline=None)
@given(RHO_V, RHO_L)
def test_switch_state_derivative_is_the_derivative_of_the_transition_surface(rho_v, rho_l):
    game = Game.from_ratios(rho_v, rho_l)
    s_c, s_d = rotation_range(game)
    s = np.linspace(s_c, s_d, 9)[1:-1]
    if s.size == 0 or s_d - s_c < 1e-6:
        return
    h = 1e-6 * (s_d - s_c)
    xp, yp = switch_state(game, s + h)
    xm, ym = switch_state(game, s - h)
    dx, dy = switch_state_derivative(game, s)
    scale = game.detection_radius / min(1.0, float(np.min(np.sin(s))) ** 2)
    assert np.allclose((xp - xm) / (2 * h), dx, atol=1e-5 * scale)
    assert np.allclose((yp - ym) / (2 * h), dy, atol=1e-5 * scale)


@settings(max_examples=40, deadline=None)
@given(RHO_V, RHO_L)
def test_transition_surface_meets_the_axis_on_the_evader_circle(rho_v, rho_l):
    """y_s(s_c) = 0 gives r_d sin s = b (1 - ρ_v cos s), hence x_s(s_c) = b exactly."""
    game = Game.from_ratios(rho_v, rho_l, half_axle=0.7)
    s_c, _ = rotation_range(game)
    x, y = switch_state(game, s_c)
    assert x == pytest.approx(game.half_axle, rel=1e-9)
    assert abs(y) < 1e-9 * game.detection_radius


@pytest.mark.parametrize("game", FIG2 + FIG3 + list(GAMES.values()))
def test_polygons_partition_the_disk_and_match_the_exact_area(game):
    polys = region_polygons(game, n=3000)
    disk = np.pi * game.detection_radius**2
    rot = sum(shoelace(*p) for p in polys["rotation"])
    prim = sum(shoelace(*p) for p in polys["primary"])
    # a polygon inscribed in the arcs loses O(n^-2) of the area
    assert rot + prim == pytest.approx(disk, rel=1e-5)
    assert rot == pytest.approx(4 * rotation_area(game), rel=1e-5, abs=1e-9 * disk)
    for px, py in polys["rotation"] + polys["primary"]:
        assert np.all(np.hypot(px, py) <= game.detection_radius * (1 + 1e-12))


@pytest.mark.parametrize("game", FIG2 + FIG3 + list(GAMES.values()))
def test_region_fractions_agree_with_a_monte_carlo_count_of_solve(game):
    """N = 200 000 uniform states: the count's standard error is sqrt(p(1-p)/N) <= 1.2e-3.

    5 standard errors (plus 2e-5 for the states on the measure-zero surfaces) is a
    false-alarm rate below 1e-6 for a fixed seed; the exact value must be closer
    than 1e-3 anyway to pass for most games.
    """
    n = 200_000
    x, y = uniform_disk(game, n, seed=7)
    reg = solve(game, x, y).region
    frac = region_fractions(game)
    assert frac["rotation"] + frac["primary"] == pytest.approx(1.0, abs=1e-15)
    p = frac["rotation"]
    count = np.mean(reg == Region.ROTATION)
    sigma = np.sqrt(p * (1 - p) / n)
    assert abs(count - p) <= 5 * sigma + 2e-5, (count, p, sigma)
    assert np.mean(np.isin(reg, (Region.PRIMARY, Region.ROTATION))) > 1 - 1e-4


@pytest.mark.parametrize("game", [FIG2[2], FIG3[1], GAMES["fast_region_small_l"]])
def test_points_in_the_golden_polygons_are_exactly_the_rotation_states(game):
    polys = region_polygons(game, n=1500)
    x, y = uniform_disk(game, 30_000, seed=11)
    inside = np.zeros(x.size, dtype=bool)
    for px, py in polys["rotation"]:
        inside |= MplPath(np.column_stack([px, py])).contains_points(np.column_stack([x, y]))
    rot = solve(game, x, y).region == Region.ROTATION
    # only states within the polygon's chord error of the exact boundary may differ
    assert np.sum(inside != rot) <= 3


def test_region_fractions_of_the_paper_figures():
    """The values reported for Figs. 2-3 (regression, computed to 1e-12)."""
    fig2 = [region_fractions(g)["rotation"] for g in FIG2]
    fig3 = [region_fractions(g)["rotation"] for g in FIG3]
    assert fig2 == pytest.approx([0.381026, 0.434253, 0.497785, 0.575820], abs=1e-6)
    assert fig3 == pytest.approx([0.103930, 0.336427, 0.472194, 0.558521], abs=1e-6)
    assert Game.from_ratios(0.0, 4.0).region_fractions() == region_fractions(FIG3[1])


def test_rotation_region_grows_with_rho_v_at_rho_l_4():
    """Sec. VI, Fig. 2: as the pursuer becomes faster the golden region becomes larger."""
    rvs = np.linspace(0.0, 0.95, 20)
    fr = [region_fractions(Game.from_ratios(rv, 4.0))["rotation"] for rv in rvs]
    assert np.all(np.diff(fr) > 0)


def test_rotation_region_grows_with_rho_l_at_rho_v_0():
    """Sec. VI, Fig. 3: with a stationary region the golden region grows with ρ_l."""
    rls = np.linspace(1.05, 20.0, 20)
    fr = [region_fractions(Game.from_ratios(0.0, rl))["rotation"] for rl in rls]
    assert np.all(np.diff(fr) > 0)


def test_usable_part_shrinks_as_rho_v_grows():
    rvs = np.linspace(0.0, 0.99, 30)
    fr = [usable_fraction(Game.from_ratios(rv, 4.0)) for rv in rvs]
    assert fr[0] == pytest.approx(1.0)
    assert np.all(np.diff(fr) < 0)
    # it is the measure of the usable intervals of eq. (7)
    game = GAMES["paper"]
    total = sum(hi - lo for lo, hi in game.usable_part())
    assert usable_fraction(game) == pytest.approx(total / (2 * np.pi), rel=1e-14)
