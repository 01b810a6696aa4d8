"""The optimal pursuer's certified one-period reply (ddr_escape.envs._period_reply).

Checked against independent methods: its play at a state against the value kernel's
``play_one``; its exit instant against ``sim._arcs.escape_many``; its end state against a
dense search of the disk of reachable end states (the one-period best reply) and against the
continuous-time reply (``envs._reply.reply_many``, theorem 1), which it must match or beat; and
the certificate V(z_1) + elapsed >= V(z_0) - 1e-12 on every kept period. The compiled and the
CPython runs of the kernel agree bit for bit.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("gymnasium")

from ddr_escape import Game  # noqa: E402
from ddr_escape.envs import _period_kernel as pk  # noqa: E402
from ddr_escape.envs import _period_reply as pr  # noqa: E402
from ddr_escape.envs._core import world_of_reduced  # noqa: E402
from ddr_escape.envs._reply import reply_many as continuous  # noqa: E402
from ddr_escape.model._policy import EPS, REPLY_CERTIFICATE_TOL  # noqa: E402
from ddr_escape.sim._arcs import escape_many  # noqa: E402
from ddr_escape.solution import _compiled as compiled  # noqa: E402
from ddr_escape.solution import _kernel as kernel  # noqa: E402
from ddr_escape.solution._guess import game_constants, guess_table  # noqa: E402
from ddr_escape.solution._value import solve  # noqa: E402

GAMES = {
    "paper": Game.paper(),
    "rho_v=0.95": Game.from_ratios(rho_v=0.95, rho_l=2.0),
    "rho_l=10": Game.from_ratios(rho_v=0.6, rho_l=10.0),
}


def random_states(game, rng, n, shrink=1.0):
    rd = game.detection_radius
    r = shrink * rd * np.sqrt(rng.random(n))
    b, th = 2 * np.pi * rng.random(n), 2 * np.pi * rng.random(n)
    return np.array([world_of_reduced(r[i] * math.sin(b[i]), r[i] * math.cos(b[i]), th[i])
                     for i in range(n)])


def wheels_for(game, rng, states):
    """Random wheels, translations, turns in place, and the optimal wheels held."""
    n, vr = states.shape[0], game.evader_speed
    w = rng.uniform(-vr, vr, (n, 2))
    k = np.arange(n) % 4
    w[k == 1] = np.sign(w[k == 1, :1]) * vr  # full speed straight
    w[k == 2] = np.column_stack([vr * np.ones((k == 2).sum()), -vr * np.ones((k == 2).sum())])
    w[k == 3] = pr.play_at(game, states[k == 3])[4:6].T  # the optimal wheels, held
    return w


@pytest.mark.parametrize("name", list(GAMES))
@pytest.mark.parametrize("upper", [True, False])
def test_evaluate_is_the_value_kernels_play(name, upper):
    game = GAMES[name]
    rng = np.random.default_rng(1)
    rd = game.detection_radius
    r, b = rd * np.sqrt(rng.random(400)), 2 * np.pi * rng.random(400)
    x, y = r * np.sin(b), r * np.cos(b)
    # the surfaces, the circle, outside, the centre, non-finite
    x = np.concatenate([x, [0.0, 0.3, -0.7, rd, 0.0, 1.5 * rd, 0.0, np.nan]])
    y = np.concatenate([y, [0.0, 0.0, 0.0, 0.0, rd, 0.0, -0.5, 0.0]])
    _, rho, s_c, s_d = game_constants(game)
    table = guess_table(game)
    args = (game.evader_speed, game.pursuer_speed, game.half_axle, rd, rho, s_c, s_d, upper)
    for xi, yi in zip(x, y, strict=True):
        mine = pk.evaluate(xi, yi, *args, table)
        ref = kernel.play_one(xi, yi, *args, table)
        if math.isnan(xi):
            assert math.isnan(mine[0]) and mine[1] == -1
            continue
        if xi == 0.0 and yi == 0.0:  # the centre: the closed form, as the solve gives it
            assert mine[0] == rd / (game.evader_speed - game.pursuer_speed)
            assert abs(mine[0] - ref[0]) <= 1e-14 * mine[0]
            ref = (mine[0], *ref[1:])
        assert mine[1] == ref[1]  # the region
        if mine[1] == 1 or mine[0] == 0.0:  # the value: the same bits by the closed form
            assert mine[0] == ref[0]
        else:  # the rotation solve without libm (_period_rotation): within a few ulps
            assert abs(mine[0] - ref[0]) <= 16 * EPS * ref[0]
        assert (mine[2], mine[3]) == (ref[2], ref[3])  # the optimal wheels
        assert abs(mine[4] - math.sin(ref[5])) <= 1e-14  # the pursuer's heading
        assert abs(mine[5] - math.cos(ref[5])) <= 1e-14
        guess = pk.direction_guess(xi, yi, *args[2:], table)
        assert math.hypot(guess[0] - mine[4], guess[1] - mine[5]) <= 0.05  # a good start


@pytest.mark.parametrize("name", list(GAMES))
def test_exit_time_is_the_engines_escape(name):
    game = GAMES[name]
    rng = np.random.default_rng(2)
    n, rd = 300, game.detection_radius
    states = random_states(game, rng, n)
    # put the region's centre next to the circle, so that many rows leave in the period
    dx, dy = states[:, 0] - states[:, 2], states[:, 1] - states[:, 3]
    scale = rd * (1 - 0.05 * rng.random(n)) / np.hypot(dx, dy)
    states[:, 0], states[:, 1] = states[:, 2] + dx * scale, states[:, 3] + dy * scale
    wheels = wheels_for(game, rng, states)
    psi = 2 * np.pi * rng.random(n)
    dur = np.where(np.arange(n) % 2 == 0, 0.1, 0.5)
    controls = np.column_stack([wheels, np.full(n, game.pursuer_speed), psi])
    ref = escape_many(game, states, controls, dur)
    hits = 0
    for i in range(n):
        t = pk.exit_time(*states[i], *wheels[i], math.cos(psi[i]), math.sin(psi[i]),
                         game.pursuer_speed, game.half_axle, rd, dur[i])
        if math.isnan(ref[i]):
            assert t == -1.0
        else:
            hits += 1
            assert abs(t - ref[i]) <= 1e-12 * (1 + ref[i])
    assert hits > n // 8



def test_sincos_is_within_an_ulp_of_libm():
    """The plain-arithmetic sine and cosine of the arc's mid-heading (no libm call)."""
    rng = np.random.default_rng(11)
    xs = np.concatenate([rng.uniform(-10.0, 10.0, 40_000),
                         rng.uniform(-pk.SINCOS_LIMIT, pk.SINCOS_LIMIT, 20_000),
                         np.arange(-400, 400) * (math.pi / 2)
                         * (1 + rng.uniform(-1e-15, 1e-15, 800)),
                         rng.uniform(-1e-8, 1e-8, 1000), [0.0, -0.0, pk.SINCOS_LIMIT]])
    worst = 0.0
    for x in xs.tolist():
        s, c = pk.sincos(x)
        for got, want in ((s, math.sin(x)), (c, math.cos(x))):
            worst = max(worst, abs(got - want) / math.ulp(want) if want else abs(got))
    assert worst <= 1.0
    assert pk.sincos(3 * pk.SINCOS_LIMIT) == (math.sin(3 * pk.SINCOS_LIMIT),
                                              math.cos(3 * pk.SINCOS_LIMIT))


def test_the_branch_free_arc_is_the_arcs_bits():
    """arc_poly (the fused step's batched pass) is arc_frame's bits where it says it holds, and
    flags the long turns; arc_frame's end is within a few ulps of sim's arc_at."""
    rng = np.random.default_rng(12)
    game = GAMES["paper"]
    b, vr = game.half_axle, game.evader_speed
    flagged = 0
    for _ in range(3000):
        xe, ye = rng.uniform(-2.0, 2.0, 2)
        th = rng.uniform(-50.0, 50.0)
        u1, u2 = vr * rng.uniform(-1.0, 1.0, 2)
        t = rng.choice([0.01, 0.05, 0.1, 1.0])
        *poly, exact = pk.arc_poly(xe, ye, th, u1, u2, b, t)
        frame = pk.arc_frame(xe, ye, th, u1, u2, b, t)
        if exact:
            assert tuple(poly) == frame
        else:
            flagged += 1
        ref = pk.arc_at(0.0, 0.0, xe, ye, th, u1, u2, 0.0, 0.0, 0.0, b, t)
        assert abs(frame[0] - ref[2]) <= 4 * EPS * (abs(xe) + vr * t)
        assert abs(frame[1] - ref[3]) <= 4 * EPS * (abs(ye) + vr * t)
        assert frame[2] == ref[4]
        assert abs(frame[3] - math.sin(ref[4])) <= 4 * EPS
        assert abs(frame[4] - math.cos(ref[4])) <= 4 * EPS
    assert 0 < flagged < 3000

def one_period(game, states, wheels, period):
    play = pr.play_at(game, states)
    n = states.shape[0]
    new, elapsed, escaped, out, status = pr.reply_many(
        game, states, wheels, np.full(n, period), play[6:], play[2], np.zeros(n), play[2])
    return play[2], new, elapsed, escaped, out, status


@pytest.mark.parametrize("name", list(GAMES))
@pytest.mark.parametrize("period", [0.1, 0.05, 0.01, 0.001])
def test_one_period_is_certified_and_at_least_the_continuous_reply(name, period):
    """V(z_1) + elapsed >= V(z_0) - 1e-12 (the certificate, or the continuous reply where it
    falls back); and the end value is at least the continuous reply's (the one-period best
    reply against held wheels cannot do worse than a feedback that holds nothing back)."""
    game = GAMES[name]
    rng = np.random.default_rng(3)
    states = random_states(game, rng, 96)
    wheels = wheels_for(game, rng, states)
    v0, new, elapsed, escaped, out, status = one_period(game, states, wheels, period)
    v1 = np.where(escaped, 0.0, out[3])
    assert np.min(v1 + elapsed - v0) >= -REPLY_CERTIFICATE_TOL - 1e-15 * v0.max()
    # the reported play is the solve's at the new states
    with compiled.use("numpy"):  # (play_at by the vectorised solve)
        check = pr.play_at(game, new)
    live = ~escaped
    assert np.max(np.abs(check[2][live] - out[3][live])) <= 1e-13
    # the region codes are the solve's but on the x-axis (the dispersal surface, y = 0,
    # region code 4), where the reply's end frame (its sin and cos by the sum rule,
    # _period_kernel.arc_frame, within 2 ulps of libm's) and the state's may put y on 0 or
    # next to it: there both are at rounding level
    axis = 8 * EPS * game.detection_radius
    off = live & (np.abs(out[1]) > axis)
    assert np.array_equal(check[3][off], out[4][off])
    assert np.all(np.abs(check[1][live & ~off]) <= axis)
    assert np.max(np.abs(check[0] - out[0])) <= 1e-14
    # against the continuous-time reply
    cnew, _, chit = continuous(game, states, wheels, "evader", np.full(states.shape[0],
                                                                     period))
    both = live & ~chit
    vc = solve(game, *pr.play_at(game, cnew)[:2]).value
    assert np.min(out[3][both] - vc[both]) >= -1e-9
    assert (status == pr.FALLBACK).mean() <= 0.1


@pytest.mark.parametrize("name", ["paper", "rho_v=0.95"])
def test_the_reply_is_the_best_constant_velocity_found_by_a_dense_search(name):
    """The one-period best reply: no end state on a dense ring of the disk of reachable end
    states (radius V_d T around the zero-displacement end state) has a larger V by more than
    1e-7 V (one fixed-point step from the held direction: its gap shrinks by the map's
    contraction, about 1e-3 per step, and is largest at rho_v = 0.95, about 5e-8 V)."""
    game = GAMES[name]
    rng = np.random.default_rng(4)
    period = 0.05
    states = random_states(game, rng, 40, shrink=0.95)
    wheels = wheels_for(game, rng, states)
    _, new, _, escaped, out, status = one_period(game, states, wheels, period)
    step = game.pursuer_speed * period
    angles = np.linspace(0.0, 2 * np.pi, 2001)
    for i in np.nonzero(~escaped & (status == pr.ACCEPTED))[0]:
        e = pk.arc_at(*states[i], *wheels[i], 0.0, 0.0, 0.0, game.half_axle, period)
        sn, cs = math.sin(e[4]), math.cos(e[4])
        x0 = (states[i, 0] - e[2]) * sn - (states[i, 1] - e[3]) * cs
        y0 = (states[i, 0] - e[2]) * cs + (states[i, 1] - e[3]) * sn
        ring = solve(game, x0 + step * np.sin(angles), y0 + step * np.cos(angles)).value
        assert out[3, i] >= ring.max() * (1.0 - 1e-7)


@pytest.mark.skipif(not compiled.available(), reason="the compiled twin needs numba")
def test_play_at_by_the_kernel_is_the_solves():
    game = GAMES["rho_l=10"]
    rng = np.random.default_rng(6)
    states = random_states(game, rng, 200)
    states[0] = world_of_reduced(0.0, 0.0, 0.4)  # the centre: the closed form
    with compiled.use("compiled"):
        mine = pr.play_at(game, states)
    with compiled.use("numpy"):
        ref = pr.play_at(game, states)
    assert np.max(np.abs(mine[2] - ref[2])) <= 1e-13 * ref[2].max()
    assert mine[2, 0] == ref[2, 0] == game.detection_radius / (
        game.evader_speed - game.pursuer_speed)
    assert np.array_equal(mine[3], ref[3]) and np.array_equal(mine[4:6], ref[4:6])
    assert np.max(np.abs(mine[6:] - ref[6:])) <= 1e-13
    assert np.max(np.abs(mine[:2] - ref[:2])) <= 1e-15 * game.detection_radius


@pytest.mark.skipif(not compiled.available(), reason="the compiled twin needs numba")
def test_compiled_and_cpython_kernels_agree_bit_for_bit():
    game = GAMES["paper"]
    rng = np.random.default_rng(5)
    states = random_states(game, rng, 64)
    wheels = wheels_for(game, rng, states)
    play = pr.play_at(game, states)
    n = states.shape[0]
    runs = []
    for choice in ("compiled", "numpy"):
        with compiled.use(choice):
            runs.append(pr.reply_many(game, states, wheels, np.full(n, 0.05), play[6:],
                                      play[2], np.zeros(n), play[2]))
    assert (runs[0][4] == pr.ACCEPTED).sum() > n // 2
    for a, b in zip(runs[0], runs[1], strict=True):
        assert np.array_equal(a, b, equal_nan=True)
