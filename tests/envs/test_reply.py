"""The optimal opponent's continuous-time reply (ddr_escape.envs._reply): two integrators agree.

``reply_many`` (the environments': held wheels by Dormand-Prince on the reduced state with
the dispersal surface located, held pursuer by exact arcs between the evader's switches) is
checked against ``reply_one``, the play engine's continuous method, an independent
implementation, over one long period (0.3 s) from random states and held controls; and the
facts about the solution the bound's proof uses (docs/environments.md) are checked.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

pytest.importorskip("gymnasium")

from ddr_escape import Game  # noqa: E402
from ddr_escape.envs._core import world_of_reduced  # noqa: E402
from ddr_escape.envs._reply import reply_many, reply_one  # noqa: E402
from ddr_escape.solution._feedback import feedback  # noqa: E402
from ddr_escape.solution._value import solve  # noqa: E402

GAME = Game.paper()


def random_rows(rng, n, role, game=GAME):
    rd = game.detection_radius
    r = rd * np.sqrt(rng.random(n))
    b, th = 2 * np.pi * rng.random(n), 2 * np.pi * rng.random(n)
    states = np.array([world_of_reduced(r[i] * math.sin(b[i]), r[i] * math.cos(b[i]), th[i])
                       for i in range(n)])
    if role == "evader":
        held = rng.uniform(-game.evader_speed, game.evader_speed, (n, 2))
        held[: n // 4] = np.sign(held[: n // 4, :1]) * game.evader_speed  # translations
    else:
        held = np.column_stack([game.pursuer_speed * rng.random(n), 2 * np.pi * rng.random(n)])
    return states, held


@pytest.mark.parametrize("role", ["evader", "pursuer"])
@given(seed=st.integers(0, 2**32 - 1))
@settings(max_examples=3, deadline=None, derandomize=True)
def test_reply_many_agrees_with_the_engines_continuous_method(role, seed):
    rng = np.random.default_rng(seed)
    n, period = 12, 0.3
    states, held = random_rows(rng, n, role)
    new, elapsed, hit = reply_many(GAME, states, held, role, np.full(n, period))
    for i in range(n):
        s1, e1, h1 = reply_one(GAME, tuple(states[i]), tuple(held[i]), role, period)
        assert hit[i] == h1
        assert abs(elapsed[i] - e1) <= 1e-9
        assert np.max(np.abs(new[i] - np.array(s1))) <= 1e-9


def test_the_robot_moves_on_its_closed_form_arc():
    """Held wheels: the robot's pose after the reply is the exact arc (only the region is
    integrated)."""
    from ddr_escape.sim._arcs import propagate_many

    rng = np.random.default_rng(4)
    states, held = random_rows(rng, 16, "evader")
    new, elapsed, _ = reply_many(GAME, states, held, "evader", np.full(16, 0.2))
    arc = propagate_many(GAME, states, np.column_stack([held, np.zeros((16, 2))]), elapsed)
    assert np.array_equal(new[:, 2:], arc[:, 2:])


def test_the_dispersal_surface_is_a_ridge_with_mirror_branches():
    """Fact 3 of the proof: on y = 0 the pursuer's two branches have the same x-component and
    opposite y-components, pushing into the surface (cos v2 < 0 above, > 0 below), V is
    larger on the surface than just off it, and the optimal evader drives away from it."""
    for game in (GAME, Game.from_ratios(0.95, 2.0), Game.from_ratios(0.6, 10.0)):
        rd = game.detection_radius
        x = np.linspace(-0.99 * rd, 0.99 * rd, 41)
        eps = 1e-7 * rd
        u1, u2, _, up = feedback(game, x, np.full(x.size, eps))
        l1, l2, _, down = feedback(game, x, np.full(x.size, -eps))
        # the robot's part of the normal rate, -ω x - v: away from the surface on both sides
        # (theorem 2: the optimal evader does not slide on it)
        b = game.half_axle
        assert np.all(-(u2 - u1) / (2 * b) * x - (u1 + u2) / 2 > 0)
        assert np.all(-(l2 - l1) / (2 * b) * x - (l1 + l2) / 2 < 0)
        assert np.allclose(np.sin(up), np.sin(down), atol=1e-5)
        assert np.all(np.cos(up) < 0) and np.all(np.cos(down) > 0)
        assert np.allclose(np.cos(up), -np.cos(down), atol=1e-5)
        on = solve(game, x, np.zeros(x.size)).value
        off = solve(game, x, np.full(x.size, 1e-3 * rd)).value
        assert np.all(on >= off)


def test_sliding_on_the_dispersal_surface_keeps_the_state_on_it():
    """Standing still on y = 0 (the pursuer pushes in from both sides): the state slides on
    the surface, and the value does not drop faster than the clock (it rises)."""
    s0 = np.array([world_of_reduced(0.7, 0.0, 1.0)])
    new, elapsed, hit = reply_many(GAME, s0, np.zeros((1, 2)), "evader", np.array([0.5]))
    from ddr_escape.sim._continuous import reduced_coordinates

    z = reduced_coordinates(new)
    assert not hit[0] and elapsed[0] == 0.5 and z[0, 1] == 0.0
    v0 = solve(GAME, np.array([0.7]), np.array([0.0])).value[0]
    v1 = solve(GAME, z[:, 0], z[:, 1]).value[0]
    assert v1 >= v0 - 0.5
