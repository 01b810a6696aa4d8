"""Tests of ddr_escape.feedback: optimal controls from states, scalar and vectorised."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ddr_escape.model._frames import realistic_to_reduced, reduced_to_realistic
from ddr_escape.solution import _construction as c
from ddr_escape.solution._feedback import (
    evader_control,
    feedback,
    pursuer_control,
    realistic_feedback,
)


def random_states(game, n=3000, seed=0):
    rng = np.random.default_rng(seed)
    r = game.detection_radius * np.sqrt(rng.uniform(0, 1.1, n))
    th = rng.uniform(0, 2 * np.pi, n)
    x, y = r * np.sin(th), r * np.cos(th)
    # add the singular sets: origin, axes, circle
    rd = game.detection_radius
    extra_x = np.array([0.0, 0.5 * rd, -0.5 * rd, 0.0, 0.0, rd, 0.999 * rd])
    extra_y = np.array([0.0, 0.0, 0.0, 0.5 * rd, -0.5 * rd, 0.0, 0.0])
    return np.concatenate([x, extra_x]), np.concatenate([y, extra_y])


def test_feedback_follows_the_construction_along_trajectories(game):
    a = np.arccos(game.rho_v)
    s = np.linspace(0.01, 0.99, 25) * a
    s = np.concatenate([s, np.pi - s, np.pi + s, 2 * np.pi - s])
    tau = 0.7 * c.end_of_validity(game, s)
    x, y = c.retro_state(game, s, tau)
    u1, u2, v1, v2 = feedback(game, x, y)
    e1, e2, f1, f2 = c.retro_controls(game, s, tau)
    assert np.array_equal(u1, e1) and np.array_equal(u2, e2)
    assert np.allclose(v1, f1) and np.allclose(np.cos(v2 - f2), 1.0, atol=1e-12)


def test_scalar_fast_path_agrees_with_the_vectorised_one(game):
    x, y = random_states(game)
    vec = np.array(feedback(game, x, y))
    sca = np.array([feedback(game, float(a), float(b)) for a, b in zip(x, y, strict=True)]).T
    np.testing.assert_array_equal(vec[:3], sca[:3])
    assert np.max(np.abs(np.angle(np.exp(1j * (vec[3] - sca[3]))))) < 1e-12


def test_controls_are_admissible_and_bang_bang(game):
    x, y = random_states(game)
    u1, u2 = evader_control(game, x, y)
    v1, v2 = pursuer_control(game, x, y)
    vr = game.evader_speed
    assert np.all(np.isin(np.abs(u1), [vr])) and np.all(np.isin(np.abs(u2), [vr]))
    assert np.all(v1 == game.pursuer_speed)
    assert np.all((v2 >= 0) & (v2 < 2 * np.pi))


def test_dispersal_choice():
    from parameter_sets import GAMES

    g = GAMES["paper"]
    up = feedback(g, 1.8, 0.0, dispersal="upper")
    down = feedback(g, 1.8, 0.0, dispersal="lower")
    assert up[0] == -down[0] and up[1] == -down[1]  # rotates the other way
    with pytest.raises(ValueError, match="dispersal"):
        feedback(g, 1.8, 0.0, dispersal="sideways")


@settings(max_examples=50, deadline=None)
@given(
    x=st.floats(-3, 3), y=st.floats(-3, 3), xe=st.floats(-10, 10), ye=st.floats(-10, 10),
    th=st.floats(-7, 7),
)
def test_realistic_feedback_matches_the_reduced_one(x, y, xe, ye, th):
    from parameter_sets import GAMES

    g = GAMES["paper"]
    xp, yp = reduced_to_realistic(x, y, xe, ye, th)
    u1, u2, vp, psi = realistic_feedback(g, float(xp), float(yp), xe, ye, th)
    # compare with the reduced state as the world poses give it (round-off included)
    x, y = realistic_to_reduced(float(xp), float(yp), xe, ye, th)
    r1, r2, rv1, rv2 = feedback(g, x, y)
    assert (u1, u2) == (r1, r2)
    assert np.cos(psi - (th - rv2)) == pytest.approx(1.0, abs=1e-9)
    # vectorised form agrees with the scalar one
    vec = realistic_feedback(g, np.array([xp]), np.array([yp]), xe, ye, th)
    assert vec[0][0] == u1 and np.cos(vec[3][0] - psi) == pytest.approx(1.0)
