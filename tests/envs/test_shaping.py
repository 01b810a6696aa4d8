"""ValueShaping: the shaped return is minus the regret, the rest of the environment untouched."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

pytest.importorskip("gymnasium")

from ddr_escape.envs import EscapeEnv  # noqa: E402
from ddr_escape.envs._shaping import ValueShaping  # noqa: E402


def play(env, actions, seed):
    """Play the actions (cycled) until the end; (return, observations, last info)."""
    obs, info = env.reset(seed=seed)
    total, seen, k = 0.0, [obs], 0
    while True:
        obs, reward, terminated, truncated, info = env.step(actions[k % len(actions)])
        total += reward
        seen.append(obs)
        k += 1
        if terminated or truncated:
            return total, np.array(seen), info


wheels = st.tuples(st.floats(-1, 1), st.floats(-1, 1))


@settings(max_examples=8, deadline=None)
@given(actions=st.lists(wheels, min_size=1, max_size=6), seed=st.integers(0, 10**6),
       scale=st.sampled_from([1.0, 20.0]))
def test_with_gamma_1_the_shaped_return_is_minus_scale_times_the_regret(actions, seed, scale):
    """An evader policy (open-loop wheels, cycled) that escapes: shaped return = -c regret,
    while the plain return is minus the escape time; observations and info are the same."""
    make = lambda: EscapeEnv(control_period=0.1, max_episode_time=8.0)  # noqa: E731
    plain, obs, info = play(make(), actions, seed)
    shaped, obs_s, info_s = play(ValueShaping(make(), gamma=1.0, scale=scale), actions, seed)
    np.testing.assert_array_equal(obs, obs_s)
    assert info.keys() == info_s.keys()
    if math.isnan(info["regret"]):  # truncated: nothing to compare the return with
        assert math.isnan(info_s["regret"])
        return
    assert info_s["regret"] == info["regret"] >= 0.0
    assert plain == pytest.approx(-info["escape_time"], abs=1e-9)
    assert shaped == pytest.approx(-scale * info["regret"], abs=1e-9 * scale)


def test_the_optimal_action_scores_about_zero_a_step_and_a_worse_one_less():
    env = ValueShaping(EscapeEnv(), gamma=1.0, scale=1.0)
    _, info = env.reset(options={"state": (0.4, 0.2)})
    worst = -np.asarray(info["optimal_action"])
    env.reset(options={"state": (0.4, 0.2)})
    bad = env.step(worst)[1]
    env.reset(options={"state": (0.4, 0.2)})
    good = env.step(info["optimal_action"])[1]
    assert -1e-3 < good <= 1e-12  # the loss of the hold, >= 0 by the saddle point
    assert bad < good - 1e-3


def test_pursuer_shaped_return_is_plus_the_regret():
    env = EscapeEnv(role="pursuer", control_period=0.1)
    shaped, _, info = play(ValueShaping(env), [(0.3, -0.5)], seed=3)
    assert info["regret"] <= 0.0
    assert shaped == pytest.approx(info["regret"], abs=1e-9)


def test_discounted_shaping_is_r_plus_gamma_phi_next_minus_phi():
    """One step, by hand: c (r - γ V(s') + V(s)) for the evader (Φ = -V)."""
    env = ValueShaping(EscapeEnv(observation="normalized"), gamma=0.9, scale=20.0)
    _, info = env.reset(seed=5)
    before = info["value"]
    _, shaped, terminated, _, info = env.step(np.array([0.5, 1.0]))
    assert not terminated
    raw = -0.05  # the elapsed time of a step that does not escape, T
    assert shaped == pytest.approx(20.0 * (raw - 0.9 * info["value"] + before), abs=1e-12)


@pytest.mark.parametrize("kwargs, word", [
    ({"gamma": 0.0}, "gamma"), ({"gamma": 1.5}, "gamma"), ({"gamma": math.nan}, "gamma"),
    ({"scale": 0.0}, "scale"), ({"scale": math.inf}, "scale"),
])
def test_bad_parameters_raise_value_error(kwargs, word):
    with pytest.raises(ValueError, match=word):
        ValueShaping(EscapeEnv(), **kwargs)


def test_needs_an_escape_env():
    import gymnasium as gym

    with pytest.raises(ValueError, match="EscapeEnv"):
        ValueShaping(gym.make("CartPole-v1"))
