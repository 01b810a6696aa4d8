"""The robot's controllers: world poses in, commands out; side memory; the hold; noisy plays."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from ddr_escape import EvaderController, Game, PursuerController, simulate
from ddr_escape.model._dynamics import propagate
from ddr_escape.model._frames import realistic_to_reduced, reduced_to_realistic
from ddr_escape.sim._controllers import twist_from_poses, yaw_from_quaternion
from ddr_escape.solution._feedback import realistic_feedback

GAME = Game.paper()


def _world(x: float, y: float, theta: float = math.pi / 2):
    """A realistic state whose reduced state is (x, y), the robot at the origin."""
    xp, yp = reduced_to_realistic(x, y, 0.0, 0.0, theta)
    return (float(xp), float(yp), 0.0, 0.0, theta)


class Noisy:
    """A strategy that sees the state through Gaussian noise (m and rad)."""

    def __init__(self, inner, sigma: float, seed: int) -> None:
        self.inner, self.sigma = inner, sigma
        self.rng = np.random.default_rng(seed)
        self.name = inner.name

    def __call__(self, t, state):
        return self.inner(t, np.asarray(state, float) + self.rng.normal(0.0, self.sigma, 5))


@settings(max_examples=60, deadline=None)
@given(
    st.floats(-1.9, 1.9), st.floats(0.05, 1.9), st.floats(-3.0, 3.0),
    st.sampled_from([1.0, -1.0]),
)
def test_continuous_commands_are_the_optimal_feedback(x, y, theta, sign):
    y = sign * y  # off the dispersal axis, where the memory plays no part
    state = _world(x, y, theta)
    u1, u2, vp, psi = realistic_feedback(GAME, *state)
    ev, pu = EvaderController(GAME), PursuerController(GAME)
    assert ev.wheels(state[:2], state[2:]) == (float(u1), float(u2))
    v, omega = ev.twist(state[:2], state[2:])
    assert v == pytest.approx((u1 + u2) / 2, abs=1e-15)
    assert omega == pytest.approx((u2 - u1) / (2 * GAME.half_axle), abs=1e-15)
    vx, vy = pu.velocity(state[:2], state[2:])
    assert math.hypot(vx, vy) == pytest.approx(GAME.pursuer_speed, rel=1e-12)
    gap = (math.atan2(vy, vx) - float(psi) + math.pi) % (2 * math.pi) - math.pi
    assert abs(gap) <= 1e-12


def test_side_memory_stops_chatter_across_the_axis_and_reset_forgets():
    noise = [0.004, -0.004, 0.003, -0.009, 0.001, -0.002]  # all within the 0.02 m band
    memory, plain = EvaderController(GAME), EvaderController(GAME, hysteresis=0.0)
    with_memory = {memory.wheels(_world(1.5, e)[:2], (0, 0, math.pi / 2)) for e in noise}
    without = {plain.wheels(_world(1.5, e)[:2], (0, 0, math.pi / 2)) for e in noise}
    assert len(with_memory) == 1 and memory.side == "upper"
    assert len(without) == 2  # the plain feedback turns one way, then the other
    # beyond the band the side switches; reset() forgets it
    memory.wheels(_world(1.5, -0.05)[:2], (0, 0, math.pi / 2))
    assert memory.side == "lower"
    memory.reset()
    assert memory.side is None
    memory.wheels(_world(1.5, 0.001)[:2], (0, 0, math.pi / 2))
    assert memory.side == "upper"
    # the pursuer's heading stays on one side too (it varies only with the state)
    for hysteresis, most in ((None, 0.01), (0.0, 0.5)):
        pursuer = PursuerController(GAME, hysteresis=hysteresis)
        vel = [pursuer.velocity(_world(1.5, e)[:2], (0, 0, math.pi / 2)) for e in noise]
        spread = np.ptp([math.atan2(vy, vx) for vx, vy in vel])
        assert (spread < most) == (hysteresis is None)


def _rotation_states(n: int, seed: int = 0):
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < n:
        x, y = rng.uniform(-1.95, 1.95, 2)
        if math.hypot(x, y) < 1.95 and float(GAME.solve(x, y).rotation_time) > 0:
            out.append((float(x), float(y)))
    return out


def test_held_command_turns_exactly_to_the_switch_heading():
    # a state whose remaining rotation is shorter than the period
    T = 0.2
    for x, y in _rotation_states(200, seed=3):
        sol = GAME.solve(x, y)
        tau = float(sol.rotation_time)
        if tau < T:
            break
    else:  # pragma: no cover - the seed gives one
        pytest.fail("no state with a short rotation")
    state = _world(x, y)
    u1, u2 = EvaderController(GAME, T).wheels(state[:2], state[2:])
    after = propagate(GAME, state, (u1, u2, 0.0, 0.0), T)
    turned = after[4] - state[4]
    assert turned == pytest.approx(float(sol.rotation_rate) * tau, rel=1e-12)
    assert max(abs(u1), abs(u2)) <= GAME.evader_speed * (1 + 1e-15)
    # the path length over the period is that of the continuous play, V_r (T - tau)
    assert abs(u1 + u2) / 2 * T == pytest.approx(GAME.evader_speed * (T - tau), rel=1e-12)


@settings(max_examples=80, deadline=None,
          suppress_health_check=[HealthCheck.filter_too_much, HealthCheck.too_slow])
@given(st.floats(-1.95, 1.95), st.floats(-1.95, 1.95), st.floats(0.01, 1.0),
       st.sampled_from([Game.paper(), Game(2.0, 0.5, 0.3, 3.0), Game.from_ratios(0.9, 20.0)]))
def test_period_average_matches_the_continuous_play_to_second_order(x, y, T, game):
    """The claim of docs/controllers.md: same heading and path length, position gap bounded."""
    state = _world(x * game.detection_radius / 2, y * game.detection_radius / 2)
    sol = game.solve(*(float(v) for v in realistic_to_reduced(*state)))  # what the robot sees
    tau = float(sol.rotation_time)
    assume(0 < tau < T and int(sol.region) != 0)  # a switch inside the period
    u1, u2 = EvaderController(game, T).wheels(state[:2], state[2:])
    vr, b, w = game.evader_speed, game.half_axle, float(sol.rotation_rate)
    assert max(abs(u1), abs(u2)) <= vr * (1 + 1e-14)
    held = propagate(game, state, (u1, u2, 0.0, 0.0), T)
    turned = propagate(game, state, (-w * b, w * b, 0.0, 0.0), tau)
    u_t = -math.copysign(vr, math.cos(float(sol.terminal_angle)))
    continuous = propagate(game, turned, (u_t, u_t, 0.0, 0.0), T - tau)
    gap = (held[4] - continuous[4] + math.pi) % (2 * math.pi) - math.pi
    assert abs(gap) <= 1e-12 * (1 + abs(w * T))
    assert math.hypot(*(held[2:4] - continuous[2:4])) <= (
        vr * (T - tau) * abs(w) * tau / 2 * (1 + 1e-9) + 1e-12 * vr * T)
    assert math.hypot(*(held[2:4] - continuous[2:4])) <= vr**2 * T**2 / (8 * b) * (1 + 1e-9)


def _hold_bound(T: float) -> float:
    """The stated hold bound: 2 V_r^2 T^2 / (8 b (V_r - V_d)) (docs/controllers.md)."""
    g = GAME
    return 2 * g.evader_speed**2 * T**2 / (8 * g.half_axle * (g.evader_speed - g.pursuer_speed))


@pytest.mark.slow
def test_averaged_hold_beats_holding_the_feedback():
    states = _rotation_states(20)
    for T in (0.2, 0.1, 0.05):
        averaged, held = [], []
        for x, y in states:
            v = float(GAME.value(x, y))
            s0 = _world(x, y)
            averaged.append(simulate(GAME, s0, EvaderController(GAME, T), "optimal",
                                     control_period=T).escape_time - v)
            held.append(simulate(GAME, s0, "optimal", "optimal", control_period=T).escape_time - v)
        averaged, held = np.array(averaged), np.array(held)
        assert averaged.max() <= _hold_bound(T)
        assert averaged.mean() < 0.5 * held.mean()
        assert held.max() > _hold_bound(T)  # the plain hold breaks the bound


SIGMA = 0.005  # m and rad: the measurement noise of the noisy plays
NOISY_STATES = [(1.5, 0.0), (1.0, 0.5), (0.3, -1.2), (-1.2, 0.9), (0.2, 0.1), (1.7, 0.3)]


def _noise_term(ctrl) -> float:
    """(hysteresis + 3 sigma (1 + r_d)) / (V_r - V_d): a wrong side held through the band."""
    g = GAME
    return (ctrl.hysteresis + 3 * SIGMA * (1 + g.detection_radius)) / (
        g.evader_speed - g.pursuer_speed
    )


@pytest.mark.parametrize("T", [0.01, 0.1])
def test_noisy_evader_controller_escapes_within_the_bound(T):
    for k, (x, y) in enumerate(NOISY_STATES):
        v = float(GAME.value(x, y))
        ctrl = EvaderController(GAME, T)
        res = simulate(GAME, _world(x, y), Noisy(ctrl, SIGMA, k), "optimal", control_period=T)
        assert res.escaped
        # the optimal pursuer holds its command too, which may only help the evader a little
        assert res.escape_time <= v + _hold_bound(T) + _noise_term(ctrl)
        assert res.escape_time >= v - 1.5 * T


@pytest.mark.parametrize("T", [0.01, 0.1])
def test_noisy_pursuer_controller_delays_within_the_bound(T):
    for k, (x, y) in enumerate(NOISY_STATES):
        v = float(GAME.value(x, y))
        ctrl = PursuerController(GAME, T)
        evader = EvaderController(GAME, T)  # the optimal opponent under the hold
        res = simulate(GAME, _world(x, y), evader, Noisy(ctrl, SIGMA, k), control_period=T)
        assert res.escaped
        assert res.escape_time <= v + _hold_bound(T) + 1e-9
        # on the dispersal axis the pursuer guesses the evader's side: a wrong guess costs
        # at most the band and one and a half periods of hold
        assert res.escape_time >= v - 1.5 * T - _noise_term(ctrl)


def test_twist_from_pose_fields():
    ctrl = EvaderController(GAME)
    theta = 1.2
    quat = (0.0, 0.0, math.sin(theta / 2), math.cos(theta / 2))
    assert yaw_from_quaternion(*quat) == pytest.approx(theta, abs=1e-15)
    got = twist_from_poses(ctrl, (1.0, 0.5, 0.0), (0.0, 0.0, 0.0), quat)
    assert got == EvaderController(GAME).twist((1.0, 0.5), (0.0, 0.0, theta))
    with pytest.raises(ValueError, match="quaternion"):
        yaw_from_quaternion(0, 0, 0, 0)


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (lambda: EvaderController(GAME).wheels((1.0,), (0, 0, 0)), "pursuer_xy"),
        (lambda: EvaderController(GAME).wheels((1.0, 2.0), (0, 0, math.nan)), "evader_pose"),
        (lambda: EvaderController(GAME).wheels("12", (0, 0, 0)), "pursuer_xy"),
        (lambda: EvaderController(GAME, control_period=0), "control_period"),
        (lambda: PursuerController(GAME, hysteresis=-1), "hysteresis"),
        (lambda: PursuerController(GAME, dispersal="left"), "dispersal"),
    ],
)
def test_bad_input_names_the_parameter(call, match):
    with pytest.raises(ValueError, match=match):
        call()
