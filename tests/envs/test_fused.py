"""The vector environment's fused step (ddr_escape.envs._fused) against the unfused one.

The fused step (one compiled pass: the action's clip, the certified one-period reply in
stages, the clock, the flags, the observation and the info) must give the bits of the
step it replaced: ``period_reply.reply_many`` (the per-row reply) with the bookkeeping in
numpy; its per-step ``info["value"]`` must be the game's value at the new state, and its
compiled and CPython runs must agree bit for bit.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("gymnasium")

from ddr_escape import Game  # noqa: E402
from ddr_escape.envs import EscapeVectorEnv  # noqa: E402
from ddr_escape.envs import _fused as fused  # noqa: E402
from ddr_escape.envs import _period_reply as pr  # noqa: E402
from ddr_escape.envs._core import world_of_reduced  # noqa: E402
from ddr_escape.model._frames import reduced_rows  # noqa: E402
from ddr_escape.model._policy import EPS  # noqa: E402
from ddr_escape.solution import _compiled as compiled  # noqa: E402
from ddr_escape.solution._guess import guess_table  # noqa: E402

GAMES = {"paper": Game.paper(), "rho_v=0.95": Game.from_ratios(rho_v=0.95, rho_l=2.0),
         "rho_l=10": Game.from_ratios(rho_v=0.6, rho_l=10.0)}
_CODE = np.array([0, 1, 2, 3, 4, 0])


def plays(game, rng, n, period=0.05):
    """N plays: uniform on the disk, a quarter next to the circle's usable part (escapes),
    a few at the centre and on the x-axis; clocks, done rows and raw actions beyond [-1, 1]."""
    rd = game.detection_radius
    r = rd * np.sqrt(rng.random(n))
    r[: n // 4] = rd - (game.evader_speed - game.pursuer_speed) * period * rng.random(n // 4)
    beta, th = 2 * np.pi * rng.random(n), 2 * np.pi * rng.random(n)
    usable = 0.8 * math.acos(game.pursuer_speed / game.evader_speed)  # |y| > ρ_v r_d
    beta[: n // 4] = rng.uniform(-usable, usable, n // 4) + np.pi * (rng.random(n // 4) < 0.5)
    x, y = r * np.sin(beta), r * np.cos(beta)
    x[-3:], y[-3:] = (0.0, 0.5 * rd, -0.3 * rd), (0.0, 0.0, 0.0)
    states = np.array([world_of_reduced(x[i], y[i], th[i]) for i in range(n)])
    play = pr.play_at(game, states)
    times = np.where(rng.random(n) < 0.2, 9.98 * rng.random(n), 0.0)
    optimal = play[2] + times  # V(s_0): the play so far as optimal
    done = rng.random(n) < 0.1
    actions = rng.uniform(-1.3, 1.3, (n, 2))
    actions[::5] = play[4:6, ::5].T / game.evader_speed  # the optimal wheels
    actions[: n // 8] = play[4:6, : n // 8].T / game.evader_speed  # out at once, next to it
    return states, play, times, optimal, done, actions


def unfused(game, states, play, times, optimal, done, actions, period, horizon):
    """The step as the vector environment took it before the fusion: reply_many, numpy."""
    live = ~done
    duration = np.where(live, np.minimum(period, horizon - times), 0.0)
    wheels = game.evader_speed * np.clip(actions, -1.0, 1.0)
    new, elapsed, escaped, out, status = pr.reply_many(
        game, states, wheels, duration, play[6:], play[2], times, optimal)
    clock = times + elapsed
    terminated = live & escaped
    truncated = live & ~escaped & (clock >= horizon * (1.0 - 4 * EPS))
    return {"states": new, "times": clock, "reward": -elapsed, "terminated": terminated,
            "truncated": truncated, "xy": out[:2].T, "value": out[3],
            "region": _CODE[out[4].astype(np.intp)], "action": out[5:7].T / game.evader_speed,
            "held": out[7:], "status": status}


@pytest.mark.parametrize("name", list(GAMES))
@pytest.mark.parametrize("period", [0.1, 0.05, 0.01])
def test_the_fused_step_is_the_unfused_steps_bits(name, period):
    game = GAMES[name]
    rng = np.random.default_rng(7)
    n, horizon = 400, 10.0
    states, play, times, optimal, done, actions = plays(game, rng, n, period)
    params = fused.parameters(game, period, horizon, "upper", fused.NORMALIZED)
    out = fused.Outputs(n)
    bad, fallbacks, ended = fused.step(actions, states, times, done, play[6:], play[2],
                                       optimal, params, guess_table(game), out)
    if fallbacks:
        fused.finish_fallback(game, "upper", actions, states, times, params, out)
    ref = unfused(game, states, play, times, optimal, done, actions, period, horizon)
    live = ~done
    assert bad == 0 and fallbacks == int((ref["status"] == pr.FALLBACK).sum())
    assert ended == int(((ref["terminated"] | ref["truncated"])
                         & (ref["status"] != pr.FALLBACK)).sum())
    assert ref["terminated"].sum() >= n // 40  # escapes inside the period were exercised
    for key, want in ref.items():
        got = getattr(out, key)
        rows = live if key in ("xy", "value", "region", "action") else slice(None)
        if key == "held":
            assert np.array_equal(got[:, live], want[:, live]), key
        else:
            assert np.array_equal(got[rows], want[rows]), key
    assert np.array_equal(out.obs[live], out.xy[live] / game.detection_radius)
    assert np.array_equal(out.states[done], states[done])


@pytest.mark.skipif(not compiled.available(), reason="the compiled twin needs numba")
def test_compiled_and_cpython_fused_steps_agree_bit_for_bit():
    game = GAMES["paper"]
    rng = np.random.default_rng(8)
    n = 48
    states, play, times, optimal, done, actions = plays(game, rng, n)
    params = fused.parameters(game, 0.05, 10.0, "lower", fused.REDUCED)
    runs = []
    for choice in ("compiled", "numpy"):
        out = fused.Outputs(n)
        with compiled.use(choice):
            counts = fused.step(actions, states, times, done, play[6:],
                                play[2], optimal, params, guess_table(game), out)
        runs.append((counts, out))
    assert runs[0][0] == runs[1][0]
    for key in fused.Outputs.__slots__:
        if key != "work":
            a, b = getattr(runs[0][1], key), getattr(runs[1][1], key)
            assert np.array_equal(a, b, equal_nan=True), key


@pytest.mark.parametrize("name", ["paper", "rho_l=10"])
def test_the_info_of_every_step_is_the_games_value_at_the_new_state(name):
    """info["value"] and info["region"] of the fused step, at every step and every play, are
    Game.value and Game.region at the observed (reduced) state; the optimal action is the
    game's evader control there."""
    game = GAMES[name]
    vec = EscapeVectorEnv(64, game, control_period=0.05, max_episode_time=3.0)
    assert vec._fused
    obs, info = vec.reset(seed=4)
    rng = np.random.default_rng(9)
    checked = 0
    for k in range(40):
        actions = info["optimal_action"] if k % 2 else rng.uniform(-1, 1, (64, 2))
        obs, _, terminated, _, info = vec.step(actions)
        x, y = reduced_rows(vec.states)
        # the observation is the reduced state in the reply's end frame, whose (sin, cos) come
        # from the sum rule (_period_kernel.arc_frame: within 2 ulps of libm's sin and cos of
        # the stored heading), so it is reduced_rows's to a few ulps of r_d, not bit for bit
        assert np.max(np.abs(obs - np.column_stack([x, y]))) <= 8 * EPS * game.detection_radius
        live = ~terminated
        value = game.value(x, y)
        assert np.max(np.abs(info["value"][live] - value[live])) <= 1e-12 * value.max()
        assert np.all(info["value"][terminated] == 0.0)
        names = np.array(["escaped", "primary", "rotation", "transition", "dispersal"])
        regions = names[np.asarray(game.region(x, y), dtype=int)]
        inside = live & (np.abs(y) > 1e-9) & (value > 1e-9)  # off the surfaces' measure zero
        assert np.mean(info["region"][inside] == regions[inside]) >= 0.99
        u1, u2 = game.evader_control(x, y)
        assert np.max(np.abs(info["optimal_action"][inside, 0] * game.evader_speed
                             - np.asarray(u1)[inside])) <= 1e-9
        assert np.max(np.abs(info["optimal_action"][inside, 1] * game.evader_speed
                             - np.asarray(u2)[inside])) <= 1e-9
        checked += int(live.sum())
    assert checked > 1000


def test_a_non_finite_action_raises_and_changes_nothing():
    vec = EscapeVectorEnv(5)
    vec.reset(seed=1)
    states, times = vec.states.copy(), vec.times.copy()
    bad = np.zeros((5, 2), dtype=np.float32)
    bad[3, 1] = math.inf
    with pytest.raises(ValueError, match="finite"):
        vec.step(bad)
    assert np.array_equal(vec.states, states) and np.array_equal(vec.times, times)
    vec.step(np.asfortranarray(np.zeros((5, 2))))  # a layout of its own: copied, then stepped
    assert np.all(vec.times > 0)
