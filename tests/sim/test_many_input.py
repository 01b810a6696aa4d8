"""simulate_many: bad input, callable strategies, the result object and the work limit."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from ddr_escape import BatchPlays, Game, simulate, simulate_many
from ddr_escape.sim import _engine as engine
from ddr_escape.sim import _many as many
from ddr_escape.sim._strategies import OptimalEvader, OptimalPursuer

GAME = Game.paper()
STARTS = np.array([[1.0, 0.5, 0.0, 0.0, 1.2], [0.3, -1.0, 0.2, 0.1, -0.4],
                   [-0.5, 0.4, 0.0, 0.0, 2.0]])


# ------------------------------------------------------------------ bad input
@pytest.mark.parametrize("states, match", [
    ([1.0, 0.5, 0.0, 0.0, 1.2], r"shape \(N, 5\).*shape \(5,\)"),
    (np.zeros((3, 4)), r"shape \(3, 4\)"),
    ([["a"] * 5], "states must be"),
    (np.ones((2, 5), dtype=complex), "complex128"),
    ([[1.0, 0.0, 0.0, 0.0, 0.0], [np.nan, 0.0, 0.0, 0.0, 0.0]], "row 1"),
    ([[np.inf, 0.0, 0.0, 0.0, 0.0]], "row 0"),
    ([[1e308, 1e308, -1e308, -1e308, 0.0]], "finite distance"),
    ([[1, 2], [3]], "states must be"),
    ("states", "states must be"),
])
def test_bad_states_are_named(states, match):
    with pytest.raises(ValueError, match=match):
        simulate_many(GAME, states)


@pytest.mark.parametrize("name", ["max_time", "control_period"])
@pytest.mark.parametrize("bad", [0.0, -1.0, float("nan"), float("inf"), "1", True])
def test_bad_times_are_named(name, bad):
    with pytest.raises(ValueError, match=name):
        simulate_many(GAME, STARTS, **{name: bad})


def test_bad_dispersal_and_strategy_names_are_named():
    with pytest.raises(ValueError, match="dispersal"):
        simulate_many(GAME, STARTS, dispersal="middle")
    with pytest.raises(ValueError, match="unknown evader strategy 'fastest'.*optimal, flee"):
        simulate_many(GAME, STARTS, evader="fastest", control_period=0.1)
    with pytest.raises(ValueError, match="unknown pursuer strategy.*chase, stationary"):
        simulate_many(GAME, STARTS, pursuer="dash", control_period=0.1)
    with pytest.raises(ValueError, match="evader must be a strategy name or a callable"):
        simulate_many(GAME, STARTS, evader=3)


def test_continuous_feedback_of_any_strategies_is_simulates():
    """Since the play engine, every pair plays in continuous time, as simulate plays it."""
    plays = simulate_many(GAME, STARTS, "flee", "chase")
    assert plays.method == "continuous"
    for i, start in enumerate(STARTS):
        res = simulate(GAME, start, "flee", "chase")
        assert res.method == "continuous"
        # a chase that lands on the robot slides on the circle of 1e-6 b where flee's "away"
        # turns by 1/r per metre: the 1e-12 b/V_r to which the two loops locate its switches
        # (regula falsi for one play; bisection, ended on the step's extension, for many)
        # moves the escape by up to 2.1e-8 (measured; tests/sim/test_flow_kernels.py allows
        # the two loops 1e-7 on these plays)
        assert plays.escape_time[i] == pytest.approx(res.escape_time, rel=5e-8)
    # two optimal players that disagree on the dispersal surface are not optimal play
    mixed = simulate_many(GAME, STARTS, OptimalEvader(GAME, "lower"), OptimalPursuer(GAME, "upper"))
    assert mixed.method == "continuous"
    # the players of another game are not this game's optimal play either
    assert simulate_many(GAME, STARTS, OptimalEvader(Game(1.0, 0.5, 1.0, 2.0))).method \
        == "continuous"
    plays = simulate_many(GAME, STARTS, OptimalEvader(GAME, "lower"),
                          OptimalPursuer(GAME, "lower"))
    assert plays.method == "exact" and plays.dispersal == "lower"


def test_the_work_limit_of_one_play(monkeypatch):
    monkeypatch.setattr(many, "MAX_PLAY_STEPS", 40)
    monkeypatch.setattr(engine, "MAX_PLAY_STEPS", 40)  # where the default horizon is capped
    with pytest.raises(ValueError, match="max_time must be at most 40 steps.*MAX_PLAY_STEPS"):
        simulate_many(GAME, STARTS, max_time=4.1, control_period=0.1)
    plays = simulate_many(GAME, STARTS, control_period=0.01)  # the default horizon is capped
    np.testing.assert_allclose(plays.max_time, 0.4)
    assert not plays.escaped.any() and plays.steps.max() == 40


# ------------------------------------------------------------------ callables
def wobble(t, state):
    """A callable evader: an arc whose curvature follows the heading."""
    return 1.0, 0.9 + 0.05 * np.cos(state[4])


def wobble_many(t, states):
    return np.column_stack([np.ones(len(states)), 0.9 + 0.05 * np.cos(states[:, 4])])


wobble_many.vectorized = True


def test_callables_play_as_in_simulate_one_by_one_or_vectorised():
    seen = []

    def pursuer(t, states):
        seen.append((t, states.shape, states.flags.writeable))
        return np.column_stack([np.full(len(states), 0.5), np.full(len(states), 0.25)])

    pursuer.vectorized = True

    def pursuer_one(t, state):
        return 0.5, 0.25

    one = simulate_many(GAME, STARTS, wobble, pursuer_one, max_time=6.0, control_period=0.05)
    vec = simulate_many(GAME, STARTS, wobble_many, pursuer, max_time=6.0, control_period=0.05)
    for i, s in enumerate(STARTS):
        res = simulate(GAME, s, wobble, pursuer_one, max_time=6.0, control_period=0.05)
        assert res.escape_time is not None
        assert one.escape_time[i] == pytest.approx(res.escape_time, rel=1e-9)
        assert vec.escape_time[i] == pytest.approx(res.escape_time, rel=1e-9)
    assert one.evader == "wobble" and vec.pursuer == "pursuer"
    assert seen[0] == (0.0, (3, 5), False)  # every running play at once, read-only
    assert all(shape[0] <= 3 for _, shape, _ in seen) and seen[-1][1][0] < 3
    assert one.other_time.min() > 0  # the arcs are neither translation nor rotation


def _vectorized(fn):
    fn.vectorized = True
    return fn


@pytest.mark.parametrize("evader, match", [
    (lambda t, s: "12", "evader strategy '<lambda>' must return two real numbers"),
    (lambda t, s: (1.0, 2.0, 3.0), "must return two real numbers, got .* at t = 0.0 s"),
    (lambda t, s: (1.0, float("nan")), "returned a NaN control at t = 0.0 s"),
    (_vectorized(lambda t, s: np.ones((len(s), 3))),
     r"\(vectorized\) must return an array of shape \(3, 2\).*\(3, 3\)"),
    (_vectorized(lambda t, s: [["a", "b"]] * len(s)), r"\(vectorized\) must return"),
    (_vectorized(lambda t, s: np.full((len(s), 2), np.nan)), "NaN control"),
])
def test_a_bad_callable_is_named(evader, match):
    with pytest.raises(ValueError, match=match):
        simulate_many(GAME, STARTS, evader, control_period=0.1)


def test_a_non_finite_pursuer_heading_is_named():
    heading = _vectorized(lambda t, s: np.column_stack([np.ones(len(s)),
                                                         np.full(len(s), np.inf)]))
    with pytest.raises(ValueError, match="pursuer strategy '<lambda>' returned a non-finite"):
        simulate_many(GAME, STARTS, "optimal", heading, control_period=0.1)


def test_controls_are_clipped_as_in_simulate():
    wild = _vectorized(lambda t, s: np.full((len(s), 2), 50.0))  # 50 m/s: clipped to V_r
    plays = simulate_many(GAME, STARTS, wild, "stationary", control_period=0.1)
    ref = [simulate(GAME, s, lambda t, s: (50.0, 50.0), "stationary", control_period=0.1)
           for s in STARTS]
    np.testing.assert_allclose(plays.escape_time, [r.escape_time for r in ref], rtol=1e-9)
    np.testing.assert_allclose(plays.translation_time, plays.end_time)


# ------------------------------------------------------------------ the result
def test_the_result_is_frozen_and_read_only():
    plays = simulate_many(GAME, STARTS)
    assert isinstance(plays, BatchPlays) and len(plays) == 3
    with pytest.raises(dataclasses.FrozenInstanceError):
        plays.method = "sampled"
    for field in ("escape_time", "final_states", "steps", "escaped"):
        with pytest.raises(ValueError, match="read-only"):
            getattr(plays, field)[0] = 0
    summary = plays.summary()
    assert summary["plays"] == 3 and summary["escaped"] == 3
    assert summary["mean_escape_time"] == pytest.approx(plays.escape_time.mean())


def test_no_plays():
    for period in (None, 0.1):
        plays = simulate_many(GAME, np.zeros((0, 5)), control_period=period)
        assert len(plays) == 0 and plays.final_states.shape == (0, 5)
        assert plays.summary()["plays"] == 0
