"""Tests of ddr_escape.terminal: usable part (eq. 7) and its boundary (eq. 8)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from ddr_escape import Game
from ddr_escape.model._dynamics import reduced_dynamics
from ddr_escape.model._terminal import (
    in_usable_part,
    normal_velocity,
    usable_part,
    usable_part_boundary,
)


def brute_force_min_max_normal_velocity(game, s):
    """min over a fine grid of wheel speeds of max over pursuer headings of n·f."""
    x, y = game.detection_radius * np.sin(s), game.detection_radius * np.cos(s)
    n = np.array([-np.sin(s), -np.cos(s)])
    u = np.linspace(-game.evader_speed, game.evader_speed, 41)
    u1, u2 = np.meshgrid(u, u)
    v2 = np.linspace(0, 2 * np.pi, 721)[:, None, None]
    fx, fy = reduced_dynamics(game, x, y, u1, u2, game.pursuer_speed, v2)
    return (n[0] * fx + n[1] * fy).max(axis=0).min()


@pytest.mark.parametrize("s", np.linspace(0, 2 * np.pi, 13))
def test_normal_velocity_is_the_min_max_of_eq_5(game, s):
    assert normal_velocity(game, s) == pytest.approx(
        brute_force_min_max_normal_velocity(game, s), abs=1e-4 * game.evader_speed
    )


def test_usable_part_intervals(game):
    a = np.arccos(game.rho_v)
    parts = usable_part(game)
    expected = [(0, a), (np.pi - a, np.pi + a), (2 * np.pi - a, 2 * np.pi)]
    np.testing.assert_allclose(np.array(parts), np.array(expected), atol=1e-15)
    flat = [v for p in parts for v in p]
    assert flat == sorted(flat)
    s = np.linspace(0, 2 * np.pi, 10001, endpoint=False)
    inside = np.zeros_like(s, dtype=bool)
    for lo, hi in parts:
        inside |= (s > lo) & (s < hi)
    inside |= s == 0
    np.testing.assert_array_equal(inside, in_usable_part(game, s) | (normal_velocity(game, s) == 0))


def test_usable_part_for_a_stationary_region_misses_only_two_points():
    g = Game(1.0, 0.0, 1.0, 3.0)
    np.testing.assert_allclose(
        np.array(usable_part(g)),
        [(0, np.pi / 2), (np.pi / 2, 3 * np.pi / 2), (3 * np.pi / 2, 2 * np.pi)],
    )
    assert usable_part_boundary(g) == pytest.approx([np.pi / 2] * 2 + [3 * np.pi / 2] * 2)
    assert abs(normal_velocity(g, np.pi / 2)) < 1e-15  # the float nearest π/2 is 6e-17 off
    assert in_usable_part(g, np.pi / 2 - 1e-9)


@given(rho_v=st.floats(0, 0.999))
def test_boundary_is_where_min_max_vanishes(rho_v):
    g = Game.from_ratios(rho_v, 3.0)
    assert np.allclose(normal_velocity(g, usable_part_boundary(g)), 0.0, atol=1e-12)


def test_usable_part_shrinks_as_rho_v_grows():
    lengths = [
        sum(hi - lo for lo, hi in usable_part(Game.from_ratios(r, 4.0)))
        for r in (0.0, 0.2, 0.4, 0.6, 0.8)
    ]
    assert all(a > b for a, b in zip(lengths, lengths[1:], strict=False))
