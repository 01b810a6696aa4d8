"""Tests of ddr_escape.sim._continuous: the Dormand-Prince step and its continuous extension.

The reference is the exact motion under held controls (:func:`ddr_escape.sim.propagate_many`,
arcs and lines in closed form), an independent computation of the same flow.
"""

from __future__ import annotations

import numpy as np
import pytest

from ddr_escape import Game
from ddr_escape.sim._arcs import propagate_many
from ddr_escape.sim._continuous import (
    dense,
    dense_coefficients,
    dense_rate,
    rate,
    realistic_rows,
    reduced_coordinates,
    rk_step,
)
from ddr_escape.sim._turning import frame_rate

GAME = Game(1.0, 0.6, 1.0, 2.0)
STATE = np.array([[0.4, 1.1, 0.1, -0.2, 0.7]])  # realistic (x_p, y_p, x_e, y_e, θ_e)
HELD = np.array([[0.3, 1.0, 0.5, 2.0]])  # an arc of the robot, the pursuer on a line
# a tight arc, the pursuer slow: (x, y) moves more slowly in the frame turning with the
# robot, which Lawson's step takes (frame_rate); HELD's steps are in the reduced frame
TIGHT = np.array([[-0.5, 1.0, 0.2, 1.0]])
ARCS = pytest.mark.parametrize("held", [HELD, TIGHT], ids=["reduced-frame", "turning-frame"])


def _step(h: float, held: np.ndarray = HELD):
    z0 = reduced_coordinates(STATE)
    controls = lambda t, z: np.repeat(held, z.shape[0], axis=0)  # noqa: E731
    f0 = rate(GAME, z0, held)
    z1, _, _, f1, k = rk_step(GAME, controls, np.zeros(1), z0, f0, np.array([h]))
    return z0, z1, f1, k


def _frame(held: np.ndarray = HELD) -> np.ndarray:
    z0 = reduced_coordinates(STATE)
    return frame_rate(z0, rate(GAME, z0, held))


def _exact(t: float, held: np.ndarray = HELD) -> np.ndarray:
    return reduced_coordinates(propagate_many(GAME, STATE, held, np.array([t])))


def test_the_two_arcs_are_stepped_in_the_two_frames():
    assert _frame(HELD)[0] == 0.0
    assert _frame(TIGHT)[0] == rate(GAME, reduced_coordinates(STATE), TIGHT)[0, 2] != 0.0


@ARCS
def test_the_extension_meets_the_step_at_both_ends(held):
    z0, z1, f1, k = _step(0.3, held)
    w = _frame(held)
    assert np.array_equal(dense(z0, k, np.array([0.3]), np.zeros(1), w), z0)
    np.testing.assert_allclose(dense(z0, k, np.array([0.3]), np.ones(1), w), z1, rtol=0,
                               atol=1e-15)
    f0 = rate(GAME, z0, held)
    hh = np.array([0.3])
    np.testing.assert_allclose(dense_rate(z0, k, hh, np.zeros(1), w), f0, rtol=0, atol=1e-15)
    np.testing.assert_allclose(dense_rate(z0, k, hh, np.ones(1), w), f1, rtol=0, atol=1e-14)


@ARCS
@pytest.mark.parametrize("theta", [0.25, 0.5, 0.9])
def test_the_extension_is_fourth_order_against_the_exact_arc(theta, held):
    errors = []
    for h in (0.4, 0.2, 0.1):
        z0, _, _, k = _step(h, held)
        got = dense(z0, k, np.array([h]), np.array([theta]), _frame(held))
        errors.append(float(np.max(np.abs(got - _exact(theta * h, held)))))
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(orders > 4.5), (errors, orders)  # local error O(h^5)
    assert errors[-1] < 1e-9


@ARCS
def test_the_extension_rate_is_the_flow_rate(held):
    h = 0.1
    z0, _, _, k = _step(h, held)
    for theta in (0.3, 0.7):
        z = dense(z0, k, np.array([h]), np.array([theta]), _frame(held))
        np.testing.assert_allclose(dense_rate(z0, k, np.array([h]), np.array([theta]),
                                              _frame(held)), rate(GAME, z, held), rtol=0,
                                   atol=1e-7)


def test_realistic_and_reduced_coordinates_are_inverse():
    z = reduced_coordinates(STATE)
    np.testing.assert_allclose(realistic_rows(z), STATE, rtol=0, atol=1e-15)


def test_the_escape_located_on_the_extension_is_the_exact_one():
    from ddr_escape.sim._arcs import escape_many
    from ddr_escape.sim._events import escape_in_step

    rng = np.random.default_rng(3)
    n = 64
    r = 2.0 - rng.uniform(0.001, 0.04, n)  # just inside r_d = 2
    a = rng.uniform(0, 2 * np.pi, n)
    states = np.column_stack([r * np.sin(a), r * np.cos(a), np.zeros(n), np.zeros(n),
                              np.full(n, 0.5 * np.pi)])  # pursuer at reduced (x, y) = r(sin, cos)
    states[:, :2] = -states[:, :2]  # the robot at the origin, the centre opposite
    held = np.column_stack([np.ones(n), rng.uniform(0.4, 1.0, n), rng.uniform(0, 0.6, n),
                            rng.uniform(0, 2 * np.pi, n)])
    h = np.full(n, 0.05)  # a step the engine would take (its error estimate within RTOL)
    z0 = reduced_coordinates(states)
    f0 = rate(GAME, z0, held)
    z1, _, _, _, k = rk_step(GAME, lambda t, z: held, np.zeros(n), z0, f0, h)
    w = frame_rate(z0, f0)
    assert 0 < np.sum(w != 0.0) < n  # steps in both frames
    dt, zesc = escape_in_step(GAME, np.zeros(n), z0, z1, dense_coefficients(k), h, w)
    exact = escape_many(GAME, states, held, h)
    both = ~np.isnan(exact)
    assert both.sum() > n // 4 and np.array_equal(np.isnan(dt), np.isnan(exact))
    np.testing.assert_allclose(dt[both], exact[both], rtol=0, atol=1e-10)
    # the state at the escape is the actual one (turned out of the step's turning frame)
    at = reduced_coordinates(propagate_many(GAME, states[both], held[both], dt[both]))
    np.testing.assert_allclose(zesc[both], at, rtol=0, atol=1e-10)


# --------------------------------------------------------------- Lawson's step (ω0 = f0[2])
def _turn_in_place(n: int = 4):
    """Reduced starts (n, 5), the controls of a turn in place at full rate against a
    pursuer at rest (n, 4), and the exact motion z(t) of that play."""
    rng = np.random.default_rng(11)
    z0 = np.column_stack([rng.uniform(-1.5, 1.5, (n, 2)), rng.uniform(-3, 3, n),
                          rng.uniform(-2, 2, (n, 2))])
    vr = GAME.evader_speed
    held = np.tile([-vr, vr, 0.0, 0.0], (n, 1))  # ω = V_r / b, v = 0
    w = vr / GAME.half_axle

    def exact(t: np.ndarray) -> np.ndarray:
        phi = w * t
        out = z0.copy()
        out[:, 0] = z0[:, 0] * np.cos(phi) + z0[:, 1] * np.sin(phi)
        out[:, 1] = z0[:, 1] * np.cos(phi) - z0[:, 0] * np.sin(phi)
        out[:, 2] = z0[:, 2] + phi
        return out

    return z0, held, w, exact


@pytest.mark.parametrize("turn", [0.01, 0.3, 1.0, 2.0])
def test_lawsons_step_turns_in_place_exactly_in_one_step(turn):
    """A turn in place against a pursuer at rest is the rotation the step's frame turns
    by: one step of any length up to MAX_TURN is exact to rounding, with a zero error
    estimate (so the step control takes the longest step the caps allow)."""
    from ddr_escape.sim._continuous import MAX_TURN, rk_step_one

    assert turn <= MAX_TURN
    z0, held, w, exact = _turn_in_place()
    n = z0.shape[0]
    h = np.full(n, turn / w)
    f0 = rate(GAME, z0, held)
    w0 = frame_rate(z0, f0)
    assert np.all(w0 == w)  # (x, y) is at rest in the turning frame: that frame is chosen
    z1, err, _, f1, k = rk_step(GAME, lambda t, z: held, np.zeros(n), z0, f0, h)
    np.testing.assert_allclose(z1, exact(h), rtol=0, atol=4e-16 * 4)
    assert np.max(np.abs(err)) <= 1e-15 * turn
    np.testing.assert_allclose(f1, rate(GAME, exact(h), held), rtol=0, atol=1e-15)
    # the extension inside the step is the rotation too, its rate the field's
    for theta in (0.2, 0.5, 0.9):
        th = np.full(n, theta)
        np.testing.assert_allclose(dense(z0, k, h, th, w0), exact(theta * h), rtol=0,
                                   atol=2e-15)
        np.testing.assert_allclose(dense_rate(z0, k, h, th, w0),
                                   rate(GAME, exact(theta * h), held), rtol=0, atol=2e-15)
    # the one-play step, in floats, is the same motion
    for i in range(n):
        z1i, erri, _, _, _ = rk_step_one(GAME, lambda t, z, i=i: tuple(held[i]), 0.0,
                                         z0[i].tolist(), f0[i].tolist(), float(h[i]),
                                         np.inf)
        np.testing.assert_allclose(z1i, exact(h)[i], rtol=0, atol=4e-16 * 4)
        assert max(abs(e) for e in erri) <= 1e-15 * turn


def _plain_dormand_prince(game, controls, z, f0, h):
    """The Dormand-Prince step without a turning frame, written from the tableau in the
    order of operations of rk_step before Lawson's step (the reference for ω0 = 0)."""
    from ddr_escape.sim import _continuous as continuous

    k = [f0]
    for i in range(1, 7):
        zi = z.copy()
        for j, a in enumerate(continuous._A[i]):
            if a != 0.0:
                zi += (h * a)[:, None] * k[j]
        k.append(rate(game, zi, controls))
        if i == 6:
            z_new = zi
    err = h[:, None] * sum(e * kk for e, kk in zip(continuous._E, k, strict=True) if e != 0.0)
    return z_new, err, k[6], np.stack(k, axis=1)


def test_a_step_that_starts_without_turning_is_the_plain_step_bit_for_bit():
    """ω0 = 0 (wheels at equal speeds at the step's start): Q is the identity and the step
    is the plain Dormand-Prince step, the same bits, alone or among turning plays."""
    from ddr_escape.sim._continuous import rk_step_one

    rng = np.random.default_rng(5)
    n = 6
    z0 = np.column_stack([rng.uniform(-1.5, 1.5, (n, 2)), rng.uniform(-3, 3, n),
                          rng.uniform(-2, 2, (n, 2))])
    u = rng.uniform(-1, 1, n)
    straight = np.column_stack([u, u, rng.uniform(0, 0.6, n), rng.uniform(0, 6, n)])
    h = rng.uniform(0.01, 0.3, n)
    f0 = rate(GAME, z0, straight)
    assert np.all(f0[:, 2] == 0.0)
    want = _plain_dormand_prince(GAME, straight, z0, f0, h)
    got = rk_step(GAME, lambda t, z: straight, np.zeros(n), z0, f0, h)
    for a, b in zip(want, (got[0], got[1], got[3], got[4]), strict=True):
        assert np.array_equal(a, b)
    # among plays that turn (Lawson's step on those rows only)
    turning = straight.copy()
    turning[::2, 1] += 0.3
    f_mix = rate(GAME, z0, turning)
    mixed = rk_step(GAME, lambda t, z: turning, np.zeros(n), z0, f_mix, h)
    for a, b in zip(want, (mixed[0], mixed[1], mixed[3], mixed[4]), strict=True):
        assert np.array_equal(a[1::2], b[1::2])
    assert not np.array_equal(want[0][::2], mixed[0][::2])
    # the one-play step: its own order of operations, unchanged where ω0 = 0
    from ddr_escape.sim._continuous import _NONZERO, _NONZERO_E, _combine, rate_one

    for i in range(n):
        zi0, fi0, hi = z0[i].tolist(), f0[i].tolist(), float(h[i])
        k = [fi0]
        zi = zi0
        for s in range(1, 7):
            a = _combine(_NONZERO[s], k)
            zi = [zi0[c] + hi * a[c] for c in range(5)]
            k.append(rate_one(GAME, zi, tuple(straight[i])))
        one = rk_step_one(GAME, lambda t, z, i=i: tuple(straight[i]), 0.0, zi0, fi0, hi,
                          np.inf)
        assert one[0] == zi and one[3] == k[6] and one[4] == k
        assert one[1] == [hi * e for e in _combine(_NONZERO_E, k)]


def test_the_stiffness_estimate_is_h_lambda_on_a_linear_decay():
    """On a linear decay z' = -λ (z - z*) (the flee's heading error, here in x alone) the
    estimate from stages 6 and 7 is h λ exactly: their difference is J times theirs."""
    from ddr_escape.sim._stiff import stiffness, stiffness_one

    lam, h = 100.0, 0.03
    scale = np.ones(5)
    z0 = np.array([[1e-3, 0.0, 0.0, 0.0, 0.0]])

    def field(z):
        out = np.zeros_like(z)
        out[:, 0] = -lam * z[:, 0]
        return out

    # the stage rates of a Dormand-Prince step of the linear field, built from its tableau
    from ddr_escape.sim import _continuous as continuous

    k = [field(z0)]
    for i in range(1, 7):
        zi = z0 + h * sum(a * k[j] for j, a in enumerate(continuous._A[i]))
        k.append(field(zi))
    k = np.stack(k, axis=1)
    assert stiffness(k, scale)[0] == pytest.approx(lam * h, rel=1e-12)
    assert stiffness_one(k[0].tolist(), scale.tolist()) == pytest.approx(lam * h, rel=1e-12)
