"""Tests of the two-player environment (ddr_escape.envs.parallel_env) with the real API test."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("pettingzoo")

from pettingzoo.test import parallel_api_test, parallel_seed_test  # noqa: E402

from ddr_escape.envs import EscapeEnv, parallel_env  # noqa: E402


@pytest.mark.parametrize("observation", ["reduced", "world"])
def test_passes_pettingzoos_api_test(observation):
    parallel_api_test(parallel_env(observation=observation), num_cycles=300)


def test_seeded_runs_repeat():
    parallel_seed_test(lambda: parallel_env(control_period=0.1))


def test_zero_sum_and_the_optimal_pair_plays_the_value():
    env = parallel_env(control_period=0.01)
    for seed in range(10):
        obs, infos = env.reset(seed=seed)
        total = 0.0
        while env.agents:
            actions = {a: infos[a]["optimal_action"] for a in env.agents}
            obs, rewards, terms, truncs, infos = env.step(actions)
            assert rewards["evader"] == -rewards["pursuer"]
            total += rewards["evader"]
        assert terms["evader"] and terms["pursuer"]
        info = infos["evader"]
        assert total == pytest.approx(-info["escape_time"], abs=1e-12)
        assert abs(info["regret"]) <= 5e-3 and infos["pursuer"]["regret"] == info["regret"]


def test_same_play_as_the_single_agent_env_against_the_held_optimal_pursuer():
    """Both agents hold their actions: the single env's "held-optimal" pursuer."""
    par = parallel_env(observation="world")
    single = EscapeEnv(observation="world", opponent="held-optimal")
    rng = np.random.default_rng(2)
    obs, infos = par.reset(seed=4)
    obs1, info1 = single.reset(seed=4)
    assert np.array_equal(obs["evader"], obs1)
    while par.agents:
        a = rng.uniform(-1, 1, 2)
        obs, rewards, terms, truncs, infos = par.step(
            {"evader": a, "pursuer": infos["pursuer"]["optimal_action"]})
        obs1, r1, te1, tr1, info1 = single.step(a)
        assert np.allclose(obs["evader"], obs1, atol=1e-13)
        assert rewards["evader"] == pytest.approx(r1)
        assert (terms["evader"], truncs["evader"]) == (te1, tr1)


def test_needs_both_actions_and_no_others():
    env = parallel_env()
    env.reset(seed=0)
    with pytest.raises(ValueError, match="pursuer"):
        env.step({"evader": np.zeros(2)})
    with pytest.raises(ValueError, match="unknown agents.*'Pursuer'"):
        env.step({"evader": np.zeros(2), "pursuer": np.zeros(2), "Pursuer": np.zeros(2)})
    with pytest.raises(ValueError, match=r"shape \(2,\)"):
        env.step({"evader": np.zeros((2, 1)), "pursuer": np.zeros(2)})
    with pytest.raises(ValueError, match="dict"):
        env.step([np.zeros(2), np.zeros(2)])


def test_the_aec_form_passes_pettingzoos_api_test():
    from pettingzoo.test import api_test

    from ddr_escape.envs import env as aec_env

    api_test(aec_env(), num_cycles=50)
