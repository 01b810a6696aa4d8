"""The bound one period at a time: V(s_end) + elapsed - V(s_start) has the saddle point's sign.

Theorem 1 of docs/environments.md says t -> V(z(t)) + t never decreases against the optimal
pursuer's continuous reply, whatever the robot's held wheels; theorem 2 that it never
increases against the optimal evader's, whatever the region's held velocity. Checked on many
random states and held controls at once, including the optimal controls themselves (which come
closest: 0 in the primary region), for one period of reply_many (the environments' reply).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("gymnasium")

from ddr_escape import Game  # noqa: E402
from ddr_escape.envs._core import world_of_reduced  # noqa: E402
from ddr_escape.envs._reply import reply_many  # noqa: E402
from ddr_escape.sim._continuous import reduced_coordinates  # noqa: E402
from ddr_escape.sim._strategies import optimal_many  # noqa: E402
from ddr_escape.solution._value import solve  # noqa: E402

TOL = 1e-9


def drift(game, states, held, role, period):
    """V(end) + elapsed - V(start), s, of one period per row (V = 0 once escaped)."""
    z0 = reduced_coordinates(states)
    v0 = solve(game, z0[:, 0], z0[:, 1]).value
    new, elapsed, hit = reply_many(game, states, held, role, np.full(states.shape[0], period))
    z1 = reduced_coordinates(new)
    v1 = np.where(hit, 0.0, solve(game, z1[:, 0], z1[:, 1]).value)
    return (v1 + elapsed - v0)[v0 > 0]


@pytest.mark.parametrize("game", [Game.paper(), Game.from_ratios(0.95, 2.0),
                                  Game.from_ratios(0.6, 10.0)], ids=["paper", "rho_v", "rho_l"])
@pytest.mark.parametrize("period", [0.1, 0.01])
def test_one_period_of_the_reply_never_beats_the_value(game, period):
    rng = np.random.default_rng(17)
    n = 128 if period >= 0.1 else 256
    rd = game.detection_radius
    r, b = rd * np.sqrt(rng.random(n)), 2 * np.pi * rng.random(n)
    th = 2 * np.pi * rng.random(n)
    states = np.array([world_of_reduced(r[i] * math.sin(b[i]), r[i] * math.cos(b[i]), th[i])
                       for i in range(n)])
    best = optimal_many(game, states)[0]
    vr, vd = game.evader_speed, game.pursuer_speed
    wheels = rng.uniform(-vr, vr, (n, 2))
    wheels[: n // 2] = best[: n // 2, :2]  # the optimal wheels, held
    d = drift(game, states, wheels, "evader", period)
    assert d.min() >= -TOL
    region = np.column_stack([vd * rng.random(n), 2 * np.pi * rng.random(n)])
    region[: n // 2] = best[: n // 2, 2:]  # the optimal straight line, held
    d = drift(game, states, region, "pursuer", period)
    assert d.max() <= TOL
