"""Tests of the closed-loop simulator (ddr_escape.simulation)."""

from __future__ import annotations

import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ddr_escape import Game
from ddr_escape.model._dynamics import propagate
from ddr_escape.model._frames import reduced_to_realistic
from ddr_escape.sim._result import SimulationResult
from ddr_escape.sim._simulator import simulate
from ddr_escape.sim._strategies import OptimalEvader, OptimalPursuer

GAME = Game.paper()
RD = GAME.detection_radius


def world_state(game, x, y, xe=0.3, ye=-0.2, th=0.7):
    xp, yp = reduced_to_realistic(x, y, xe, ye, th)
    return np.array([float(xp), float(yp), xe, ye, th])


def inside(game, r_frac, angle):
    r = r_frac * game.detection_radius
    return r * np.sin(angle), r * np.cos(angle)


# --------------------------------------------------------------------- exact closed forms
@given(
    u1=st.floats(-1, 1), u2=st.floats(-1, 1), vp=st.floats(0, 0.6), psi=st.floats(0, 6.3),
    dt=st.floats(0, 3),
)
@settings(max_examples=50, deadline=None)
def test_propagate_solves_eq1(u1, u2, vp, psi, dt):
    """The closed-form arc agrees with a tight numerical integration of eq. (1)."""
    from scipy.integrate import solve_ivp

    from ddr_escape.model._dynamics import realistic_dynamics

    s0 = np.array([0.4, -0.3, 0.1, 0.2, 0.9])
    ref = solve_ivp(lambda t, s: realistic_dynamics(GAME, s, u1, u2, vp, psi), (0, dt), s0,
                    rtol=1e-12, atol=1e-13).y[:, -1] if dt > 0 else s0
    np.testing.assert_allclose(propagate(GAME, s0, (u1, u2, vp, psi), dt), ref, atol=1e-9)


# --------------------------------------------------------------------- optimal vs optimal
@pytest.mark.parametrize("seed", range(3))
def test_optimal_escape_time_equals_value_on_all_games(game, seed):
    """Exact integrator: escape time == game.value(x0, y0) within 1e-6 s (it is ~1e-13)."""
    rng = np.random.default_rng(seed)
    for _ in range(6):
        x, y = inside(game, np.sqrt(rng.uniform(0.0, 0.999)), rng.uniform(0, 2 * np.pi))
        res = simulate(game, world_state(game, x, y, th=rng.uniform(0, 2 * np.pi)), samples=20)
        assert res.method == "exact"
        assert res.escape_time == pytest.approx(float(game.value(x, y)), abs=1e-6)
        assert res.escape_on_usable_part
        assert np.hypot(*res.reduced[-1]) == pytest.approx(game.detection_radius, abs=1e-9)


@given(r=st.floats(0.0, 0.999), a=st.floats(0, 2 * np.pi), th=st.floats(0, 2 * np.pi))
@settings(max_examples=60, deadline=None)
def test_optimal_escape_time_equals_value_random(r, a, th):
    x, y = inside(GAME, r, a)
    res = simulate(GAME, world_state(GAME, x, y, th=th), samples=10)
    assert abs(res.escape_time - float(GAME.value(x, y))) <= 1e-6
    # the pursuer moves on one straight line: constant world heading
    assert np.ptp(np.unwrap(res.controls[:, 3])) < 1e-9


def test_optimal_play_structure_in_rotation_region():
    """Rotation in place (position fixed) for rotation_time, then one translation."""
    x, y = 1.2, 0.5
    sol = GAME.solve(x, y)
    assert sol.region == 2
    res = simulate(GAME, world_state(GAME, x, y))
    assert res.switch_times == pytest.approx([float(sol.rotation_time)], abs=1e-12)
    rot = res.times < res.switch_times[0]
    np.testing.assert_allclose(res.states[rot, 2:4] - res.states[0, 2:4], 0.0, atol=1e-12)
    assert set(np.array(res.phases)[rot][1:]) == {"rotation"}
    w = float(sol.rotation_rate)
    np.testing.assert_array_equal(res.controls[rot, 0], -w * GAME.half_axle)
    np.testing.assert_array_equal(res.controls[rot, 1], w * GAME.half_axle)
    trans = res.times > res.switch_times[0]
    assert np.all(res.controls[trans, 0] == res.controls[trans, 1])
    assert np.all(np.abs(res.controls[trans, 0]) == GAME.evader_speed)


def test_ode_path_matches_value():
    """Optimal strategies as plain callables take the continuous path; still within 1e-6 s."""
    ev, pu = OptimalEvader(GAME), OptimalPursuer(GAME)
    for x, y in [(1.2, 0.5), (0.3, 1.0), (0.2, -0.3), (-1.5, 0.05)]:
        res = simulate(GAME, world_state(GAME, x, y), evader=lambda t, s: ev(t, s),
                       pursuer=lambda t, s: pu(t, s), samples=20)
        assert res.method == "continuous"
        assert abs(res.escape_time - float(GAME.value(x, y))) <= 1e-6


# Sampled data: |error| <= C * T with C = 0.5 (measured over 40 random states of the
# paper game for T = 0.1 ... 0.003 s: max |error| / T = 0.044, decreasing with T).
SAMPLED_C = 0.5


@pytest.mark.parametrize("period", [0.1, 0.03, 0.01])
def test_sampled_error_is_order_period(period):
    rng = np.random.default_rng(7)
    for _ in range(5):
        x, y = inside(GAME, np.sqrt(rng.uniform(0.05, 0.95)), rng.uniform(0, 2 * np.pi))
        res = simulate(GAME, world_state(GAME, x, y), control_period=period, samples=10)
        assert res.method == "sampled"
        assert abs(res.escape_time - float(GAME.value(x, y))) <= SAMPLED_C * period


# --------------------------------------------------------------------- escape rule
def test_escape_located_exactly_not_on_a_step():
    res = simulate(GAME, world_state(GAME, 0.3, 1.0), evader="straight", pursuer="stationary",
                   control_period=0.25)
    # stationary centre at distance d, evader backs away along its axis at V_r
    d = np.hypot(0.3, 1.0)
    x, y = 0.3, 1.0
    t_exact = -y + np.sqrt(RD**2 - x * x)  # y + t = sqrt(rd² - x²)
    assert res.escape_time == pytest.approx(t_exact, abs=1e-9)
    assert d < RD


def test_start_on_non_usable_part_is_not_an_escape():
    """On the circle at s = π/2 (not usable, eq. 7) the game goes on; the escape comes
    later, on the usable part."""
    res = simulate(GAME, world_state(GAME, RD, 0.0), evader="straight", pursuer="chase")
    assert res.escape_time is not None and res.escape_time > 0.1
    assert res.escape_on_usable_part
    x, y = res.reduced[-1]
    assert abs(y) / RD > GAME.rho_v


def test_start_outside_has_escaped():
    res = simulate(GAME, world_state(GAME, 3.0, 0.0))
    assert res.escape_time == 0.0
    assert res.times.size == 1


# --------------------------------------------------------------------- result object
def test_result_contents_and_export(tmp_path):
    res = simulate(GAME, world_state(GAME, 1.2, 0.5), samples=50)
    assert isinstance(res, SimulationResult)
    n = res.times.size
    assert res.states.shape == (n, 5) and res.reduced.shape == (n, 2)
    assert res.controls.shape == (n, 4) and len(res.phases) == n
    assert np.all(np.diff(res.times) > 0)
    assert res.times[-1] == res.escape_time
    assert np.all(np.isin(res.switch_times, res.times))
    res.to_csv(tmp_path / "a.csv")
    lines = [ln for ln in (tmp_path / "a.csv").read_text().splitlines() if ln[:1] != "#"]
    assert lines[0].split(",")[0] == "t" and len(lines) == n + 1
    res.to_json(tmp_path / "a.json")
    d = json.loads((tmp_path / "a.json").read_text())
    assert d["escape_time"] == res.escape_time and len(d["times"]) == n
    assert d == json.loads(json.dumps(res.to_dict()))


def test_clipping_of_controls():
    res = simulate(GAME, world_state(GAME, 0.3, 1.0), evader=lambda t, s: (-5.0, -5.0),
                   pursuer=lambda t, s: (9.0, 0.0), samples=5)
    assert np.all(np.abs(res.controls[:, :2]) <= GAME.evader_speed)
    assert np.all(res.controls[:, 2] <= GAME.pursuer_speed)


# --------------------------------------------------------------------- validation
@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"initial_state": (1, 2, 3)}, "initial_state"),
        ({"initial_state": (1, 2, 3, 4, np.nan)}, "initial_state"),
        ({"max_time": -1.0}, "max_time"),
        ({"max_time": np.inf}, "max_time"),
        ({"control_period": 0.0}, "control_period"),
        ({"evader": "teleport"}, "optimal, flee, straight"),
        ({"pursuer": "ambush"}, "optimal, chase, stationary"),
        ({"samples": 1}, "samples"),
    ],
)
def test_invalid_arguments(kwargs, match):
    args = {"initial_state": world_state(GAME, 0.3, 1.0)} | kwargs
    with pytest.raises(ValueError, match=match):
        simulate(GAME, **args)


def test_nan_control_names_strategy_and_time():
    def bad(t, s):
        return (np.nan, 0.0) if t > 0.5 else (1.0, 1.0)

    bad.name = "badbot"
    with pytest.raises(ValueError, match=r"badbot.*NaN.*t = "):
        simulate(GAME, world_state(GAME, 0.3, -0.5), evader=bad, pursuer="stationary",
                 control_period=0.1)


def test_a_turn_in_place_against_a_pursuer_at_rest_is_sampled_exactly():
    """The optimal robot turns in place, then drives, against a pursuer at rest, in continuous
    time: Lawson's step integrates the turn exactly in a few steps of up to 2 rad, and the
    samples inside those steps (interpolated in the step's turning frame) keep the pursuer and
    the robot where they are and the heading on its line, to rounding."""
    x, y = 1.2, 0.5
    s0 = world_state(GAME, x, y)
    res = simulate(GAME, s0, "optimal", "stationary", samples=400)
    assert res.method == "continuous" and res.switch_times.size == 1
    rot = res.times < res.switch_times[0]
    assert rot.sum() >= 10
    np.testing.assert_allclose(res.states[rot, :4] - s0[:4], 0.0, rtol=0, atol=1e-12)
    w = (res.controls[1, 1] - res.controls[1, 0]) / (2 * GAME.half_axle)
    np.testing.assert_allclose(res.states[rot, 4], s0[4] + w * res.times[rot], rtol=0,
                               atol=1e-12)
    # the turn (a full-rate turn through at most π) and the drive: a few steps in all
    assert res.extra["steps"] <= 12, res.extra["steps"]
