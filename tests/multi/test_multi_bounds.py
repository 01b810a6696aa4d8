"""The certified bounds of the several-regions game (ddr_escape.multi._bounds, docs/multi.md).

* N = 1: both bounds are the library's exact value (to 1e-9 relative), and the
  plan is the paper's optimal play (its turn and its direction);
* coincident regions: the single-region value;
* lower <= upper for any game and state (hypothesis);
* the upper bound is what it says: checked independently, the plan's robot is
  outside every reachable disc right after the returned time and not right before;
* the optimisation over the turn is exact: never worse than a dense search.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ddr_escape.multi import MultiGame
from ddr_escape.multi._bounds import open_loop_plan, plan_times
from ddr_escape.solution._value import solve, value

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
    """Without the single-region seeds the certified search reaches V to 1e-9."""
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


def clearance(mg, centres, plan, t):
    """Independent check: min_i (|R(t) - p_i| - r_i - V_i t) of the plan's robot R, m."""
    sig = np.maximum(t - plan.rotation_time, 0.0)
    u = plan.direction[:, None] * np.stack([np.sin(plan.turn), np.cos(plan.turn)], axis=-1)
    robot = mg.evader_speed * sig[:, None] * u
    dist = np.linalg.norm(robot[:, None, :] - centres, axis=-1)
    return np.min(dist - (mg.radii + mg.speeds * t[:, None]), axis=-1)


def escaped(mg, centres, plan, t):
    """The plan's robot at time t is outside every reachable disc."""
    return clearance(mg, centres, plan, t) > 0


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
        # right after t the robot is outside every reachable disc. The optimum may be a
        # window between two regions' intervals that closes to one instant (a jump of
        # T(alpha)): there the plan found has a window a few ulp wide, so the
        # independent check allows rounding.
        after = np.full(t.size, -np.inf)
        for delta in np.logspace(-15, -9, 13):
            after = np.maximum(after, clearance(mg, c[held], sub, t * (1 + delta) + delta))
        assert np.all(after >= -1e-13 * (1 + t))
        assert np.mean(after > 0) > 0.95  # measured: 1 % or less are such instants
        # ... and not right before
        assert not escaped(mg, c[held], sub, t * (1 - 1e-9) - 1e-12).any()
        # and it is the time plan_times gives for the returned plan
        again = plan_times(mg, c[held], sub.turn[:, None], sub.direction[:, None].astype(float))
        np.testing.assert_array_equal(again[:, 0], t)


DENSE_GAMES = (
    [(0.6, 2.0), (0.3, 3.0)],
    [(0.5, 2.0), (0.5, 2.0)],
    [(0.8, 2.5), (0.2, 1.5)],
    [(0.2, 1.5), (0.8, 2.5), (0.4, 2.0)],
)


def dense_best(mg, c, turns):
    """The best of a dense set of turns, both directions, for each state of c."""
    best = np.full(len(c), np.inf)
    for d in (1.0, -1.0):
        for start in range(0, len(c), 16):
            block = c[start:start + 16]
            t = plan_times(mg, block, np.broadcast_to(turns, (len(block), turns.size)), d)
            best[start:start + 16] = np.minimum(best[start:start + 16], t.min(axis=-1))
    return best


@pytest.mark.parametrize("regions", DENSE_GAMES)
def test_the_exact_optimiser_is_never_worse_than_a_dense_search(regions):
    """Against 20,001 turns per direction the optimum is never worse (to 1e-12 relative).

    Both with the single-region seeds and without them (the certified search alone),
    on random states of random scale; the returned plan's time is its plan_times.
    """
    rng = np.random.default_rng(len(regions) * 7 + int(10 * regions[0][0]))
    mg = MultiGame(1.0, 1.0, regions)
    rmax = max(r for _, r in regions)
    c = rng.uniform(-1.2 * rmax, 1.2 * rmax, (1500, len(regions), 2))
    inside = (np.linalg.norm(c, axis=-1) <= mg.radii).any(axis=-1)
    c = c[inside][:150]
    dense = dense_best(mg, c, np.linspace(-np.pi / 2, np.pi / 2, 20001))
    for seeds in (True, False):
        plan = open_loop_plan(mg, c, seeds=seeds)
        assert np.all(plan.time <= dense * (1 + 1e-12)), seeds
        again = plan_times(mg, c, plan.turn[:, None], plan.direction[:, None].astype(float))
        np.testing.assert_array_equal(again[:, 0], plan.time)


def test_a_jump_of_the_escape_time_is_approached_from_the_window_side():
    """Where the optimum is the limit at a touch lo_j = hi_k, the plan found escapes
    through the window: it is within rounding of that limit, and the dense search,
    which cannot land on the jump, is never better."""
    rng = np.random.default_rng(4)
    mg = MultiGame(1.0, 1.0, [(0.6, 2.0), (0.3, 3.0)])
    c = rng.uniform(-2.5, 2.5, (3000, 2, 2))
    c = c[(np.linalg.norm(c, axis=-1) <= mg.radii).any(axis=-1)]
    plan = open_loop_plan(mg, c, seeds=False)
    # a jump: T a little to either side of the returned turn differs by much more than rounding
    step = 1e-7
    left = plan_times(mg, c, (plan.turn - step)[:, None], plan.direction[:, None].astype(float))
    right = plan_times(mg, c, (plan.turn + step)[:, None], plan.direction[:, None].astype(float))
    jump = np.maximum(left[:, 0], right[:, 0]) > plan.time + 1e-3
    assert jump.sum() >= 3  # such optima exist ...
    sel = np.nonzero(jump)[0][:40]
    dense = dense_best(mg, c[sel], np.linspace(-np.pi / 2, np.pi / 2, 40001))
    assert np.all(plan.time[sel] <= dense * (1 + 1e-12))  # ... and are found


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
