"""Tests of the batched and scalar exact steps (ddr_escape.sim._batch)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ddr_escape import Game
from ddr_escape.model._dynamics import propagate
from ddr_escape.sim import _batch as batch
from ddr_escape.sim._escape import escape_in_segment
from ddr_escape.sim._simulator import simulate
from ddr_escape.sim._strategies import ChasePursuer, StraightEvader

from parameter_sets import GAMES

GAME = Game.paper()


def random_plays(game, n, seed, speed_scale=1.0):
    """n realistic states inside the disk and n admissible held controls."""
    rng = np.random.default_rng(seed)
    rd, vr, vd = game.detection_radius, game.evader_speed, game.pursuer_speed
    r = rd * np.sqrt(rng.random(n))
    a = rng.uniform(0, 2 * np.pi, n)
    states = np.column_stack([r * np.cos(a) + 0.3, r * np.sin(a) - 0.1, np.full(n, 0.3),
                              np.full(n, -0.1), rng.uniform(-7, 7, n)])
    controls = np.column_stack([rng.uniform(-vr, vr, n), rng.uniform(-vr, vr, n),
                                rng.uniform(0, vd, n), rng.uniform(0, 2 * np.pi, n)])
    return states, controls * np.array([speed_scale, speed_scale, speed_scale, 1.0])


@given(u1=st.floats(-1, 1), u2=st.floats(-1, 1), vp=st.floats(0, 0.6), psi=st.floats(0, 6.3),
       th=st.floats(-7, 7), dt=st.floats(0, 3))
@settings(max_examples=60, deadline=None)
def test_both_twins_are_the_closed_form_arc(u1, u2, vp, psi, th, dt):
    state = (0.4, -0.3, 0.1, 0.2, th)
    controls = (u1, u2, vp, psi)
    ref = propagate(GAME, state, controls, dt)
    one = batch.propagate_one(GAME, state, controls, dt)
    many = batch.propagate_many(GAME, np.array([state]), np.array([controls]), dt)[0]
    assert np.allclose(one, ref, rtol=0, atol=1e-13)
    assert np.allclose(many, ref, rtol=0, atol=1e-13)


@pytest.mark.parametrize("name", ["paper", "stationary", "fast_region", "large_l"])
def test_escape_instant_is_that_of_the_simulator(name):
    """Same escapes as integrators.escape_in_segment (brentq on the same motion), to ~1e-14 s,
    in the scalar and the batched twin, and the state there is on the circle."""
    game = GAMES[name]
    scale = game.detection_radius / 2.0
    states, controls = random_plays(game, 600, seed=len(name), speed_scale=1.0)
    duration = 0.5 * scale / game.evader_speed
    many = batch.escape_many(game, states, controls, duration)
    hits = 0
    for i in range(len(states)):
        ref = escape_in_segment(game, states[i], controls[i], duration)
        one = batch.escape_one(game, tuple(states[i]), tuple(controls[i]), duration)
        assert (ref is None) == (one is None) == bool(np.isnan(many[i])), i
        if ref is None:
            continue
        hits += 1
        tol = 1e-13 * duration + 1e-14
        assert abs(one - ref) <= tol and abs(many[i] - ref) <= tol, (i, one, many[i], ref)
        end = batch.propagate_one(game, tuple(states[i]), tuple(controls[i]), one)
        gap = batch.gap_many(game, np.array(end))
        assert abs(gap) <= 1e-12 * game.detection_radius**2
    assert hits > 20  # the test sees escapes


def test_a_step_that_cannot_reach_the_circle_is_not_an_escape():
    states, controls = random_plays(GAME, 200, seed=7)
    states[:, 0:2] = states[:, 2:4] + 0.1  # distance ~0.14 m, reach at most 1.6 m/s * 0.5 s
    assert np.all(np.isnan(batch.escape_many(GAME, states, controls, 0.5)))
    for s, c in zip(states, controls, strict=True):
        assert batch.escape_one(GAME, tuple(s), tuple(c), 0.5) is None


def test_step_many_stops_at_the_escape_and_takes_per_row_durations():
    states, controls = random_plays(GAME, 400, seed=3)
    durations = np.linspace(0.0, 1.0, 400)
    new, elapsed, escaped = batch.step_many(GAME, states, controls, durations)
    assert not escaped[0] and elapsed[0] == 0.0
    assert np.all(elapsed[~escaped] == durations[~escaped])
    assert np.all(elapsed[escaped] <= durations[escaped])
    assert escaped.sum() > 10
    gap = batch.gap_many(GAME, new)
    assert np.all(gap[~escaped] <= 0)
    assert np.allclose(gap[escaped], 0.0, atol=1e-12)
    for i in range(0, 400, 37):
        s1, e1, h1 = batch.step_one(GAME, tuple(states[i]), tuple(controls[i]), durations[i])
        assert h1 == escaped[i]
        assert abs(e1 - elapsed[i]) <= 1e-14 and np.allclose(s1, new[i], atol=1e-13)


def test_chained_steps_give_the_sampled_simulation():
    """Chaining step_one with the held controls of a strategy gives simulate()'s sampled play."""
    state = np.array([1.2, 0.4, 0.0, 0.0, 2.0])
    period = 0.05
    res = simulate(GAME, state, evader="straight", pursuer="chase", control_period=period)
    ev, pu = StraightEvader(GAME), ChasePursuer(GAME)
    s, t = tuple(state), 0.0
    for _ in range(10_000):
        u1, u2 = ev(t, np.array(s))
        vp, psi = pu(t, np.array(s))
        s, dt, hit = batch.step_one(GAME, s, (u1, u2, vp, psi), period)
        t += dt
        if hit:
            break
    assert hit
    assert abs(t - res.escape_time) <= 1e-12
    assert np.allclose(s, res.states[-1], atol=1e-12)


def test_zero_duration_and_no_rows():
    s, c = random_plays(GAME, 3, seed=1)
    assert batch.escape_one(GAME, tuple(s[0]), tuple(c[0]), 0.0) is None
    assert np.all(np.isnan(batch.escape_many(GAME, s, c, 0.0)))
    assert batch.escape_many(GAME, s[:0], c[:0], 0.1).shape == (0,)
    assert batch.propagate_one(GAME, tuple(s[0]), tuple(c[0]), 0.0) == pytest.approx(tuple(s[0]))
    assert math.isfinite(batch.propagate_one(GAME, tuple(s[0]), (1.0, 1.0, 0.0, 0.0), 1.0)[2])
