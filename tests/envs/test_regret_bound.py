"""The saddle point of the environments: no policy beats the built-in optimal opponent.

Against the optimal pursuer every evader policy escapes no sooner than V(s_0); against the
optimal evader every pursuer policy sees the escape no later than V(s_0) (docs/environments.md,
"Why the regret is never negative"). The learners here try to exploit the control period:
constant wheels, bang-bang wheels, random actions, the flee and straight strategies, the optimal
feedback sampled and held (the sharpest: its regret is the loss of the hold only), bang-bang and
chasing pursuers, and a cross-entropy search over open-loop wheel sequences that minimises the
escape time. They are played N at a time by the environments' own replies (the optimal
pursuer's certified one-period reply, ``period_reply.reply_many``, and the optimal evader's
continuous reply, ``reply.reply_many``), and ``EscapeEnv`` is checked on a few. The 0.2
opponent that held its sampled feedback ("held-optimal") is beaten, as the issue measured: the
bound is the reply's, not the policies'.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

pytest.importorskip("gymnasium")

import gymnasium as gym  # noqa: E402

import ddr_escape.envs  # noqa: E402
from ddr_escape import Game  # noqa: E402
from ddr_escape.envs import _period_reply as period_reply  # noqa: E402
from ddr_escape.envs._core import world_of_reduced  # noqa: E402
from ddr_escape.envs._reply import reply_many  # noqa: E402
from ddr_escape.sim._strategies import (  # noqa: E402
    ChasePursuer,
    FleeEvader,
    OptimalEvader,
    OptimalPursuer,
    StraightEvader,
)
from ddr_escape.solution._value import solve  # noqa: E402

TOL = 1e-9  # s: the bound holds to this (the reply's integrators are good to ~1e-11 s)
PERIODS = (0.1, 0.05, 0.01, 0.001)
GAMES = {
    "paper": Game.paper(),
    "rho_v=0.95": Game.from_ratios(rho_v=0.95, rho_l=2.0),
    "rho_l=10": Game.from_ratios(rho_v=0.6, rho_l=10.0),
}


def starts(game, rng, n, v_max):
    """n realistic starts with 0 < V <= v_max (s), headings uniform; and their values."""
    rd = game.detection_radius
    xs, ys, vs = [], [], []
    while sum(len(v) for v in vs) < n:  # candidates in batches, kept where V fits
        r = rd * np.sqrt(rng.random(4096))
        b = 2 * np.pi * rng.random(4096)
        x, y = r * np.sin(b), r * np.cos(b)
        v = solve(game, x, y).value
        keep = (v > 0) & (v <= v_max)
        xs.append(x[keep])
        ys.append(y[keep])
        vs.append(v[keep])
    x, y, v = (np.concatenate(a)[:n] for a in (xs, ys, vs))
    th = 2 * np.pi * rng.random(n)
    return np.array([world_of_reduced(x[i], y[i], th[i]) for i in range(n)]), v


def play_rows(game, s0, policy, role, period, max_steps):
    """Play N rows with ``policy(k, states) -> held (N, 2)`` against the optimal opponent.

    Returns the escape times (s, NaN for a row that did not escape in ``max_steps``)."""
    n = s0.shape[0]
    s = s0.copy()
    t = np.zeros(n)
    esc = np.full(n, np.nan)
    live = np.ones(n, dtype=bool)
    play = period_reply.play_at(game, s0)  # the evader's reply needs V and the held direction
    value, v0, held_dir = play[2].copy(), play[2].copy(), play[6:].copy()
    for k in range(max_steps):
        rows = np.nonzero(live)[0]
        if rows.size == 0:
            break
        held = np.asarray(policy(k, s), dtype=float)[rows]
        if role == "evader":
            held = np.clip(held, -game.evader_speed, game.evader_speed)
        else:
            held[:, 0] = np.clip(held[:, 0], 0.0, game.pursuer_speed)
        if role == "evader":
            new, elapsed, hit, out, _ = period_reply.reply_many(
                game, s[rows], held, np.full(rows.size, period), held_dir[:, rows],
                value[rows], t[rows], v0[rows])
            value[rows], held_dir[:, rows] = out[3], out[7:]
        else:
            new, elapsed, hit = reply_many(game, s[rows], held, role,
                                           np.full(rows.size, period))
        s[rows] = new
        t[rows] += elapsed
        esc[rows[hit]] = t[rows[hit]]
        live[rows[hit]] = False
    return esc


def evader_policies(game, rng, n):
    """Row-wise evader learners: (name per row, policy(k, states) -> wheels (N, 2) m/s)."""
    vr = game.evader_speed
    kinds = np.arange(n) % 7
    const = rng.uniform(-vr, vr, (n, 2))
    first = np.nonzero(kinds == 0)[0][:3]  # full forward, full backward, turn in place
    const[first] = np.array([[vr, vr], [-vr, -vr], [vr, -vr]])[: first.size]
    flee, straight, opt = FleeEvader(game), StraightEvader(game), OptimalEvader(game)
    noise = rng.normal(0.0, 0.3, (4096, n, 2))

    def policy(k, states):
        out = np.empty((states.shape[0], 2))
        out[kinds == 0] = const[kinds == 0]  # constant wheels
        out[kinds == 1] = rng.uniform(-vr, vr, ((kinds == 1).sum(), 2))  # random
        out[kinds == 2] = flee.many(0.0, states[kinds == 2])
        out[kinds == 3] = straight.many(0.0, states[kinds == 3])
        best = opt.many(0.0, states)
        out[kinds == 4] = best[kinds == 4]  # the optimal feedback, sampled and held
        out[kinds == 5] = best[kinds == 5] + vr * noise[k % 4096][kinds == 5]
        # bang-bang, switching every period: turns in place, or a zigzag at full speed
        flip = (-1) ** k
        spin = (kinds == 6) & (np.arange(n) // 7 % 2 == 0)
        zig = (kinds == 6) & ~spin
        out[spin] = vr * np.array([flip, -flip])
        out[zig] = vr * (np.array([1.0, 0.2]) if flip > 0 else np.array([0.2, 1.0]))
        return out

    return policy


def pursuer_policies(game, rng, n):
    """Row-wise pursuer learners: policy(k, states) -> (speed m/s, world heading rad) (N, 2)."""
    vd = game.pursuer_speed
    kinds = np.arange(n) % 6
    heading = rng.uniform(0, 2 * math.pi, n)
    chase, opt = ChasePursuer(game), OptimalPursuer(game)

    def policy(k, states):
        out = np.empty((states.shape[0], 2))
        out[:, 0] = vd
        out[:, 1] = heading
        bang = kinds == 1  # bang-bang: the heading flips every period
        out[bang, 1] = heading[bang] + math.pi * (k % 2)
        rand = kinds == 2
        out[rand] = np.column_stack([rng.uniform(0, vd, rand.sum()),
                                     rng.uniform(0, 2 * math.pi, rand.sum())])
        out[kinds == 3] = chase.many(0.0, states[kinds == 3])
        best = opt.many(0.0, states)
        out[kinds == 4] = best[kinds == 4]  # the optimal feedback, sampled and held
        # bang-bang about the optimum: +-0.5 rad, switching every period
        wob = kinds == 5
        out[wob, 1] = best[wob, 1] + 0.5 * (-1) ** k
        return out

    return policy


def check(game, role, period, seed, n=24, max_steps=60):
    rng = np.random.default_rng(seed)
    s0, v0 = starts(game, rng, n, v_max=0.8 * max_steps * period)
    make = evader_policies if role == "evader" else pursuer_policies
    esc = play_rows(game, s0, make(game, rng, n), role, period, max_steps)
    regret = esc - v0
    if role == "evader":
        assert np.nanmin(regret) >= -TOL, (period, np.nanmin(regret))
    else:  # every row escapes within V (the optimal evader guarantees it)
        assert not np.isnan(esc).any()
        assert np.max(regret) <= TOL, (period, np.max(regret))
    return regret


# ----------------------------------------------------------------------------- the paper's game
@pytest.mark.parametrize("role", ["evader", "pursuer"])
@pytest.mark.parametrize("period", PERIODS)
@given(seed=st.integers(0, 2**32 - 1))
@settings(max_examples=2, deadline=None, derandomize=True)
def test_no_policy_beats_the_optimal_opponent(role, period, seed):
    regret = check(GAMES["paper"], role, period, seed, n=21,
                   max_steps=40 if period < 0.01 else 20)
    # the sampled optimal feedback comes closest: within the loss of its hold of the bound
    held_optimal = regret[4::7] if role == "evader" else regret[4::6]
    assert np.all(np.abs(held_optimal[~np.isnan(held_optimal)]) <= 0.05)


@pytest.mark.slow
@pytest.mark.parametrize("name", ["rho_v=0.95", "rho_l=10"])
@pytest.mark.parametrize("role", ["evader", "pursuer"])
@pytest.mark.parametrize("period", PERIODS)
def test_no_policy_beats_the_optimal_opponent_in_other_games(name, role, period):
    check(GAMES[name], role, period, seed=7, n=12, max_steps=30)


# ----------------------------------------------------------------------------- adversarial search
def cem_escape(game, s0, period, steps, iterations, population, rng):
    """Cross-entropy search over open-loop wheel sequences (one per period, then the held
    optimal feedback) from one start; returns the best escape time found (s)."""
    vr = game.evader_speed
    mean = np.zeros((steps, 2))
    std = np.full((steps, 2), 0.8 * vr)
    opt = OptimalEvader(game)
    best = math.inf
    for _ in range(iterations):
        seqs = np.clip(mean + std * rng.standard_normal((population, steps, 2)), -vr, vr)

        def policy(k, states, seqs=seqs):
            return seqs[:, k] if k < steps else opt.many(0.0, states)

        esc = play_rows(game, np.repeat(s0[None], population, axis=0), policy, "evader",
                        period, max_steps=4 * steps)
        score = np.where(np.isnan(esc), np.inf, esc)
        best = min(best, float(score.min()))
        elite = seqs[np.argsort(score)[: population // 4]]
        mean, std = elite.mean(axis=0), elite.std(axis=0) + 0.02 * vr
    return best


@pytest.mark.parametrize("period", [0.1, pytest.param(0.05, marks=pytest.mark.slow)])
def test_a_cross_entropy_search_does_not_escape_before_the_value(period):
    """The search that beats the held opponent does not beat the continuous reply."""
    game = GAMES["paper"]
    s0 = np.array(world_of_reduced(0.0, 0.0, math.pi / 2))  # the issue's start, V = 5 s
    v0 = float(solve(game, np.array([0.0]), np.array([0.0])).value[0])
    steps = int(round(1.2 / period))  # the first 1.2 s open loop
    best = cem_escape(game, s0, period, steps, iterations=3 if period < 0.1 else 2,
                      population=16 if period < 0.1 else 12, rng=np.random.default_rng(3))
    assert best - v0 >= -TOL


@pytest.mark.slow
@pytest.mark.parametrize("name", list(GAMES))
def test_a_cross_entropy_search_in_every_game(name):
    game = GAMES[name]
    rng = np.random.default_rng(5)
    s0, v0 = starts(game, rng, 1, v_max=3.0)
    best = cem_escape(game, s0[0], 0.1, 12, iterations=4, population=24, rng=rng)
    assert best - v0[0] >= -TOL


# ----------------------------------------------------------------------------- the environments
@pytest.mark.parametrize("period", [0.05, pytest.param(0.01, marks=pytest.mark.slow)])
def test_the_issues_play_has_no_negative_regret(period):
    """Issue 22's reproduction: forward at full speed from the centre; -0.15 s at T = 0.05 s
    against the held opponent, >= 0 against the continuous reply."""
    regrets = {}
    for opponent in ("optimal", "held-optimal"):
        env = gym.make(ddr_escape.envs.ENV_ID, control_period=period, opponent=opponent)
        env.reset(options={"state": (0.0, 0.0)})
        while True:
            _, _, te, tr, info = env.step(np.array([1.0, 1.0]))
            if te or tr:
                break
        regrets[opponent] = info["regret"]
    assert regrets["optimal"] >= -TOL
    assert regrets["held-optimal"] <= -0.5 * (0.15 if period == 0.05 else 0.03)


@pytest.mark.parametrize("role", ["evader", "pursuer"])
def test_escape_env_with_exploiting_policies(role):
    """EscapeEnv (the engine's reply): constant and bang-bang actions at T = 0.1 s."""
    rng = np.random.default_rng(8)
    env = ddr_escape.envs.EscapeEnv(role=role, control_period=0.1, max_episode_time=6.0)
    for seed in range(4):
        fixed = rng.uniform(-1, 1, 2)
        env.reset(seed=seed)
        k = 0
        while True:
            action = fixed if seed % 2 == 0 else fixed * (-1) ** k  # constant, bang-bang
            _, _, te, tr, info = env.step(action)
            k += 1
            if te or tr:
                break
        if role == "evader":
            assert math.isnan(info["regret"]) or info["regret"] >= -TOL
        else:
            assert te and info["regret"] <= TOL
