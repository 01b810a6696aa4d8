"""The regret leaderboard: statistics by start region, failures, and the lockstep evaluation."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ddr_escape import Game
from ddr_escape.analysis._baselines import straight_time
from ddr_escape.analysis._leaderboard import (
    Episodes,
    evaluate_policy,
    leaderboard_table,
    summarize,
)


def _episodes(regret, region, escaped) -> Episodes:
    n = len(regret)
    regret = np.asarray(regret, dtype=float)
    return Episodes(np.arange(n), np.asarray(region), np.ones(n), 1.0 + regret,
                    np.asarray(escaped, dtype=bool), regret)


# ---------------------------------------------------------------------- the statistics
def test_statistics_by_region_against_a_hand_computation():
    # primary: 0, 1, ..., 20 (21 values: the 95th percentile is the 20th of 21 sorted values,
    # 0.95 * 20 = 19 exactly); rotation: 2, 4 with one failure; one measure-zero start.
    regret = [*range(21), 2.0, 4.0, 7.0]
    region = ["primary"] * 21 + ["rotation", "rotation", "dispersal"]
    escaped = [True] * 22 + [False, True]
    rows = summarize(_episodes(regret, region, escaped), algorithm="X", seed=3)
    assert [r["start region"] for r in rows] == ["all", "primary", "rotation"]
    assert all(r["algorithm"] == "X" and r["seed"] == 3 for r in rows)
    everything, primary, rotation = rows
    assert everything["starts"] == 24 and primary["starts"] == 21 and rotation["starts"] == 2
    assert everything["mean regret (s)"] == pytest.approx((210 + 2 + 4 + 7) / 24, abs=1e-12)
    assert primary["mean regret (s)"] == pytest.approx(10.0, abs=1e-12)
    assert primary["p95 regret (s)"] == pytest.approx(19.0, abs=1e-12)
    # two values 2, 4: linear interpolation at 95 % of the way
    assert rotation["p95 regret (s)"] == pytest.approx(2 + 0.95 * 2, abs=1e-12)
    assert (everything["not escaped"], primary["not escaped"], rotation["not escaped"]) == (1, 0, 1)
    assert (everything["lower bound"], primary["lower bound"], rotation["lower bound"]) == (
        True, False, True)


def test_a_region_without_starts_has_no_statistics():
    rows = summarize(_episodes([0.5, 0.25], ["primary", "primary"], [True, True]))
    rotation = rows[2]
    assert rotation["starts"] == 0 and rotation["not escaped"] == 0
    assert math.isnan(rotation["mean regret (s)"]) and math.isnan(rotation["p95 regret (s)"])
    assert "n/a" in leaderboard_table(rows).splitlines()[-1]


def test_the_table_marks_lower_bounds_and_hides_the_flag():
    rows = summarize(_episodes([0.125, 3.0], ["primary", "rotation"], [True, False]),
                     algorithm="PPO")
    lines = leaderboard_table(rows).splitlines()
    assert lines[0] == ("| algorithm | start region | starts | mean regret (s) | "
                        "p95 regret (s) | not escaped |")
    assert lines[2] == "| PPO | all | 2 | >= 1.5625 | >= 2.8562 | 1 |"
    assert lines[3] == "| PPO | primary | 1 | 0.1250 | 0.1250 | 0 |"
    assert lines[4] == "| PPO | rotation | 1 | >= 3.0000 | >= 3.0000 | 1 |"
    assert "lower bound" not in lines[0]


def test_a_rounding_error_below_the_last_digit_prints_as_zero():
    """-4e-15 s (the optimal play's rounding) is "0.0000", not "-0.0000"; -1e-3 keeps its sign."""
    rows = summarize(_episodes([-4e-15, -4e-15], ["primary", "primary"], [True, True]))
    assert leaderboard_table(rows).splitlines()[2] == "| all | 2 | 0.0000 | 0.0000 | 0 |"
    rows = summarize(_episodes([-1e-3], ["primary"], [True]))
    assert "| -0.0010 |" in leaderboard_table(rows).splitlines()[2]


@pytest.mark.parametrize("field", ["region", "optimal_time", "time", "escaped", "regret"])
def test_episodes_refuse_arrays_of_another_length(field):
    arrays = {"region": np.array(["primary"] * 3), "optimal_time": np.ones(3),
              "time": np.ones(3), "escaped": np.ones(3, dtype=bool), "regret": np.zeros(3)}
    arrays[field] = arrays[field][:2]
    with pytest.raises(ValueError, match=field):
        Episodes(np.arange(3), **arrays)


def test_episodes_refuse_a_regret_that_is_not_finite():
    with pytest.raises(ValueError, match="regret must be finite"):
        _episodes([0.0, math.nan], ["primary"] * 2, [True, False])


# ---------------------------------------------------------------------- the evaluation
PERIOD = 0.05


def _factory(horizon: float, observation: str = "normalized"):
    from ddr_escape.envs import EscapeEnv

    return lambda: EscapeEnv(observation=observation, control_period=PERIOD,
                             max_episode_time=horizon)


def _optimal(obs, infos):
    return np.array([info["optimal_action"] for info in infos])


def test_lockstep_evaluation_is_one_at_a_time_play():
    """Each episode of the lockstep evaluation is the episode played alone with its seed."""
    pytest.importorskip("gymnasium")
    seeds = [3, 11, 12, 40, 41]
    make = _factory(30.0)
    episodes = evaluate_policy(make, _optimal, seeds)
    for k, seed in enumerate(seeds):
        env = make()
        _, info = env.reset(seed=seed)
        assert episodes.region[k] == info["region"]
        assert episodes.optimal_time[k] == info["optimal_time"]
        done = False
        while not done:
            _, _, terminated, truncated, info = env.step(info["optimal_action"])
            done = terminated or truncated
        assert terminated and episodes.escaped[k]
        assert episodes.time[k] == info["escape_time"] and episodes.regret[k] == info["regret"]
        assert episodes.regret[k] == pytest.approx(info["escape_time"] - info["optimal_time"],
                                                   abs=1e-12)


def test_the_straight_evader_is_optimal_in_the_primary_region_and_bounded_elsewhere():
    """Independent closed form: against any pursuer the open-loop straight evader escapes no
    later than against the best response, ``straight_time``, which is V in the primary region."""
    pytest.importorskip("gymnasium")
    game = Game.paper()
    make = _factory(30.0)
    results, starts = [], []
    for seed in range(30):
        direction = []

        def straight(obs, infos, direction=direction):
            if not direction:  # the start fixes the direction: backward if the centre is ahead
                starts.append(np.asarray(obs)[0] * game.detection_radius)
                direction.append(-1.0 if obs[0][1] > 0 else 1.0)
            return np.full((len(obs), 2), direction[0])

        results.append(evaluate_policy(make, straight, [seed]))
    episodes = Episodes(*(np.concatenate([getattr(e, f) for e in results]) for f in
                          ("seeds", "region", "optimal_time", "time", "escaped", "regret")))
    x, y = np.array(starts).T
    bound = straight_time(game, x, y)
    # 1e-8 s: this tests the evaluation, not the opponent's accuracy (tests/envs do); an
    # opponent that replies in continuous time by integration is off by a few 1e-9 s
    tol = 1e-8
    assert episodes.escaped.all()
    assert {"primary", "rotation"} <= set(episodes.region)
    assert np.all(episodes.time <= bound + tol)
    primary = episodes.region == "primary"
    np.testing.assert_allclose(episodes.regret[primary], 0.0, atol=tol)
    np.testing.assert_allclose(episodes.time[primary], bound[primary], atol=tol)
    row = summarize(episodes)[1]
    assert row["start region"] == "primary" and abs(row["mean regret (s)"]) < tol


def test_an_evader_that_stands_still_never_escapes_and_counts_with_a_lower_bound():
    pytest.importorskip("gymnasium")
    horizon = 2.0
    episodes = evaluate_policy(_factory(horizon), lambda obs, infos: np.zeros((len(obs), 2)),
                               [0, 1, 2])
    assert not episodes.escaped.any()
    np.testing.assert_allclose(episodes.time, horizon, atol=1e-9)
    np.testing.assert_allclose(episodes.regret, horizon - episodes.optimal_time, atol=1e-9)
    first = summarize(episodes)[0]
    assert first["not escaped"] == 3 and first["lower bound"]


def test_bad_evaluations_are_refused():
    pytest.importorskip("gymnasium")
    make = _factory(1.0)
    with pytest.raises(ValueError, match="seeds"):
        evaluate_policy(make, _optimal, [])
    with pytest.raises(ValueError, match="max_steps"):
        evaluate_policy(make, _optimal, [0], max_steps=0)
    with pytest.raises(ValueError, match="one action per observation"):
        evaluate_policy(make, lambda obs, infos: np.zeros((len(obs) + 1, 2)), [0, 1])
    with pytest.raises(RuntimeError, match="max_steps"):
        evaluate_policy(make, lambda obs, infos: np.zeros((len(obs), 2)), [0], max_steps=3)
