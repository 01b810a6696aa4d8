"""The certified bounds of the several-regions game (ddr_escape.multi.bounds, docs/multi.md).

* N = 1: both bounds are the library's exact value (to 1e-9 relative), and the
  plan is the paper's optimal play (its turn and its direction);
* coincident regions: the single-region value;
* lower <= upper for any game and state (hypothesis);
* the upper bound is what it says: checked independently, the plan's robot is
  outside every reachable disc right after the returned time and not right before.
"""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from ddr_escape.multi import MultiGame
from ddr_escape.multi.bounds import open_loop_plan, plan_times
from ddr_escape.solution.value import solve, value

from parameter_sets import GAMES


def random_inside(rng, radius, n):
    r = radius * np.sqrt(rng.uniform(0.0, 1.0, n))
    th = rng.uniform(0.0, 2 * np.pi, n)
    return np.stack([r * np.sin(th), r * np.cos(th)], axis=-1)


def single(game):
    regions = [(game.pursuer_speed, game.detection_radius)]
    return MultiGame(game.evader_speed, game.half_axle, regions)


def test_one_region_both_bounds_are_the_exact_value_over_every_parameter_set():
    rng = np.random.default_rng(16)
    for name, game in GAMES.items():
        p = random_inside(rng, game.detection_radius, 3000)
        exact = value(game, p[:, 0], p[:, 1])
        lo, up = single(game).bounds(p[:, None, :])
        scale = np.maximum(exact, game.half_axle / game.evader_speed)
        assert np.max(np.abs(lo - exact) / scale) <= 1e-9, name
        assert np.max(np.abs(up - exact) / scale) <= 1e-9, name


def test_one_region_the_search_alone_finds_the_exact_value():
    """Without the single-region seeds the sampled search + refinement reaches V to 1e-9."""
    rng = np.random.default_rng(17)
    for name, game in GAMES.items():
        p = random_inside(rng, game.detection_radius, 2000)
        exact = value(game, p[:, 0], p[:, 1])
        mg = single(game)
        up = open_loop_plan(mg, mg.check_centres(p[:, None, :]), seeds=False).time
        scale = np.maximum(exact, game.half_axle / game.evader_speed)
        assert np.max(np.abs(up - exact) / scale) <= 1e-9, name


def test_one_region_the_plan_is_the_papers_optimal_play():
    """Turn = the optimal rotation in place; direction = the final translation's (eq. 18)."""
    rng = np.random.default_rng(7)
    for name, game in GAMES.items():
        p = random_inside(rng, 0.999 * game.detection_radius, 500)
        sol = solve(game, p[:, 0], p[:, 1])
        plan = single(game).plan(p[:, None, :])
        turn = -sol.rotation_rate * sol.rotation_time  # clockwise angle, rad
        scale = game.half_axle / game.evader_speed
        np.testing.assert_allclose(plan.rotation_time, sol.rotation_time, atol=1e-6 * scale)
        rotating = sol.rotation_time > 1e-6 * scale
        np.testing.assert_allclose(plan.turn[rotating], turn[rotating], atol=1e-6, err_msg=name)
        backward = np.cos(sol.terminal_angle) > 0
        np.testing.assert_array_equal(plan.direction, np.where(backward, -1, 1), err_msg=name)


def test_coincident_regions_give_the_single_region_value():
    rng = np.random.default_rng(3)
    for name, game in GAMES.items():
        p = random_inside(rng, game.detection_radius, 1000)
        exact = value(game, p[:, 0], p[:, 1])
        regions = [(game.pursuer_speed, game.detection_radius)] * 3
        mg = MultiGame(game.evader_speed, game.half_axle, regions)
        lo, up = mg.bounds(np.repeat(p[:, None, :], 3, axis=1))
        scale = np.maximum(exact, game.half_axle / game.evader_speed)
        assert np.max(np.abs(lo - exact) / scale) <= 1e-9, name
        assert np.max(np.abs(up - exact) / scale) <= 1e-9, name


def test_a_region_strictly_inside_another_one_reachable_disc_changes_nothing():
    """Region 2 (smaller, slower, same centre) is always covered by region 1: the value is V_1."""
    game = GAMES["paper"]
    mg = MultiGame(1.0, 1.0, [(0.6, 2.0), (0.3, 1.5)])
    p = random_inside(np.random.default_rng(5), 1.5, 1000)
    lo, up = mg.bounds(np.repeat(p[:, None, :], 2, axis=1))
    exact = value(game, p[:, 0], p[:, 1])
    np.testing.assert_allclose(lo, exact, rtol=1e-12)
    np.testing.assert_allclose(up, exact, rtol=1e-9, atol=1e-12)


def escaped(mg, centres, plan, t):
    """Independent check: the plan's robot at time t is outside every reachable disc."""
    sig = np.maximum(t - plan.rotation_time, 0.0)
    u = plan.direction[:, None] * np.stack([np.sin(plan.turn), np.cos(plan.turn)], axis=-1)
    robot = mg.evader_speed * sig[:, None] * u
    dist = np.linalg.norm(robot[:, None, :] - centres, axis=-1)
    return np.all(dist > mg.radii + mg.speeds * t[:, None], axis=-1)


def test_the_upper_bound_is_the_first_time_the_plan_has_surely_escaped():
    rng = np.random.default_rng(11)
    for regions in ([(0.6, 2.0), (0.3, 3.0)], [(0.5, 2.0), (0.5, 2.0)],
                    [(0.2, 1.5), (0.8, 2.5), (0.4, 2.0)]):
        mg = MultiGame(1.0, 1.0, regions)
        c = rng.uniform(-2.5, 2.5, (4000, len(regions), 2))
        plan = mg.plan(c)
        held = plan.time > 0
        t = plan.time[held]
        sub = type(plan)(*(getattr(plan, f)[held] for f in ("time", "turn", "direction",
                                                           "rotation_time", "exact")))
        # where the plan claims to be exact it meets the lower bound
        lo = mg.lower_bound(c)
        assert np.all(np.abs(plan.time - lo)[plan.exact] <= 1e-12 * (1 + lo[plan.exact]))
        assert plan.exact.mean() > 0.3
        assert escaped(mg, c[held], sub, t * (1 + 1e-9) + 1e-12).all()
        assert not escaped(mg, c[held], sub, t * (1 - 1e-9) - 1e-12).any()
        # and it is the time plan_times gives for the returned plan
        again = plan_times(mg, c[held], sub.turn[:, None], sub.direction[:, None].astype(float))
        np.testing.assert_allclose(again[:, 0], t, rtol=1e-12, atol=1e-12)


def test_the_optimiser_is_within_rounding_of_a_dense_search_almost_everywhere():
    """Tightness (not validity): against 4001 turns per direction, missed minima are rare.

    For N >= 2 the plan's time T(alpha) is piecewise smooth with kinks and jumps; the
    sampled bracketing can miss a narrow local minimum (docs/multi.md). The bound stays
    certified; this test pins how rare that is, so that a worse optimiser fails it.
    """
    rng = np.random.default_rng(2)
    mg = MultiGame(1.0, 1.0, [(0.6, 2.0), (0.3, 3.0)])
    c = rng.uniform(-2.5, 2.5, (600, 2, 2))
    up = mg.upper_bound(c)
    turns = np.linspace(-np.pi / 2, np.pi / 2, 4001)
    inside = (np.linalg.norm(c, axis=-1) <= mg.radii).any(axis=-1)
    dense = np.zeros(len(c))
    for i in np.nonzero(inside)[0]:
        t = [plan_times(mg, c[i:i + 1], turns[None, :], d).min() for d in (1.0, -1.0)]
        dense[i] = min(t)
    gap = up - dense
    assert np.mean(gap > 1e-9) <= 0.01  # measured 0.05 % for N = 2
    assert np.max(gap) < 0.1


@settings(max_examples=60, deadline=None)
@given(
    st.lists(st.tuples(st.floats(0.0, 0.95), st.floats(1.05, 6.0)), min_size=1, max_size=3),
    st.integers(0, 2**32 - 1),
)
def test_lower_bound_never_exceeds_upper_bound(regions, seed):
    mg = MultiGame(1.0, 1.0, regions)
    rng = np.random.default_rng(seed)
    c = rng.uniform(-6.0, 6.0, (64, len(regions), 2))
    lo, up = mg.bounds(c)
    assert np.all(lo <= up * (1 + 1e-9) + 1e-12)
