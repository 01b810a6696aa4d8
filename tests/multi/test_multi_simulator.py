"""Plays of several regions (ddr_escape.multi._simulator) against the bounds' guarantees.

The two statements of docs/multi.md, tested as they are stated:
* the upper bound holds for the open-loop (replanned) evader against ANY regions;
* the lower bound holds against ANY evader when the regions play independently
  optimal (up to the sample-and-hold error of the regions' feedback).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from ddr_escape.multi import MultiGame
from ddr_escape.multi._simulator import initial_world_state, play
from ddr_escape.sim._strategies import ChasePursuer, StationaryPursuer
from ddr_escape.solution._value import value

from parameter_sets import GAMES

MG = MultiGame(1.0, 1.0, [(0.6, 2.0), (0.4, 2.5)])
STARTS = np.random.default_rng(16).uniform(-1.4, 1.4, (5, 2, 2))


class RandomRegions:
    """A joint strategy: every region at a random speed and heading (seeded)."""

    name = "random"

    def __init__(self, seed):
        self.rng = np.random.default_rng(seed)

    def __call__(self, t, robot, centres):
        n = len(centres)
        return np.stack([self.rng.uniform(0, 1, n), self.rng.uniform(-np.pi, np.pi, n)], axis=1)


class RandomEvader:
    """Random wheel speeds for a random time, then a random open-loop plan (seeded)."""

    name = "random"

    def __init__(self, seed):
        rng = np.random.default_rng(seed)
        self.wander = rng.uniform(0.0, 1.0)
        self.wheels = rng.uniform(-1, 1, 2)
        self.turn = rng.uniform(-np.pi / 2, np.pi / 2)
        self.direction = rng.choice([-1.0, 1.0])

    def __call__(self, t, robot, centres):
        if t < self.wander:
            return self.wheels[0], self.wheels[1], self.wander - t
        turning = self.wander + abs(self.turn)  # b = V_r = 1
        if t < turning:
            w = -np.sign(self.turn)
            return -w, w, turning - t
        return self.direction, self.direction


@pytest.mark.parametrize(
    "pursuers",
    ["independent", "guard", "chase", "stationary", "random",
     ["independent", "chase"], "per-region-callables"],
)
def test_the_replanned_plan_escapes_by_the_upper_bound_whatever_the_regions_do(pursuers):
    for k, c in enumerate(STARTS):
        spec = pursuers
        if pursuers == "random":
            spec = RandomRegions(k)
        elif pursuers == "per-region-callables":
            spec = [ChasePursuer(MG.games[0]), StationaryPursuer()]
        upper = float(MG.upper_bound(c))
        result = play(MG, c, evader="plan", pursuers=spec, control_period=0.05)
        assert result.escaped
        assert result.escape_time <= upper + 1e-9 * (1 + upper)


@pytest.mark.parametrize("evader", ["plan", "straight", "random"])
def test_independent_optimal_regions_hold_the_robot_until_the_lower_bound(evader):
    period = 0.01
    for k, c in enumerate(STARTS[:3]):
        ev = RandomEvader(k) if evader == "random" else evader
        lower = float(MG.lower_bound(c))
        result = play(MG, c, evader=ev, pursuers="independent", control_period=period,
                      max_time=lower + 5.0)
        held = result.escape_time if result.escaped else math.inf
        # sample-and-hold: the regions' heading is held for a period, O(period) loss
        assert held >= lower - 2 * period


def test_one_region_optimal_against_the_plan_is_the_exact_value():
    game = GAMES["paper"]
    mg = MultiGame(1.0, 1.0, [(0.6, 2.0)])
    for x, y in [(0.3, 1.2), (1.5, 0.4), (-0.8, -1.1)]:
        v = float(value(game, x, y))
        result = play(mg, [[x, y]], evader="plan", pursuers="independent", control_period=0.01)
        assert result.escape_time <= v + 1e-9
        assert result.escape_time >= v - 0.02


def test_trajectories_and_world_frame():
    c = STARTS[0]
    result = play(MG, c, evader="plan", pursuers="guard", control_period=0.05)
    m = len(result.times)
    assert result.robot.shape == (m, 3) and result.centres.shape == (m, 2, 2)
    assert np.all(np.diff(result.times) > 0)
    assert result.times[-1] == pytest.approx(result.escape_time, abs=1e-12)
    robot, world = initial_world_state(c)
    np.testing.assert_allclose(result.centres[0], world)
    # at the end the robot is outside both regions, just before it is not
    d_end = np.linalg.norm(result.centres[-1] - result.robot[-1, :2], axis=-1)
    assert np.all(d_end >= MG.radii - 1e-9)
    d_before = np.linalg.norm(result.centres[-2] - result.robot[-2, :2], axis=-1)
    assert np.any(d_before < MG.radii)
    # speeds respected
    step = np.linalg.norm(np.diff(result.centres, axis=0), axis=-1)
    assert np.all(step <= MG.speeds * np.diff(result.times)[:, None] + 1e-12)
    again = play(MG, world, robot=robot, evader="plan", pursuers="guard", control_period=0.05)
    assert again.escape_time == pytest.approx(result.escape_time, abs=1e-12)
    # the repr is one short line, as SimulationResult's: no arrays
    text = repr(result)
    assert text.startswith("MultiPlay(plan vs guard, escape_time=") and "\n" not in text
    assert f"{m} samples, 2 regions" in text and len(text) < 150 and "array" not in text


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"evader": "nope"}, "evader must be one of"),
        ({"pursuers": "nope"}, "pursuers must be one of"),
        ({"pursuers": ["independent"]}, "one strategy per region"),
        ({"pursuers": ["independent", "nope"]}, r"pursuers\[1\]"),
        ({"control_period": 0.0}, "control_period"),
        ({"max_time": -1.0}, "max_time"),
    ],
)
def test_bad_arguments_raise_value_errors(kwargs, match):
    with pytest.raises(ValueError, match=match):
        play(MG, STARTS[0], **kwargs)


def test_a_window_shorter_than_a_sub_sample_between_two_regions_is_an_escape():
    """Regression: leaving region 1 just before entering region 2 (a ~0.2 ms window).

    The replanned plan aims at the instant where both reachable discs are touched at once;
    the simulator must find that escape (the union exit of ddr_escape.multi._union, from each
    disk's exit), or the play would run on inside region 2, past the certified upper bound.
    """
    mg = MultiGame(1.0, 1.0, [(0.5, 2.0), (0.3, 2.5)])
    c = np.array([[0.554, -0.558], [2.983, 2.885]])
    upper = float(mg.upper_bound(c))
    result = play(mg, c, evader="plan", pursuers="guard", control_period=0.05)
    assert result.escape_time <= upper + 1e-9
    d = np.linalg.norm(result.centres[-1] - result.robot[-1, :2], axis=-1)
    assert np.all(d >= mg.radii - 1e-9)
