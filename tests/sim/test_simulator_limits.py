"""Bounded work and strict strategy outputs (issue 17, defects 4 and 7).

The simulator refuses, up front and with a ``ValueError``, plays beyond the work limits
of :mod:`ddr_escape.model._policy`; its escape search takes memory that does not grow
with the segment's length; strategies see a read-only copy of the state and must
return two real numbers.
"""

from __future__ import annotations

import math
import time
import tracemalloc

import numpy as np
import pytest

from ddr_escape import Game, reduced_to_realistic, simulate
from ddr_escape.model import _policy as policy
from ddr_escape.model._dynamics import propagate
from ddr_escape.sim._escape import escape_in_segment
from ddr_escape.solution._surfaces import barrier

PAPER = Game.paper()
START = (1.0, 0.5, 0.0, 0.0, 1.2)


def test_max_time_beyond_the_work_limit_is_refused_up_front():
    t0 = time.perf_counter()
    with pytest.raises(ValueError, match="max_time"):
        simulate(PAPER, START, evader="flee", pursuer="chase", max_time=1e100)
    with pytest.raises(ValueError, match="max_time"):
        simulate(PAPER, START, control_period=1e-6, max_time=10.0)
    assert time.perf_counter() - t0 < 5.0  # refused before any work (not a benchmark)


def test_the_default_horizon_is_capped_by_the_work_limit():
    game = Game.from_ratios(policy.MAX_RHO_V, 2.0)
    xp, yp = reduced_to_realistic(1.0, 0.3, 0.0, 0.0, math.pi / 2)
    result = simulate(game, (float(xp), float(yp), 0.0, 0.0, math.pi / 2), control_period=1.0,
                      evader="straight", pursuer="stationary")
    assert result.max_time <= policy.MAX_PLAY_STEPS * 1.0


def test_too_many_samples_or_breakpoints_are_refused():
    with pytest.raises(ValueError, match="samples"):
        simulate(PAPER, START, samples=10**8)

    class Busy:
        breakpoints = np.linspace(0.0, 1.0, policy.MAX_BREAKPOINTS + 5)

        def __call__(self, t, state):
            return (1.0, 1.0)

    with pytest.raises(ValueError, match="breakpoints"):
        simulate(PAPER, START, evader=Busy(), max_time=1.0)


def test_the_exact_play_near_rho_v_one_needs_no_memory():
    """`simulate --reduced 1 0.3 --rho-v 0.999999999` died asking for 1.24 TiB."""
    game = Game.from_ratios(policy.MAX_RHO_V, 2.0)
    xp, yp = reduced_to_realistic(1.0, 0.3, 0.0, 0.0, math.pi / 2)
    tracemalloc.start()
    try:
        result = simulate(game, (float(xp), float(yp), 0.0, 0.0, math.pi / 2), samples=50)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert result.escape_time == pytest.approx(float(game.value(1.0, 0.3)), rel=1e-9)
    assert peak < 50e6


def test_a_long_arc_is_searched_in_bounded_memory():
    """An arc (wheels unequal, neither straight nor in place) held for 1e6 s."""
    state = np.array([0.0, 0.0, 0.0, 0.0, 0.0])
    controls = np.array([1.0, 0.999, 0.0, 0.0])
    tracemalloc.start()
    try:
        hit = escape_in_segment(PAPER, state, controls, 1e4)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert hit is not None
    end = propagate(PAPER, state, controls, hit)
    assert math.hypot(end[0] - end[2], end[1] - end[3]) == pytest.approx(2.0, rel=1e-12)
    assert peak < 10e6


@pytest.mark.parametrize("controls", [(1.0, 1.0, 0.6, 2.0), (-1.0, 1.0, 0.6, 0.3),
                                      (0.0, 0.0, 0.6, 1.0)])
def test_straight_and_in_place_segments_exit_in_closed_form(controls):
    rng = np.random.default_rng(0)
    for _ in range(50):
        r, a, th = 2 * math.sqrt(rng.uniform()), rng.uniform(0, 2 * math.pi), rng.uniform(-3, 3)
        state = np.array([r * math.cos(a), r * math.sin(a), 0.0, 0.0, th])
        hit = escape_in_segment(PAPER, state, np.array(controls), 100.0)
        if hit is None:
            continue
        end = propagate(PAPER, state, np.array(controls), hit)
        assert math.hypot(end[0] - end[2], end[1] - end[3]) == pytest.approx(2.0, rel=1e-12)
        before = propagate(PAPER, state, np.array(controls), np.linspace(0, hit, 200)[:-1])
        assert np.all(np.hypot(before[:, 0] - before[:, 2], before[:, 1] - before[:, 3]) < 2.0)


@pytest.mark.parametrize("duration", [math.nan, math.inf, -1.0, 0.0, "1"])
def test_the_barrier_validates_its_duration(duration):
    """`barrier(game, duration=nan)` hung for over 20 minutes."""
    with pytest.raises(ValueError, match="duration"):
        barrier(PAPER, duration=duration)


# ---------------------------------------------------------------------- strategy outputs
@pytest.mark.parametrize("out", ["12", {0: 1, 1: 2}, (1.0, 2.0, 3.0), (True, 0.5), (1j, 0.0),
                                 None, b"12", {1.0, 2.0}])
def test_a_strategy_must_return_two_real_numbers(out):
    with pytest.raises(ValueError, match="two real numbers"):
        simulate(PAPER, START, evader=lambda t, s: out, max_time=0.1)
    with pytest.raises(ValueError, match="two real numbers"):
        simulate(PAPER, START, pursuer=lambda t, s: out, max_time=0.1)


@pytest.mark.parametrize("out", [(1, 0.5), [1.0, 0.5], np.array([1.0, 0.5]),
                                 (np.float32(1.0), np.int64(0))])
def test_real_pairs_of_any_kind_are_accepted(out):
    assert simulate(PAPER, START, evader=lambda t, s: out, max_time=0.1).times.size > 1


def test_a_strategy_cannot_change_the_state_it_is_given():
    def meddler(t, state):
        state[0] = 99.0
        return (1.0, 1.0)

    with pytest.raises(ValueError, match="read-only"):
        simulate(PAPER, START, evader=meddler, max_time=0.1)


@pytest.mark.parametrize("play", ["simulate", "simulate_many"])
def test_a_control_period_below_rounding_is_refused_at_once(play):
    """Issue 21: control_period=1e-300 ran for minutes; now a ValueError names the rule."""
    from ddr_escape import simulate, simulate_many

    start = (1.0, 0.5, 0.0, 0.0, 1.2)
    call = (lambda: simulate(PAPER, start, control_period=1e-300)) if play == "simulate" else (
        lambda: simulate_many(PAPER, [start], control_period=1e-300))
    with pytest.raises(ValueError, match="control_period must be at least 1e-09 s.*MIN_CONTROL"):
        call()


@pytest.mark.parametrize("period", [None, 0.01])
def test_a_long_play_reports_its_progress_by_steps(monkeypatch, period):
    from ddr_escape.sim import _engine as engine
    from ddr_escape.sim import _flow as flow

    monkeypatch.setattr(engine, "PROGRESS_STEPS", 10)
    monkeypatch.setattr(flow, "PROGRESS_STEPS", 10)
    game = Game(1.0, 0.6, 1.0, 2.0)
    runs = []
    for _ in range(2):
        seen: list[tuple[float, float]] = []
        result = simulate(game, (1.0, 0.5, 0.0, 0.0, 1.2), "optimal", "chase",
                          control_period=period, progress=lambda t, h, s=seen: s.append((t, h)))
        runs.append(seen)
        assert result.escape_time is not None
    assert runs[0] and runs[0] == runs[1]  # the same points on any machine: counted in steps
    times = [t for t, _ in runs[0]]
    assert times == sorted(times) and all(0 < t < h for t, h in runs[0])
