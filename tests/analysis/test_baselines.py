"""Closed-form baselines: the straight and flee escape times against the best response."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ddr_escape import Game, Region
from ddr_escape.analysis._baselines import flee_time, straight_time, time_saved
from ddr_escape.solution._value import solve

from parameter_sets import GAMES, uniform_disk

# ---------------------------------------------------------------------- baselines


def _states(game: Game, data) -> tuple[float, float]:
    r = data.draw(st.floats(0.0, 0.999)) * game.detection_radius
    beta = data.draw(st.floats(-np.pi, np.pi))
    return r * np.sin(beta), r * np.cos(beta)


@settings(max_examples=80, deadline=None)
@given(st.sampled_from(list(GAMES)), st.data())
def test_baselines_never_beat_optimal_play(name, data):
    """The baselines face the pursuer's best response, which does at least as well as V."""
    game = GAMES[name]
    x, y = _states(game, data)
    v = float(game.value(x, y))
    tol = 1e-9 * (1 + v)
    assert float(straight_time(game, x, y)) >= v - tol
    assert float(flee_time(game, x, y)) >= v - tol
    assert float(flee_time(game, x, y, allow_reverse=True)) >= v - tol
    saved = time_saved(game, x, y)
    assert float(saved["value"]) == v
    assert min(float(saved["flee"]), float(saved["straight"])) >= -tol


def test_straight_is_optimal_in_the_primary_region(game):
    x, y = uniform_disk(game, 20_000, seed=3)
    sol = solve(game, x, y)
    prim = sol.region == Region.PRIMARY
    t = straight_time(game, x, y)
    assert np.allclose(t[prim], sol.value[prim], rtol=1e-10, atol=1e-12)
    # and strictly worse in the rotation region (the robot must turn to do better)
    rot = sol.region == Region.ROTATION
    assert np.all(t[rot] > sol.value[rot])


def test_straight_time_is_the_exit_time_against_a_pursuer_heading_at_the_exit_point(game):
    """The best response: run straight at e(T); the distance is r_d first at T."""
    x, y = uniform_disk(game, 200, seed=5)
    t_exit = straight_time(game, x, y)
    vr, vd, rd = game.evader_speed, game.pursuer_speed, game.detection_radius
    for xi, yi, ti in zip(x, y, t_exit, strict=True):
        e0 = np.array([-xi, -yi])  # evader relative to the centre's start (reduced frame)
        d = np.array([0.0, -1.0]) if yi >= 0 else np.array([0.0, 1.0])
        e_t = e0 + vr * ti * d
        assert np.linalg.norm(e_t) - vd * ti == pytest.approx(rd, abs=1e-9 * rd)
        ts = np.linspace(0.0, ti, 50)[:-1]
        p = vd * ts[:, None] * (e_t / np.linalg.norm(e_t))[None]  # at V_d toward e(T)
        gap = np.linalg.norm(e0[None] + vr * ts[:, None] * d[None] - p, axis=1)
        assert np.all(gap < rd * (1 + 1e-12))


def _flee_brute_force(game: Game, x: np.ndarray, y: np.ndarray, dt: float) -> np.ndarray:
    """Time-step the 1-D greedy best response: the centre runs along the flight ray.

    It moves at V_d but never passes the robot by r_d or more (that would let the
    robot out); the gap g = e - q is tracked until |g| >= r_d. Exact up to one step.
    """
    vr, vd, rd, b = game.evader_speed, game.pursuer_speed, game.detection_radius, game.half_axle
    r = np.hypot(x, y)
    t_r = np.where(r > 0, (np.pi - np.abs(np.arctan2(x, y))) * b / vr, 0.0)
    t = np.zeros_like(r)
    q = np.zeros_like(r)
    running = np.ones(r.shape, dtype=bool)
    k = 0
    while running.any():
        k += 1
        now = k * dt
        e = r + vr * np.maximum(0.0, now - t_r)
        q = np.where(running, np.minimum(q + vd * dt, e + rd * (1 - 1e-12)), q)
        out = running & (np.abs(e - q) >= rd)
        t = np.where(out, now, t)
        running &= ~out
    return t


@pytest.mark.parametrize("name", ["paper", "fast_region_small_l", "stationary"])
def test_flee_time_matches_a_time_stepped_best_response(name):
    game = GAMES[name]
    rng = np.random.default_rng(2)
    r = rng.uniform(0, 0.95, 8) * game.detection_radius
    beta = rng.uniform(-np.pi, np.pi, 8)
    # plus the centre just ahead: a half turn, during which a fast centre would pass the
    # robot by more than r_d if it did not hold back
    x = np.append(r * np.sin(beta), 0.0)
    y = np.append(r * np.cos(beta), 0.05 * game.detection_radius)
    dt = 5e-4
    assert np.allclose(flee_time(game, x, y), _flee_brute_force(game, x, y, dt), atol=2 * dt)


def test_flee_special_states(game):
    vr, vd, rd = game.evader_speed, game.pursuer_speed, game.detection_radius
    # centre at the robot: flee at once
    assert float(flee_time(game, 0.0, 0.0)) == pytest.approx(rd / (vr - vd), rel=1e-14)
    # centre straight behind: no turn, same as driving straight, which is optimal
    y = -0.5 * rd
    assert float(flee_time(game, 0.0, y)) == pytest.approx(
        float(straight_time(game, 0.0, y)), rel=1e-12
    )
    assert float(flee_time(game, 0.0, y)) == pytest.approx(float(game.value(0.0, y)), rel=1e-9)
    # centre straight ahead: a half turn first, unless reversing is allowed
    t_half = np.pi * game.half_axle / vr
    ahead = float(flee_time(game, 0.0, -y))
    assert ahead > float(flee_time(game, 0.0, y)) + 0.99 * t_half * (vr - vd) / vr
    assert float(flee_time(game, 0.0, -y, allow_reverse=True)) == pytest.approx(
        float(flee_time(game, 0.0, y)), rel=1e-12
    )


def test_baselines_outside_and_invalid():
    game = GAMES["paper"]
    for f in (straight_time, flee_time):
        out = f(game, [3.0, np.nan, 0.0], [0.0, 0.0, np.inf])
        assert out[0] == 0.0 and np.isnan(out[1]) and np.isnan(out[2])
        assert f(game, np.zeros((2, 3)), 0.0).shape == (2, 3)
    with pytest.raises(ValueError):
        straight_time(game, [1.0, 2.0], [1.0, 2.0, 3.0])
