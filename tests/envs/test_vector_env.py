"""Tests of the native vector environment (ddr_escape.envs.EscapeVectorEnv)."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("gymnasium")

from ddr_escape.envs import EscapeEnv, EscapeVectorEnv  # noqa: E402

N = 6


def compare(n_steps=250, policy="optimal", tol=1e-12, **kwargs):
    """Step a vector env and N single envs side by side; returns (episode ends, worst diff)."""
    region = kwargs.pop("region", "any")
    vec = EscapeVectorEnv(N, region=region, **kwargs)
    singles = [EscapeEnv(**kwargs) for _ in range(N)]
    options = {"region": region}
    obs, info = vec.reset(seed=10)
    firsts = [e.reset(seed=10 + i, options=options)[0] for i, e in enumerate(singles)]
    assert np.array_equal(obs, np.array(firsts))
    rng = np.random.default_rng(0)
    done = [False] * N
    ends, worst = 0, 0.0
    for _ in range(n_steps):
        if policy == "optimal":
            actions = info["optimal_action"]
        else:
            actions = rng.uniform(-1, 1, (N, 2))
        obs, rewards, terms, truncs, info = vec.step(actions)
        for i, env in enumerate(singles):
            if done[i]:  # next-step autoreset: the vector env reset this one
                o, inf = env.reset(options=options)
                r, te, tr, done[i] = 0.0, False, False, False
            else:
                o, r, te, tr, inf = env.step(actions[i])
                done[i] = te or tr
                if done[i]:
                    ends += 1
                    assert info["_regret"][i]
                    assert np.allclose(info["regret"][i], inf["regret"], atol=tol,
                                       equal_nan=True)
            assert (bool(terms[i]), bool(truncs[i])) == (te, tr)
            worst = max(worst, float(np.max(np.abs(o - obs[i]))), abs(r - rewards[i]))
            assert info["region"][i] == inf["region"]
            assert abs(info["value"][i] - inf["value"]) <= tol
            assert np.allclose(info["optimal_action"][i], inf["optimal_action"],
                               atol=max(tol, 1e-12 if tol <= 1e-12 else 1e-6))
    return ends, worst


@pytest.mark.parametrize("kwargs", [
    {"opponent": "held-optimal"},
    {"role": "pursuer", "observation": "world", "opponent": "held-optimal"},
    {"opponent": "chase", "observation": "normalized", "max_episode_time": 3.0},
    {"region": "rotation", "control_period": 0.02, "opponent": "held-optimal"},
])
def test_matches_separate_environments(kwargs):
    policy = "random" if kwargs.get("opponent") == "chase" else "optimal"
    ends, worst = compare(policy=policy, **kwargs)
    assert ends >= N  # every sub-environment ended at least once on average
    assert worst <= 1e-12


@pytest.mark.parametrize("kwargs", [
    {"control_period": 0.1},
    {"role": "pursuer", "observation": "world", "control_period": 0.1},
])
def test_matches_separate_environments_against_the_optimal_reply(kwargs):
    """Against the optimal opponent (the continuous-time reply, reply_many on N rows or on
    one): the same plays to 1e-9 (the step-size control may decide differently at ulps)."""
    ends, worst = compare(n_steps=50, tol=1e-9, **kwargs)
    assert ends >= 2
    assert worst <= 1e-9


@pytest.mark.parametrize(("period", "observation", "dispersal"), [
    (0.05, "reduced", "upper"), (0.05, "world", "lower"), (0.01, "normalized", "upper")])
def test_the_one_period_reply_is_the_same_in_both_environments(period, observation,
                                                                dispersal):
    """The evader agent against the optimal pursuer: EscapeVectorEnv's fused loop and
    EscapeEnv's one play run the same rule (period_reply.reply_one) on the same actions."""
    ends, worst = compare(n_steps=60 if period == 0.05 else 120, policy="random", tol=1e-12,
                          control_period=period, observation=observation,
                          dispersal=dispersal,
                          max_episode_time=2.0 if period == 0.05 else 1.0)
    assert ends >= N
    assert worst <= 1e-12


def test_spaces_seeds_and_autoreset():
    vec = EscapeVectorEnv(4)
    assert vec.observation_space.shape == (4, 2) and vec.action_space.shape == (4, 2)
    a, _ = vec.reset(seed=3)
    b, _ = vec.reset(seed=[3, 4, 5, 6])
    assert np.array_equal(a, b)
    c, _ = EscapeVectorEnv(4).reset(seed=3)
    assert np.array_equal(a, c) and not np.array_equal(a[0], a[1])
    vec.reset(seed=0, options=None)
    total = np.zeros(4)
    finished = np.zeros(4, dtype=bool)
    info = vec._info()
    for _ in range(400):
        obs, r, te, tr, info = vec.step(info["optimal_action"])
        total += np.where(finished, 0.0, r)
        if "escape_time" in info:
            m = info["_escape_time"] & ~finished
            assert np.allclose(total[m], -info["escape_time"][m], atol=1e-12)
            finished |= m
        if finished.all():
            break
    assert finished.all()


def test_bad_arguments():
    with pytest.raises(ValueError, match="num_envs"):
        EscapeVectorEnv(0)
    with pytest.raises(ValueError, match="opponent"):
        EscapeVectorEnv(2, opponent="flee")
    vec = EscapeVectorEnv(2)
    with pytest.raises(ValueError, match="seed"):
        vec.reset(seed=[1, 2, 3])
    vec.reset(seed=0)
    with pytest.raises(ValueError, match="finite"):
        vec.step(np.full((2, 2), np.nan))
    for bad in (np.zeros((2, 2, 1)), np.zeros(4), np.zeros((4, 2)), np.zeros((2, 2)) + 0j,
                np.zeros((2, 2), dtype=bool), [[0.0, 0.0], [0.0]]):
        with pytest.raises(ValueError, match=r"shape \(2, 2\)"):
            vec.step(bad)
    vec.step(np.zeros((2, 2), dtype=int))


@pytest.mark.parametrize("n", [10**12, 2**40, -1, 1.5, True])
def test_num_envs_is_checked_against_its_limit_before_allocation(n):
    from ddr_escape.model._policy import MAX_ENVS

    with pytest.raises(ValueError, match=f"num_envs.*{MAX_ENVS}"):
        EscapeVectorEnv(n)


def test_make_vec_returns_the_native_vector_env():
    import gymnasium as gym

    import ddr_escape.envs

    vec = gym.make_vec(ddr_escape.envs.ENV_ID, num_envs=3, control_period=0.1, role="pursuer")
    assert isinstance(vec, EscapeVectorEnv)
    assert vec.num_envs == 3 and vec.period == 0.1 and vec.role == "pursuer"
    obs, _ = vec.reset(seed=1)
    assert obs.shape == (3, 2)
    vec.step(vec.action_space.sample())
