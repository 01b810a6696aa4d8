"""Two-turn plans (ddr_escape.multi._plans, docs/multi.md "Two-turn plans").

* the closed form reduces to the one-turn plan's time (no first run; a first run long
  enough to escape on it);
* the guarantee holds in play: the two-turn plan, held phase by phase, escapes by its
  computed time against every region strategy of multi._strategies and against random
  regions, from starts where it escapes on its second run;
* the best two-turn plan a search finds is never better than the exact one-turn bound
  on these starts (the negative result of the docs).
"""

from __future__ import annotations

import numpy as np
import pytest

from ddr_escape.multi import MultiGame, play
from ddr_escape.multi._bounds import plan_times
from ddr_escape.multi._plans import TwoTurnPlanEvader, two_turn_times
from ddr_escape.multi._study import random_starts

GAME = MultiGame(1.0, 1.0, [(0.5, 2.0), (0.3, 2.5)])


def test_two_turn_plans_reduce_to_one_turn_plans():
    P = random_starts(GAME, 200, 3)
    rng = np.random.default_rng(4)
    a = rng.uniform(-np.pi / 2, np.pi / 2, (len(P), 6))
    d = np.where(rng.uniform(size=a.shape) < 0.5, -1.0, 1.0)
    one = plan_times(GAME, P, a, d)
    # no first turn, no first run: the second turn and run are the one-turn plan
    np.testing.assert_allclose(two_turn_times(GAME, P, 0.0, 1.0, 0.0, a, d), one, rtol=1e-13)
    # a first run long enough to escape on it
    np.testing.assert_allclose(two_turn_times(GAME, P, a, d, 1e3, 0.3, 1.0), one, rtol=1e-13)


def second_run_plans(count, seed):
    """Starts with a two-turn plan (turns and a first run all > 0) escaping on its second run."""
    rng = np.random.default_rng(seed)
    P = random_starts(GAME, 40, seed)
    a1 = rng.uniform(-1.2, 1.2, (len(P), 400))
    d1 = np.where(rng.uniform(size=a1.shape) < 0.5, -1.0, 1.0)
    s1 = rng.uniform(0.2, 1.0, a1.shape)
    a2 = rng.uniform(-1.5, 1.5, a1.shape)
    d2 = np.where(rng.uniform(size=a1.shape) < 0.5, -1.0, 1.0)
    T = two_turn_times(GAME, P, a1, d1, s1, a2, d2)
    w = GAME.half_axle / GAME.evader_speed
    on_second = T > (np.abs(a1) + np.abs(a2)) * w + s1  # escapes after the second turn
    T = np.where(on_second, T, np.inf)
    k = np.argmin(T, axis=1)
    rows = np.arange(len(P))
    out = []
    for i in rows[np.isfinite(T[rows, k])][:count]:
        j = k[i]
        out.append((P[i], (a1[i, j], d1[i, j], s1[i, j], a2[i, j], d2[i, j]), T[i, j]))
    return out


@pytest.mark.parametrize("pursuers", ["independent", "guard", "chase", "stationary"])
def test_a_two_turn_plan_escapes_by_its_guarantee_against_region_strategies(pursuers):
    cases = second_run_plans(3, 5)
    assert len(cases) == 3
    for start, plan, guarantee in cases:
        result = play(GAME, start, evader=TwoTurnPlanEvader(GAME, *plan), pursuers=pursuers,
                      control_period=0.05, max_time=guarantee + 2.0)
        assert np.isfinite(result.escape_time)
        assert result.escape_time <= guarantee + 1e-9, (pursuers, plan)


def test_a_two_turn_plan_escapes_by_its_guarantee_against_random_regions():
    cases = second_run_plans(2, 6)
    rng = np.random.default_rng(7)
    for start, plan, guarantee in cases:
        for _ in range(3):
            headings = rng.uniform(0, 2 * np.pi, (64, 2))

            def regions(t, robot, centres, h=headings):  # full speed, a new heading per 0.1 s
                row = h[min(int(t / 0.1), len(h) - 1)]
                return np.stack([GAME.speeds, row], axis=-1)

            result = play(GAME, start, evader=TwoTurnPlanEvader(GAME, *plan),
                          pursuers=regions, control_period=0.05, max_time=guarantee + 2.0)
            assert result.escape_time <= guarantee + 1e-9


def test_no_two_turn_plan_found_beats_the_one_turn_bound():
    P = random_starts(GAME, 60, 8)
    upper = GAME.plan(P).time
    rng = np.random.default_rng(9)
    shape = (len(P), 3000)
    T = two_turn_times(GAME, P, rng.uniform(-np.pi / 2, np.pi / 2, shape),
                       np.where(rng.uniform(size=shape) < 0.5, -1.0, 1.0),
                       rng.uniform(0, 1, shape) * upper[:, None],
                       rng.uniform(-np.pi / 2, np.pi / 2, shape),
                       np.where(rng.uniform(size=shape) < 0.5, -1.0, 1.0))
    assert np.all(T.min(axis=1) >= upper * (1 - 1e-12))
