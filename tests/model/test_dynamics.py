"""Tests of ddr_escape.dynamics: eqs. (1), (3) and (17) agree with each other."""

from __future__ import annotations

import numpy as np
import pytest

from ddr_escape.model._dynamics import realistic_dynamics, reduced_dynamics, retro_reduced_dynamics
from ddr_escape.model._frames import realistic_to_reduced


def test_reduced_dynamics_is_the_derivative_of_transformed_realistic_dynamics(game):
    rng = np.random.default_rng(1)
    n = 500
    vr, vd = game.evader_speed, game.pursuer_speed
    state = rng.normal(scale=3.0, size=(n, 5))
    u1, u2 = rng.uniform(-vr, vr, size=(2, n))
    vp = rng.uniform(0, vd, size=n)
    psi = rng.uniform(0, 2 * np.pi, size=n)
    d = realistic_dynamics(game, state, u1, u2, vp, psi)
    h = 1e-6

    def reduced(st):
        return np.array(realistic_to_reduced(*st.T))

    numeric = (reduced(state + h * d) - reduced(state - h * d)) / (2 * h)
    v2 = state[:, 4] - psi  # eq. (2)
    x, y = reduced(state)
    fx, fy = reduced_dynamics(game, x, y, u1, u2, vp, v2)
    np.testing.assert_allclose(numeric[0], fx, atol=1e-7)
    np.testing.assert_allclose(numeric[1], fy, atol=1e-7)


def test_retro_time_is_minus_forward(game):
    args = (0.3, -0.7, 0.2 * game.evader_speed, -0.9 * game.evader_speed, game.pursuer_speed, 1.1)
    f = reduced_dynamics(game, *args)
    g = retro_reduced_dynamics(game, *args)
    assert np.allclose(f, [-g[0], -g[1]])


def test_realistic_state_shape_is_checked(game):
    with pytest.raises(ValueError, match="state"):
        realistic_dynamics(game, np.zeros(4), 0, 0, 0, 0)
