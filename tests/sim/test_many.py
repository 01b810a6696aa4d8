"""simulate_many (ddr_escape.sim._many) against simulate, play by play, and its properties."""

from __future__ import annotations

import math
from contextlib import contextmanager

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ddr_escape import Game, simulate, simulate_many
from ddr_escape.model._frames import realistic_to_reduced, reduced_to_realistic
from ddr_escape.sim import _batch as batch
from ddr_escape.sim import _engine as engine
from ddr_escape.sim import _many as many
from ddr_escape.sim._pair import Pair
from ddr_escape.sim._strategies import FleeEvader, resolve_strategy

from parameter_sets import GAMES, world_starts

REL = 1e-9  # the promise: escape times of simulate, to 1e-9 s relative
SAMPLED_PAIRS = [("optimal", "optimal"), ("flee", "chase"), ("straight", "stationary"),
                 ("optimal", "chase"), ("flee", "optimal")]


def world_states(game: Game, n: int, seed: int) -> np.ndarray:
    """n realistic starts: reduced states uniform in the disk, evaders anywhere, any heading."""
    return world_starts(game, n, seed, 5.0, seed + 1000)


@contextmanager
def chunk_size(size: int):
    """many.CHUNK set to ``size`` for the block."""
    old, many.CHUNK = many.CHUNK, size
    try:
        yield
    finally:
        many.CHUNK = old


def period_of(game: Game) -> float:
    """A control period, s: 2 % of r_d / (V_r - V_d), the scale of the escape times, and at
    most half the time unit b / V_r."""
    return min(0.02 * game.detection_radius / (game.evader_speed - game.pursuer_speed),
               0.5 * game.half_axle / game.evader_speed)


def strategy(game: Game, name: str):
    """The strategy of a name; "flee" with a steering band of 1 rad, which a held control
    follows without chattering (the default 0.01 rad needs T < 0.02 b / V_r)."""
    return FleeEvader(game, band=1.0) if name == "flee" else name


def phase_times(game: Game, state, evader, pursuer, max_time, period):
    """(rotation, translation, other) time of the sampled play alone, from its recorded pieces."""
    pair = Pair(game, resolve_strategy(game, evader, "evader"),
                resolve_strategy(game, pursuer, "pursuer"))
    plays = engine.play(game, np.asarray(state, dtype=float)[None, :], pair, max_time=max_time,
                        control_period=period, record=True)
    out = np.zeros(3)
    tol = 1e-9 * game.evader_speed
    for seg in plays.tracks[0].pieces:
        u1, u2 = seg.controls[:2]
        still, straight = abs(u1 + u2) <= tol, abs(u1 - u2) <= tol
        out[0 if still and not straight else 1 if straight and not still else 2] += seg.duration
    return out


def assert_same_play(game: Game, plays, i: int, res) -> None:
    """Row i of a BatchPlays is the SimulationResult ``res`` (escape, end state, steps)."""
    scale = max(1.0, game.detection_radius / game.evader_speed)
    if res.escape_time is None:
        assert not plays.escaped[i] and math.isnan(plays.escape_time[i])
        assert plays.end_time[i] == pytest.approx(res.max_time, rel=1e-12)
    else:
        assert plays.escaped[i]
        assert abs(plays.escape_time[i] - res.escape_time) <= REL * max(res.escape_time, scale)
        assert plays.escape_on_usable_part[i] == res.escape_on_usable_part
        gap = abs(math.remainder(plays.escape_angle[i] - res.escape_angle, 2 * math.pi))
        assert gap <= 1e-7
    assert plays.max_time[i] == pytest.approx(res.max_time, rel=1e-12)
    assert plays.steps[i] == res.extra.get("steps", 0)
    np.testing.assert_allclose(plays.final_states[i], res.states[-1], rtol=0,
                               atol=1e-9 * (1.0 + np.abs(res.states[-1]).max()))


# ------------------------------------------------------------------ the same plays as simulate
@pytest.mark.parametrize("name", list(GAMES))
def test_exact_mode_gives_simulates_escape_times(name):
    game = GAMES[name]
    starts = world_states(game, 40, seed=len(name))
    plays = simulate_many(game, starts)
    assert plays.method == "exact" and len(plays) == 40
    for i, s in enumerate(starts):
        res = simulate(game, s, samples=2)
        assert res.method == "exact"
        assert_same_play(game, plays, i, res)
        rotation = res.switch_times[0] if res.switch_times.size else 0.0
        assert plays.rotation_time[i] == pytest.approx(rotation, rel=1e-9, abs=1e-12)


@pytest.mark.parametrize("name", list(GAMES))
@pytest.mark.parametrize("evader, pursuer", SAMPLED_PAIRS)
def test_sampled_mode_gives_simulates_escape_times(name, evader, pursuer):
    game = GAMES[name]
    period = period_of(game)
    starts = world_states(game, 8, seed=7 * len(name) + len(evader + pursuer))
    horizon = 300 * period  # some plays end there, unescaped: those are compared too
    ev, pu = strategy(game, evader), strategy(game, pursuer)
    plays = simulate_many(game, starts, ev, pu, horizon, period)
    assert plays.method == "sampled" and plays.control_period == period
    assert (plays.evader, plays.pursuer) == (evader, pursuer)
    assert plays.escaped.any()
    for i, s in enumerate(starts):
        res = simulate(game, s, ev, pu, horizon, period, samples=2)
        if _sensitive(game, s, ev, pu, horizon, period, res):
            continue
        assert_same_play(game, plays, i, res)
        if res.escape_time != 0.0:
            ref = phase_times(game, s, ev, pu, res.max_time, period)
            got = [plays.rotation_time[i], plays.translation_time[i], plays.other_time[i]]
            np.testing.assert_allclose(got, ref, rtol=1e-9, atol=1e-9 * period)


def _sensitive(game, start, ev, pu, horizon, period, res) -> bool:
    """Whether the play's escape time moves by more than 1e-9 when the start moves 1e-13 m.

    Such a play (a chattering heuristic against optimal play, over tens of periods) turns
    the ulps by which the value's kernels may differ (numpy and libm, or two Newton starts:
    tests/solution/test_kernels.py) into visible differences; no implementation can promise
    it to 1e-9. Both simulators must still agree on every other play.
    """
    moved = np.array(start, dtype=float)
    moved[0] += 1e-13
    other = simulate(game, moved, ev, pu, horizon, period, samples=2).escape_time
    if res.escape_time is None or other is None:
        return (res.escape_time is None) != (other is None)
    scale = max(1.0, game.detection_radius / game.evader_speed)
    return abs(other - res.escape_time) > REL * max(res.escape_time, scale)


def test_sensitive_plays_are_rare():
    """The exemption above is for a few chattering plays, not a loophole."""
    game = GAMES["paper"]
    starts = world_states(game, 8, seed=11)
    ev, pu = strategy(game, "optimal"), strategy(game, "chase")
    period = period_of(game)
    sensitive = [_sensitive(game, s, ev, pu, 300 * period, period,
                            simulate(game, s, ev, pu, 300 * period, period, samples=2))
                 for s in starts]
    assert not any(sensitive)


def test_a_short_horizon_ends_the_plays_where_simulate_does():
    game = GAMES["paper"]
    starts = world_states(game, 20, seed=3)
    for period in (None, 0.05):
        plays = simulate_many(game, starts, max_time=0.7, control_period=period)
        assert (~plays.escaped).any() and plays.escaped.any()
        np.testing.assert_array_equal(plays.max_time, 0.7)
        for i, s in enumerate(starts):
            assert_same_play(game, plays, i, simulate(game, s, max_time=0.7,
                                                      control_period=period, samples=2))


@pytest.mark.parametrize("dispersal", ["upper", "lower"])
def test_the_dispersal_choice_is_simulates(dispersal):
    game = GAMES["paper"]
    x = np.linspace(-1.5, 1.5, 6) + 0.01
    # heading 0: the reduced state is (-(y_p - y_e), x_p - x_e), so y = 0 exactly
    starts = np.column_stack([np.zeros(6), -x, np.zeros(6), np.zeros(6), np.zeros(6)])
    for period in (None, 0.05):
        plays = simulate_many(game, starts, control_period=period, dispersal=dispersal)
        assert plays.dispersal == dispersal
        for i, s in enumerate(starts):
            res = simulate(game, s, control_period=period, samples=2, dispersal=dispersal)
            assert_same_play(game, plays, i, res)
        # the choice decides the side of the escape: the reduced y there has that sign
        ends = plays.final_states
        yr = (ends[:, 0] - ends[:, 2]) * np.cos(ends[:, 4]) + (
            ends[:, 1] - ends[:, 3]) * np.sin(ends[:, 4])
        assert np.all(np.sign(yr) == (1 if dispersal == "upper" else -1))


def test_plays_that_start_escaped_end_at_zero():
    game = GAMES["paper"]
    rd = game.detection_radius
    # outside the disk, and on the usable part of the circle (heading 0: y = x_p - x_e = r_d)
    starts = np.array([[3 * rd, 0.0, 0.0, 0.0, 0.2], [rd, 0.0, 0.0, 0.0, 0.0]])
    for period in (None, 0.1):
        plays = simulate_many(game, starts, control_period=period)
        np.testing.assert_array_equal(plays.escape_time, 0.0)
        np.testing.assert_array_equal(plays.steps, 0)
        np.testing.assert_array_equal(plays.final_states, starts)
        for s in starts:
            assert simulate(game, s, control_period=period).escape_time == 0.0


def test_starts_on_the_circle_off_the_usable_part():
    """On the circle (outside it by rounding at most) but not on the usable part, a play is
    still on (V > 0). Optimal play goes as in simulate, in both modes; a robot that drives
    straight out of a stationary region has left it at once (the rule of sim._batch: the
    crossing counts from the start), in both twins of the batched step."""
    game = GAMES["paper"]
    rd = game.detection_radius
    s = np.linspace(0.95, 2.2, 25)
    th = np.full(25, 0.7)
    xp, yp = reduced_to_realistic(rd * np.sin(s), rd * np.cos(s), 0.0, 0.0, th)
    starts = np.column_stack([xp, yp, np.zeros(25), np.zeros(25), th])
    assert (game.value(*realistic_to_reduced(*starts.T)) > 0).all()
    assert (np.hypot(xp, yp) > rd).any()  # some are outside by rounding
    for period in (None, 0.05):
        plays = simulate_many(game, starts, max_time=20.0, control_period=period)
        for i, start in enumerate(starts):
            assert_same_play(game, plays, i, simulate(game, start, max_time=20.0,
                                                      control_period=period, samples=2))
    out = simulate_many(game, starts, "straight", "stationary", control_period=0.05)
    np.testing.assert_allclose(out.escape_time, 0.0, rtol=0, atol=1e-14)  # 0, or the rounding
    np.testing.assert_array_equal(out.steps, 1)
    for start in starts:
        u = -1.0 if realistic_to_reduced(*start)[1] > 0 else 1.0
        assert 0.0 <= batch.escape_one(game, tuple(start), (u, u, 0.0, 0.0), 0.05) <= 1e-14


# ------------------------------------------------------------------ properties
@given(r=st.floats(0.0, 0.999), a=st.floats(0, 2 * np.pi), th=st.floats(-7, 7),
       xe=st.floats(-10, 10), ye=st.floats(-10, 10), name=st.sampled_from(list(GAMES)))
@settings(max_examples=60, deadline=None)
def test_optimal_play_escapes_at_the_value_with_its_phases(r, a, th, xe, ye, name):
    """Exact mode: escape time = V(x0), rotation and translation times those of solve,
    the escape on the usable arc at the terminal angle s."""
    game = GAMES[name]
    x, y = r * game.detection_radius * np.sin(a), r * game.detection_radius * np.cos(a)
    xp, yp = reduced_to_realistic(x, y, xe, ye, th)
    start = [float(xp), float(yp), xe, ye, th]
    plays = simulate_many(game, [start])
    sol = game.solve(*realistic_to_reduced(*start))  # the start's own rounding of (x, y)
    v = float(sol.value)
    scale = max(v, game.half_axle / game.evader_speed)
    assert plays.escaped[0]
    assert abs(plays.escape_time[0] - v) <= REL * scale
    assert abs(plays.rotation_time[0] - float(sol.rotation_time)) <= REL * scale
    assert abs(plays.translation_time[0] - float(sol.translation_time)) <= REL * scale
    assert plays.other_time[0] == 0.0
    if v > 0:
        end = plays.final_states[0]
        dist = math.hypot(end[0] - end[2], end[1] - end[3])
        assert dist == pytest.approx(game.detection_radius, rel=1e-9)
        assert plays.escape_on_usable_part[0]
        gap = abs(math.remainder(plays.escape_angle[0] - float(sol.terminal_angle), 2 * math.pi))
        assert gap <= 1e-6


@given(turn=st.floats(-np.pi, np.pi), dx=st.floats(-50, 50), dy=st.floats(-50, 50),
       seed=st.integers(0, 10**6), sampled=st.booleans())
@settings(max_examples=15, deadline=None)
def test_a_rigid_motion_of_the_world_changes_no_escape_time(turn, dx, dy, seed, sampled):
    game = GAMES["paper"]
    starts = world_states(game, 12, seed)
    c, s = math.cos(turn), math.sin(turn)
    moved = starts.copy()
    for k in (0, 2):
        moved[:, k] = c * starts[:, k] - s * starts[:, k + 1] + dx
        moved[:, k + 1] = s * starts[:, k] + c * starts[:, k + 1] + dy
    moved[:, 4] += turn
    args = dict(evader="straight", pursuer="chase", control_period=0.05)
    a, b = (simulate_many(game, starts, **args), simulate_many(game, moved, **args)) if sampled \
        else (simulate_many(game, starts), simulate_many(game, moved))
    assert a.escaped.all() and b.escaped.all()
    np.testing.assert_allclose(b.escape_time, a.escape_time, rtol=REL, atol=REL)
    np.testing.assert_allclose(b.rotation_time, a.rotation_time, rtol=REL, atol=1e-6)


@given(seed=st.integers(0, 10**6), chunk=st.integers(1, 9), sampled=st.booleans())
@settings(max_examples=15, deadline=None)
def test_rows_are_independent_of_order_and_chunking(seed, chunk, sampled):
    """Each row's play is its own: shuffling the rows or cutting them in chunks of any
    size gives the same plays, and the phase times add up to the end time."""
    game = GAMES["small_l"]
    starts = world_states(game, 20, seed)
    order = np.random.default_rng(seed).permutation(20)
    args = dict(control_period=0.04, max_time=1.0) if sampled else {}
    whole = simulate_many(game, starts, **args)
    with chunk_size(chunk):
        cut = simulate_many(game, starts[order], **args)
    for field in ("escape_time", "end_time", "rotation_time", "translation_time", "steps"):
        np.testing.assert_allclose(getattr(cut, field), getattr(whole, field)[order],
                                   rtol=1e-12, atol=1e-12, err_msg=field)
    np.testing.assert_allclose(cut.final_states, whole.final_states[order], atol=1e-12)
    total = whole.rotation_time + whole.translation_time + whole.other_time
    np.testing.assert_allclose(total, whole.end_time, rtol=1e-12, atol=1e-15)
    ended = np.where(whole.escaped, whole.escape_time, whole.max_time)
    np.testing.assert_allclose(whole.end_time, ended, rtol=1e-12)
