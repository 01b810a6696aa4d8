"""Tests of the built-in strategies and of the saddle-point property in closed loop.

"No deviation helps": against the optimal evader no pursuer strategy delays the escape
beyond the value V(x0, y0), and against the optimal pursuer no evader strategy escapes
before V. The deviating strategies are general callables, so these plays use the ODE
integrator (DOP853, rtol 1e-11) with the optimal player's feedback evaluated
continuously. TOL = 1e-6 s is the allowance for its integration and event-location
error (measured: below 1e-13 s without sliding, see test_simulation).
"""

from __future__ import annotations

import numpy as np
import pytest

from ddr_escape import Game
from ddr_escape.model._frames import realistic_to_reduced, reduced_to_realistic
from ddr_escape.sim._simulator import simulate
from ddr_escape.sim._strategies import (
    ChasePursuer,
    ConstantPursuer,
    FleeEvader,
    PiecewiseConstantEvader,
    PiecewiseConstantPursuer,
    StationaryPursuer,
    StraightEvader,
    evader_strategy,
    pursuer_strategy,
)

GAME = Game.paper()
TOL = 1e-6  # s


def start(x, y, th=0.4):
    xp, yp = reduced_to_realistic(x, y, 0.0, 0.0, th)
    return np.array([float(xp), float(yp), 0.0, 0.0, th])


# rotation-region and primary-region states of the paper's game (reduced, m)
STATES = [(1.2, 0.5), (0.3, 1.0), (1.5, 0.05), (0.2, -0.3), (-0.8, -1.2)]


def pursuer_family(rng):
    yield "chase"
    yield "stationary"
    for _ in range(2):
        yield ConstantPursuer(GAME.pursuer_speed, rng.uniform(0, 2 * np.pi))
    times = np.sort(rng.uniform(0.1, 3.0, 3))
    yield PiecewiseConstantPursuer(
        times, [(GAME.pursuer_speed, h) for h in rng.uniform(0, 2 * np.pi, 4)]
    )


def evader_family(rng):
    yield "straight"
    yield "flee"
    for _ in range(2):
        times = np.sort(rng.uniform(0.1, 3.0, 3))
        yield PiecewiseConstantEvader(times, rng.uniform(-1, 1, (4, 2)) * GAME.evader_speed)


@pytest.mark.parametrize("xy", STATES)
def test_optimal_evader_is_never_delayed(xy):
    rng = np.random.default_rng(abs(hash(xy)) % 2**32)
    v = float(GAME.value(*xy))
    for pursuer in pursuer_family(rng):
        res = simulate(GAME, start(*xy), evader="optimal", pursuer=pursuer, samples=10)
        assert res.escape_time is not None
        assert res.escape_time <= v + TOL, res.pursuer


@pytest.mark.parametrize("xy", STATES)
def test_optimal_pursuer_is_never_beaten(xy):
    rng = np.random.default_rng(abs(hash(xy)) % 2**32)
    v = float(GAME.value(*xy))
    for evader in evader_family(rng):
        res = simulate(GAME, start(*xy), evader=evader, pursuer="optimal", max_time=v + 1.0,
                       samples=10)
        assert res.escape_time is None or res.escape_time >= v - TOL, res.evader


def test_flee_and_straight_never_faster_than_optimal_in_rotation_region():
    rng = np.random.default_rng(3)
    n = 0
    while n < 4:
        r, a = 2 * np.sqrt(rng.uniform(0, 0.95)), rng.uniform(0, 2 * np.pi)
        x, y = r * np.sin(a), r * np.cos(a)
        if GAME.solve(x, y).region != 2:
            continue
        n += 1
        v = float(GAME.value(x, y))
        for ev in ("flee", "straight"):
            res = simulate(GAME, start(x, y), evader=ev, max_time=v + 1.0, samples=10)
            assert res.escape_time is None or res.escape_time >= v - TOL


# --------------------------------------------------------------------- built-ins
def test_names_and_errors():
    assert isinstance(evader_strategy(GAME, "flee"), FleeEvader)
    assert isinstance(evader_strategy(GAME, "straight"), StraightEvader)
    assert isinstance(pursuer_strategy(GAME, "chase"), ChasePursuer)
    assert isinstance(pursuer_strategy(GAME, "stationary"), StationaryPursuer)
    with pytest.raises(ValueError, match="valid names: optimal, flee, straight"):
        evader_strategy(GAME, "nope")
    with pytest.raises(ValueError, match="valid names: optimal, chase, stationary"):
        pursuer_strategy(GAME, "nope")
    with pytest.raises(ValueError, match="band"):
        FleeEvader(GAME, band=0.0)
    with pytest.raises(ValueError, match="times"):
        PiecewiseConstantPursuer([1.0, 0.5], [(0, 0)] * 3)


def test_straight_drives_away_along_its_axis():
    s = start(0.3, 1.0)  # centre ahead: backward
    assert StraightEvader(GAME)(0.0, s) == (-1.0, -1.0)
    s = start(0.3, -1.0)  # centre behind: forward
    assert StraightEvader(GAME)(0.0, s) == (1.0, 1.0)


def test_flee_turns_the_shorter_way_then_drives_away():
    f = FleeEvader(GAME)
    # centre to the robot's right (reduced x > 0): away is to the left, turn CCW
    u1, u2 = f(0.0, start(1.0, 0.0, th=0.0))
    assert (u1, u2) == (-1.0, 1.0)
    # centre straight behind: full speed forward
    assert f(0.0, start(0.0, -1.0)) == pytest.approx((1.0, 1.0))
    # against a stationary centre: rotation in place, then straight away at V_r
    res = simulate(GAME, start(1.0, 0.0, th=0.0), evader="flee", pursuer="stationary")
    t_turn = (np.pi / 2) / GAME.turn_rate
    assert res.escape_time == pytest.approx(t_turn + (GAME.detection_radius - 1.0), abs=1e-3)
    x, y = realistic_to_reduced(*res.states[-1])
    assert y < 0 and abs(x) < 1e-3  # escaped with the centre behind


def test_chase_points_at_the_robot():
    s = np.array([1.0, 1.0, 0.0, 0.0, 0.0])
    speed, heading = ChasePursuer(GAME)(0.0, s)
    assert speed == GAME.pursuer_speed
    assert heading == pytest.approx(5 * np.pi / 4)
