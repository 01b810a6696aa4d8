"""Tests of ddr_escape.surfaces: transition and dispersal surfaces, and the barrier."""

from __future__ import annotations

import numpy as np
import pytest

from ddr_escape import Game, Region
from ddr_escape.solution._rotation import rotation_range
from ddr_escape.solution._surfaces import barrier, dispersal_segments, transition_surface


def test_transition_surface_separates_primary_and_rotation(game):
    curves = transition_surface(game, n=60)
    s_c, s_d = rotation_range(game)
    if s_d <= s_c:
        assert curves == []
        return
    assert len(curves) == 4
    rd = game.detection_radius
    for x, y in curves:
        # it starts on the x-axis and ends on the circle
        assert abs(y[0]) < 1e-9 * rd
        assert np.hypot(x[-1], y[-1]) == pytest.approx(rd, rel=1e-9) or game.rho_v == 0
        inner = slice(1, -1)
        labels = game.region(x[inner], y[inner])
        assert np.all(labels == Region.TRANSITION)
        # a small step off the curve away from the x-axis lands in the primary
        # region, toward it in the rotation region
        step = 1e-7 * rd * np.sign(y[inner])
        assert np.all(game.region(x[inner], y[inner] + step) == Region.PRIMARY)
        assert np.all(game.region(x[inner], y[inner] - step) == Region.ROTATION)
        assert np.all(np.hypot(x[inner], y[inner]) <= rd)


def test_dispersal_surface_is_where_both_sides_meet_with_equal_time(game):
    for (x0, _), (x1, _) in dispersal_segments(game):
        x = np.linspace(x0, x1, 101)[1:-1]
        up = game.solve(x, 0.0, dispersal="upper")
        down = game.solve(x, 0.0, dispersal="lower")
        assert np.array_equal(up.value, down.value)
        assert np.all(np.cos(up.terminal_angle) > 0) and np.all(np.cos(down.terminal_angle) < 0)
        assert np.all(game.region(x, 0.0) == Region.DISPERSAL)


@pytest.mark.parametrize("rho_v", [0.0, 0.2, 0.6, 0.95])
@pytest.mark.parametrize("rho_l", [1.2, 4.0, 50.0])
def test_barrier_leaves_the_playing_space_at_once(rho_v, rho_l):
    result = barrier(Game.from_ratios(rho_v, rho_l))
    assert result.exits_at_once
    assert result.max_radius_excess > 0
