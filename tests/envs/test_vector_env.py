"""Tests of the native vector environment (ddr_escape.envs.EscapeVectorEnv)."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("gymnasium")

from ddr_escape.envs import EscapeEnv, EscapeVectorEnv  # noqa: E402

N = 6


def compare(n_steps=250, policy="optimal", **kwargs):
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
                    assert np.allclose(info["regret"][i], inf["regret"], atol=1e-12,
                                       equal_nan=True)
            assert (bool(terms[i]), bool(truncs[i])) == (te, tr)
            worst = max(worst, float(np.max(np.abs(o - obs[i]))), abs(r - rewards[i]))
            assert info["region"][i] == inf["region"]
            assert abs(info["value"][i] - inf["value"]) <= 1e-12
            assert np.allclose(info["optimal_action"][i], inf["optimal_action"], atol=1e-12)
    return ends, worst


@pytest.mark.parametrize("kwargs", [
    {},
    {"role": "pursuer", "observation": "world"},
    {"opponent": "chase", "observation": "normalized", "max_episode_time": 3.0},
    {"region": "rotation", "control_period": 0.02},
])
def test_matches_separate_environments(kwargs):
    policy = "random" if kwargs.get("opponent") == "chase" else "optimal"
    ends, worst = compare(policy=policy, **kwargs)
    assert ends >= N  # every sub-environment ended at least once on average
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
