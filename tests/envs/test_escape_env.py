"""Tests of the single-agent environment (ddr_escape.envs.EscapeEnv) with the real checker."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

gym = pytest.importorskip("gymnasium")

from gymnasium.utils.env_checker import check_env  # noqa: E402

import ddr_escape.envs  # noqa: E402
from ddr_escape import Game  # noqa: E402
from ddr_escape.envs import EscapeEnv  # noqa: E402
from ddr_escape.envs._core import REGIONS, optimal_at  # noqa: E402
from ddr_escape.sim._simulator import simulate  # noqa: E402
from ddr_escape.sim._strategies import FleeEvader  # noqa: E402
from ddr_escape.solution._feedback import feedback  # noqa: E402
from ddr_escape.solution._value import solve  # noqa: E402

GAME = Game.paper()


def run_episode(env, policy, seed=None, options=None):
    """Play one episode; returns (return, last info, steps)."""
    obs, info = env.reset(seed=seed, options=options)
    total, steps = 0.0, 0
    while True:
        obs, reward, terminated, truncated, info = env.step(policy(obs, info))
        total += reward
        steps += 1
        if terminated or truncated:
            return total, info, steps


def optimal(obs, info):
    return info["optimal_action"]


# --------------------------------------------------------------------- API and registration
@pytest.mark.parametrize("role", ["evader", "pursuer"])
@pytest.mark.parametrize("observation", ["reduced", "normalized", "world"])
def test_passes_gymnasiums_checker(role, observation):
    env = EscapeEnv(role=role, observation=observation, render_mode="rgb_array")
    check_env(env)


def test_registered_with_gymnasium():
    env = gym.make(ddr_escape.envs.ENV_ID, role="pursuer", control_period=0.1)
    assert isinstance(env.unwrapped, EscapeEnv)
    assert env.unwrapped.role == "pursuer" and env.unwrapped.play.period == 0.1
    env.reset(seed=0)
    env.step(env.action_space.sample())


def test_the_core_package_does_not_import_the_extra():
    code = ("import sys, json, ddr_escape; "
            "print(json.dumps(sorted(m for m in ('gymnasium', 'pettingzoo') if m in sys.modules)))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, timeout=120)
    assert json.loads(out.stdout.strip().splitlines()[-1]) == []


@pytest.mark.parametrize("kwargs, word", [
    ({"role": "robot"}, "role"), ({"observation": "pixels"}, "observation"),
    ({"control_period": 0.0}, "control_period"), ({"control_period": math.nan}, "control_period"),
    ({"max_episode_time": -1.0}, "max_episode_time"), ({"opponent": "teleport"}, "teleport"),
    ({"opponent": 3}, "opponent"), ({"game": "paper"}, "game"),
    ({"render_mode": "ansi"}, "render_mode"), ({"dispersal": "left"}, "dispersal"),
])
def test_bad_settings_name_the_parameter(kwargs, word):
    with pytest.raises(ValueError, match=word):
        EscapeEnv(**kwargs)


def test_bad_actions_and_starts_are_refused():
    env = EscapeEnv()
    with pytest.raises(RuntimeError, match="reset"):
        env.step(np.zeros(2))
    with pytest.raises(ValueError, match="V > 0"):
        env.reset(options={"state": (0.0, 2.5)})
    with pytest.raises(ValueError, match="state"):
        env.reset(options={"state": (0.0, 1.0, 2.0)})
    with pytest.raises(ValueError, match="region"):
        env.reset(options={"region": "blue"})
    env.reset(seed=0)
    with pytest.raises(ValueError, match="finite"):
        env.step(np.array([np.nan, 0.0]))


@pytest.mark.parametrize("action", [
    np.zeros((2, 1)), np.zeros(3), np.zeros((1, 2)), [[0.0, 0.0]], 0.5, "ab", [0.1, "x"],
    np.array([1 + 1j, 0.0]), np.array([True, False]), [0.1, [0.2]], None,
    np.array([np.inf, 0.0]),
])
def test_an_action_must_be_real_finite_and_of_shape_2(action):
    env = EscapeEnv()
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"shape \(2,\)"):
        env.step(action)
    env.step([1, 0])  # integers are reals; the play goes on
    env.step((0.5, -0.5))


# --------------------------------------------------------------------- the optimum at hand
@given(x=st.floats(-2.2, 2.2), y=st.floats(-2.2, 2.2), lower=st.booleans())
@settings(max_examples=200, deadline=None)
def test_one_solve_gives_the_value_region_and_feedback(x, y, lower):
    dispersal = "lower" if lower else "upper"
    value, code, *controls = optimal_at(GAME, x, y, dispersal)
    sol = solve(GAME, x, y, dispersal=dispersal)
    assert value == pytest.approx(float(sol.value), abs=1e-13)
    ref = [float(c) for c in feedback(GAME, x, y, dispersal=dispersal)]
    assert controls == pytest.approx(ref, abs=1e-12)
    if int(sol.region) != 3:  # the primary side of the transition surface counts as primary
        assert code == int(sol.region)
    assert REGIONS[0] == "escaped"


def test_return_is_minus_the_escape_time_and_regret_is_exact():
    env = EscapeEnv(control_period=0.1)
    for seed in range(8):
        total, info, _ = run_episode(env, optimal, seed=seed)
        assert total == pytest.approx(-info["escape_time"], abs=1e-12)
        assert info["regret"] == info["escape_time"] - info["optimal_time"]
        assert info["value"] == 0.0 and info["region"] == "escaped"


def test_the_escape_time_is_the_simulators():
    """A play in the env is simulate()'s sampled play with the same strategies."""
    flee = FleeEvader(GAME, band=1.0)
    env = EscapeEnv(opponent="chase", observation="world", control_period=0.05)
    for seed in range(5):
        obs, info = env.reset(seed=seed)
        state0 = np.array(env.play.state)

        def policy(obs, info):
            return np.array(flee(0.0, np.array(env.play.state))) / GAME.evader_speed

        total = 0.0
        while True:
            obs, r, te, tr, info = env.step(policy(obs, info))
            total += r
            if te or tr:
                break
        res = simulate(GAME, state0, evader=flee, pursuer="chase", control_period=0.05)
        assert te and abs(info["escape_time"] - res.escape_time) <= 1e-11
        assert np.allclose(obs[:4], res.states[-1][:4], atol=1e-10)


# --------------------------------------------------------------------- the regret tests
@pytest.mark.parametrize("role", ["evader", "pursuer"])
@pytest.mark.slow
def test_optimal_actions_have_vanishing_regret(role):
    """Against the optimal opponent the optimal action held for T loses 0 <= loss <= 5e-3 s at
    T = 0.01 s, and less at T = 0.002 s (the loss of holding it for a period, ~T²): the
    sign is the saddle point's (>= 0 for the evader agent, <= 0 for the pursuer agent). The
    pursuer's optimal play is a straight line in the world (eq. 13), which a hold keeps: its
    loss is 0."""
    worst = {}
    sign = 1.0 if role == "evader" else -1.0
    for period in (0.01, 0.002):
        env = EscapeEnv(role=role, control_period=period)
        env_regrets = [sign * run_episode(env, optimal, seed=s, options={"region": region})[1][
            "regret"] for s, region in ((0, "rotation"), (1, "rotation"), (2, "primary"))]
        assert min(env_regrets) >= -1e-9
        worst[period] = max(env_regrets)
    if role == "pursuer":  # the optimal pursuer runs a straight line: holding it costs nothing
        assert max(worst.values()) <= 1e-9
        return
    assert worst[0.01] <= 5e-3
    assert worst[0.002] < worst[0.01]
    assert worst[0.002] <= 1e-4


@pytest.mark.parametrize("role", ["evader", "pursuer"])
def test_no_policy_beats_the_saddle_point(role):
    """Against the optimal opponent no policy does better than V: evader policies have
    regret >= 0, pursuer policies regret <= 0 (to 1e-9 s, the integrator's tolerance)."""
    period = 0.05
    env = EscapeEnv(role=role, control_period=period, max_episode_time=20.0)
    rng = np.random.default_rng(11)
    found = []
    for seed in range(9):
        kind = seed % 3
        fixed = rng.uniform(-1, 1, 2)

        def policy(obs, info, kind=kind, fixed=fixed):
            best = info["optimal_action"]
            if kind == 0:  # the optimum, perturbed
                return np.clip(best + rng.normal(0.0, 0.4, 2), -1, 1)
            if kind == 1:  # a random action three times in ten
                return rng.uniform(-1, 1, 2) if rng.random() < 0.3 else best
            return fixed if info["time"] < 0.5 else best  # a fixed action first

        _, info, _ = run_episode(env, policy, seed=seed)
        if not math.isnan(info["regret"]):
            found.append(info["regret"])
    assert len(found) >= 6
    if role == "evader":
        assert min(found) >= -1e-9
    else:
        assert max(found) <= 1e-9


def test_same_seed_same_episode():
    env_a, env_b = EscapeEnv(observation="world"), EscapeEnv(observation="world")
    for seed in (0, 1, 12345):
        oa, _ = env_a.reset(seed=seed)
        ob, _ = env_b.reset(seed=seed)
        assert np.array_equal(oa, ob)
        env_a.action_space.seed(seed)
        env_b.action_space.seed(seed)
        for _ in range(30):
            ra = env_a.step(env_a.action_space.sample())
            rb = env_b.step(env_b.action_space.sample())
            assert np.array_equal(ra[0], rb[0]) and ra[1:4] == rb[1:4]
            if ra[2] or ra[3]:
                break
    first, _ = env_a.reset(seed=5)
    assert not np.array_equal(first, env_a.reset(seed=6)[0])


def test_starts_uniform_on_the_disk_and_by_region():
    env = EscapeEnv()
    env.reset(seed=0)
    radii = np.array([np.hypot(*env.reset()[0]) for _ in range(400)]) / GAME.detection_radius
    assert radii.max() < 1.0
    assert abs(np.mean(radii**2) - 0.5) < 0.05  # uniform on the disk: E[r²] = r_d²/2
    for region in ("rotation", "primary"):
        for _ in range(10):
            _, info = env.reset(options={"region": region})
            assert info["region"] == region
    obs, info = env.reset(options={"state": (0.3, 1.1)})
    assert np.allclose(obs, (0.3, 1.1)) and info["optimal_time"] == float(GAME.value(0.3, 1.1))


def test_pursuer_action_moves_the_region_in_the_robots_frame():
    """(0, 1) is straight ahead of the robot at V_d: against a stationary-in-place robot the
    reduced y grows at V_d."""
    def still(t, state):
        return 0.0, 0.0

    env = EscapeEnv(role="pursuer", opponent=still, control_period=0.1)
    env.reset(options={"state": (0.2, 0.1)})
    obs, reward, *_ = env.step(np.array([0.0, 1.0]))
    assert np.allclose(obs, (0.2, 0.1 + 0.06), atol=1e-14) and reward == pytest.approx(0.1)
    obs, *_ = env.step(np.array([3.0, 4.0]))  # clipped to the square, then to norm 1
    step = 0.06 * np.array([1.0, 1.0]) / np.sqrt(2.0)
    assert np.allclose(obs, (0.2 + step[0], 0.16 + step[1]), atol=1e-14)


def test_truncation_at_the_horizon():
    env = EscapeEnv(opponent="chase", max_episode_time=0.12, control_period=0.05)
    env.reset(options={"state": (0.0, 0.5)})
    times = []
    for _ in range(3):
        *_, terminated, truncated, info = env.step(np.zeros(2))
        times.append(info["time"])
    assert truncated and not terminated and times == pytest.approx([0.05, 0.1, 0.12])
    assert math.isnan(info["regret"]) and math.isnan(info["escape_time"])


def test_rendered_frame_uses_the_colour_code():
    env = EscapeEnv(render_mode="rgb_array")
    env.reset(seed=3, options={"region": "rotation"})
    frame = env.render()
    assert frame.shape == (400, 400, 3) and frame.dtype == np.uint8
    pixels = frame.reshape(-1, 3).astype(int)

    def share(rgb):
        return np.mean(np.abs(pixels - np.array(rgb)).sum(axis=1) < 30)

    assert share((0x7F, 0xA7, 0xDC)) > 0.1  # the primary region's blue
    assert share((0xDA, 0xA5, 0x20)) > 0.01  # goldenrod: the rotation region
    env.close()


def test_human_mode_draws_without_returning_a_frame():
    """"human" draws in a pyplot figure (Agg in the tests: no window), one per environment."""
    import matplotlib.pyplot as plt

    env = EscapeEnv(render_mode="human")
    before = len(plt.get_fignums())
    env.reset(seed=1)  # draws the first frame
    assert env.render() is None
    env.step(np.zeros(2))
    assert len(plt.get_fignums()) == before + 1
    env.close()
    assert len(plt.get_fignums()) == before


@pytest.mark.parametrize("observation", ["reduced", "normalized", "world"])
@pytest.mark.parametrize("role", ["evader", "pursuer"])
def test_passes_stable_baselines3s_checker_without_warnings(role, observation):
    """Stable-Baselines3's own check_env, with its extra warnings on and every warning an error
    (the extra rl-baselines, which `make test` installs; Gymnasium's checker above needs only rl).
    """
    import warnings

    sb3_checker = pytest.importorskip("stable_baselines3.common.env_checker")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sb3_checker.check_env(EscapeEnv(role=role, observation=observation), warn=True)


def test_plays_a_float64_action_at_full_precision():
    """The action space is float32 (SB3's dtype), but an action is not rounded to it: the
    optimal action, float64, and its float32 rounding give different steps."""
    env = EscapeEnv()
    _, info = env.reset(options={"state": (0.3, -0.7)})
    action = np.array([1.0, 1.0 / 3.0])
    assert np.float32(action[1]) != action[1]
    assert env.action_space.dtype == np.float32 and env.action_space.contains(
        action.astype(np.float32))
    exact = env.step(action)[0]
    env.reset(options={"state": (0.3, -0.7)})
    rounded = env.step(action.astype(np.float32))[0]
    assert not np.array_equal(exact, rounded)
    np.testing.assert_allclose(exact, rounded, atol=1e-6)
