"""Tests of ddr_escape.sim._dop853: the 8th-order step, its estimate and its gap test.

The order is read from the tableau (the quadrature conditions) and from steps on a smooth
closed loop (the error ratio on halving h), the turn in place against the exact rotation;
the many-play step against the one-play step, bit for bit.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from ddr_escape import Game
from ddr_escape.sim._continuous import rate, rate_one
from ddr_escape.sim._dop853 import (
    DSTIFF,
    E3,
    E5,
    NODES,
    ROWS,
    TIME_ORDER,
    WEIGHTS,
    clear_of_escape,
    clear_of_escape_one,
    combined,
    combined_one,
    dop853_step,
    dop853_step_one,
    stiffness8,
    stiffness8_one,
)
from ddr_escape.sim._dop853_dense import MONOMIAL, dense8, dense8_one
from ddr_escape.sim._turning import frame_rate

GAME = Game(1.0, 0.6, 1.0, 2.0)
TOL = np.full(5, 1e-11)


def _full(pairs, n: int = 13) -> np.ndarray:
    out = np.zeros(n)
    for j, a in pairs:
        out[j] = a
    return out


def test_the_tableau_has_order_eight_and_its_estimates_orders_five_and_three():
    c = np.array(NODES[:12])
    b = _full(WEIGHTS, 12)
    for i in range(1, 12):  # each stage's row sums to its node
        assert sum(a for _, a in ROWS[i]) == pytest.approx(NODES[i], rel=1e-13, abs=1e-16)
    for q in range(1, 9):  # the quadrature conditions of order 8
        assert b @ c ** (q - 1) == pytest.approx(1.0 / q, rel=1e-13)
    # two of the tree conditions (order 3 and 4): Σ b_i a_ij c_j = 1/6, Σ b_i c_i a_ij c_j = 1/8
    a = np.zeros((12, 12))
    for i in range(1, 12):
        a[i] = _full(ROWS[i], 12)
    assert b @ (a @ c) == pytest.approx(1 / 6, rel=1e-13)
    assert (b * c) @ (a @ c) == pytest.approx(1 / 8, rel=1e-13)
    assert b @ (a @ (a @ (a @ c))) == pytest.approx(1 / 120, rel=1e-12)
    # the embedded solutions: b - E5 of order 5, b - E3 of order 3 (and not 4)
    for e, order in ((_full(E5, 12), 5), (_full(E3, 12), 3)):
        for q in range(1, order + 1):
            assert e @ c ** (q - 1) == pytest.approx(0.0, abs=1e-13)
        assert abs(e @ c ** order) > 1e-6
    assert TIME_ORDER[-1] == 12 and sorted(TIME_ORDER) == list(range(1, 13))
    assert all(NODES[i] <= NODES[j] for i, j in zip(TIME_ORDER[:-1], TIME_ORDER[1:], strict=True))


def _loop(turning: bool):
    """A smooth closed loop: the robot's wheels and the pursuer's velocity smooth functions
    of the reduced state (turning: the robot turns fast, so that Lawson's frame is taken)."""
    base = (-0.8, 0.9) if turning else (0.7, 0.5)

    def controls_one(t, z):
        x, y, th = z[0], z[1], z[2]
        return (base[0] + 0.1 * math.sin(x), base[1] + 0.1 * math.cos(y), 0.3 + 0.1 * math.sin(th),
                th + 0.5 * math.cos(x + y))

    def controls_at(t, z):
        return np.array([controls_one(0.0, row) for row in z])

    return controls_one, controls_at


def _run(turning: bool, n: int, t_end: float) -> np.ndarray:
    one, _ = _loop(turning)
    z = [0.3, -0.4, 0.2, 0.1, -0.1]
    f = rate_one(GAME, z, one(0.0, z))
    h = t_end / n
    for s in range(n):
        z, _, _, f, _ = dop853_step_one(GAME, one, s * h, z, f, h, math.inf, TOL.tolist())
    return np.array(z)


@pytest.mark.parametrize("turning", [False, True], ids=["reduced-frame", "turning-frame"])
def test_a_fixed_step_run_is_eighth_order_on_a_smooth_closed_loop(turning):
    one, _ = _loop(turning)
    z0 = [0.3, -0.4, 0.2, 0.1, -0.1]
    assert (frame_rate(np.array([z0]), np.array([rate_one(GAME, z0, one(0.0, z0))]))[0]
            != 0.0) == turning
    # (in the turning frame the pursuer's term turns at ω0: asymptotic from 8 steps on)
    ends = [_run(turning, n, 4.0) for n in ((8, 16, 32) if turning else (4, 8, 16))]
    d1 = np.max(np.abs(ends[0] - ends[1]))
    d2 = np.max(np.abs(ends[1] - ends[2]))
    assert d2 > 1e-13  # above rounding
    assert 2 ** 7.3 < d1 / d2 < 2 ** 8.7, (d1, d2, math.log2(d1 / d2))


def test_the_estimate_shrinks_faster_than_the_fifth_order_one():
    """Hairer's combined estimate is O(h^8) once the 3rd-order term dominates."""
    one, _ = _loop(True)
    z = [0.3, -0.4, 0.2, 0.1, -0.1]
    f = rate_one(GAME, z, one(0.0, z))
    norms = []
    for h in (0.4, 0.2, 0.1):
        err = dop853_step_one(GAME, one, 0.0, z, f, h, math.inf, TOL.tolist())[1]
        norms.append(max(abs(e) for e in err) / 1e-11)
    orders = np.log2(np.array(norms[:-1]) / np.array(norms[1:]))
    assert np.all(orders > 7.0), (norms, orders)


def test_the_many_play_step_is_the_one_play_step_bit_for_bit():
    rng = np.random.default_rng(3)
    n = 6
    z0 = np.column_stack([rng.uniform(-1.5, 1.5, (n, 2)), rng.uniform(-3, 3, n),
                          rng.uniform(-2, 2, (n, 2))])
    one, at = _loop(True)
    c0 = at(None, z0)
    c0[::2, 1] = c0[::2, 0]  # half of them do not turn: the plain step
    f0 = rate(GAME, z0, c0)
    w = frame_rate(z0, f0)
    assert np.sum(w != 0.0) >= 2 and np.sum(w == 0.0) >= 2
    h = rng.uniform(0.05, 0.4, n)
    many = dop853_step(GAME, lambda t, z: at(t, z), np.zeros(n), z0, f0, h, TOL)
    for i in range(n):
        got = dop853_step_one(GAME, one, 0.0, z0[i].tolist(), f0[i].tolist(), float(h[i]),
                              math.inf, TOL.tolist())
        assert np.array_equal(many[0][i], got[0])
        assert np.array_equal(many[1][i], got[1])
        assert all(np.array_equal(a[i], b) for a, b in zip(many[2], got[2], strict=True))
        assert np.array_equal(many[3][i], got[3])
        assert np.array_equal(many[4][i], np.array(got[4]))
    assert np.array_equal(stiffness8(many[4], np.ones(5)),
                          [stiffness8_one(many[4][i].tolist(), [1.0] * 5) for i in range(n)])


def test_lawsons_step_turns_in_place_exactly():
    vr = GAME.evader_speed
    w = vr / GAME.half_axle
    held = (-vr, vr, 0.0, 0.0)
    z0 = [0.7, -1.1, 0.4, 0.2, -0.3]
    f0 = rate_one(GAME, z0, held)
    h = 2.0 / w
    z1, err, _, _, _ = dop853_step_one(GAME, lambda t, z: held, 0.0, z0, f0, h, math.inf,
                                       TOL.tolist())
    phi = w * h
    want = [z0[0] * math.cos(phi) + z0[1] * math.sin(phi),
            z0[1] * math.cos(phi) - z0[0] * math.sin(phi), z0[2] + phi, z0[3], z0[4]]
    np.testing.assert_allclose(z1, want, rtol=0, atol=2e-15)
    assert max(abs(e) for e in err) <= 1e-15


def test_the_combined_norm_is_hairers():
    e5 = np.array([[1e-11, -3e-12, 0.0, 2e-12, 0.0], [0.0] * 5, [1.0, np.nan, 0, 0, 0]])
    e3 = np.array([[4e-10, 1e-10, 0.0, 0.0, 0.0], [0.0] * 5, [1.0] * 5])
    got = combined(e5, e3, TOL)
    n5, n3 = 1.0, 40.0
    assert np.max(np.abs(got[0]) / TOL) == pytest.approx(n5 ** 2 / math.sqrt(n5 ** 2
                                                         + 0.01 * n3 ** 2), rel=1e-14)
    assert np.array_equal(got[1], e5[1]) and np.all(np.isnan(got[2]))
    for i in range(3):
        np.testing.assert_array_equal(got[i], combined_one(e5[i], e3[i], TOL))


def test_the_stiffness_estimate_is_h_lambda_on_a_linear_decay():
    lam, h = 100.0, 0.04
    z0 = np.array([1e-3, 0.0, 0.0, 0.0, 0.0])
    k = [-lam * z0]
    for i in range(1, 13):
        zi = z0 + h * sum(a * k[j] for j, a in (ROWS[i] if i < 12 else WEIGHTS))
        k.append(-lam * zi * np.array([1, 0, 0, 0, 0]))
    k = np.array(k)[None]
    assert stiffness8(k, np.ones(5))[0] == pytest.approx(lam * h, rel=1e-12)
    assert stiffness8_one(k[0].tolist(), [1.0] * 5) == pytest.approx(lam * h, rel=1e-12)
    assert {j for j, _ in DSTIFF} == {j for j, _ in WEIGHTS} | {j for j, _ in ROWS[11]}


def test_the_gap_test_proves_the_step_inside_and_is_the_same_in_floats():
    rd, speed = GAME.detection_radius, GAME.evader_speed + GAME.pursuer_speed
    rng = np.random.default_rng(1)
    z0 = np.column_stack([rng.uniform(-2.1, 2.1, (400, 2)), np.zeros((400, 3))])
    z1 = z0 + np.column_stack([rng.uniform(-0.3, 0.3, (400, 2)), np.zeros((400, 3))])
    h = rng.uniform(0.0, 0.5, 400)
    got = clear_of_escape(GAME, z0, z1, h)
    assert got.any() and not got.all()
    for i in range(400):
        assert got[i] == clear_of_escape_one(rd, speed, z0[i, 0], z0[i, 1], z1[i, 0],
                                             z1[i, 1], h[i])
        if got[i]:  # a path at speed V_r + V_d from p0 to p1 in h cannot reach r_d
            assert (rd - math.hypot(z0[i, 0], z0[i, 1])) + (rd - math.hypot(z1[i, 0], z1[i, 1])) \
                > speed * h[i]


def _extended(turning: bool, h: float):
    one, at = _loop(turning)
    z = [0.3, -0.4, 0.2, 0.1, -0.1]
    f = rate_one(GAME, z, one(0.0, z))
    z1, _, _, f1, k = dop853_step_one(GAME, one, 0.0, z, f, h, math.inf, TOL.tolist())
    w = frame_rate(np.array([z]), np.array([f]))
    q = dense8(GAME, at, np.zeros(1), np.array([z]), np.array([h]), np.array([k]), w)
    return np.array([z]), np.array(z1), np.array(f1), q, w


@pytest.mark.parametrize("turning", [False, True], ids=["reduced-frame", "turning-frame"])
def test_the_continuous_extension_meets_the_ends_and_is_of_order_seven(turning):
    from ddr_escape.sim._continuous import dense_poly

    h = 0.3
    z0, z1, f1, q, w = _extended(turning, h)
    hh = np.array([h])
    assert np.array_equal(dense_poly(z0, q, hh, np.zeros(1), w), z0)
    np.testing.assert_allclose(dense_poly(z0, q, hh, np.ones(1), w)[0], z1, rtol=0, atol=1e-15)
    # against a fine fixed-step run to θ h: the local error O(h^8) on halving h
    errors = []
    for h in (0.4, 0.2):
        z0, _, _, q, w = _extended(turning, h)
        fine = _run(turning, 64, 0.5 * h)
        got = dense_poly(z0, q, np.array([h]), np.full(1, 0.5), w)[0]
        errors.append(np.max(np.abs(got - fine)))
    assert errors[1] < 1e-11 and errors[0] / errors[1] > 2 ** 6.5, errors
    # the many-step extension (numpy, two rows) is the one-step one in floats
    one, at = _loop(turning)
    z = [0.3, -0.4, 0.2, 0.1, -0.1]
    f = rate_one(GAME, z, one(0.0, z))
    k = dop853_step_one(GAME, one, 0.0, z, f, 0.2, math.inf, TOL.tolist())[4]
    two = dense8(GAME, at, np.zeros(2), np.array([z, z]), np.full(2, 0.2), np.array([k, k]),
                 np.repeat(w, 2))
    assert np.array_equal(np.array(dense8_one(GAME, one, 0.0, z, 0.2, k, float(w[0]),
                                              math.inf)), two[1])


def test_the_nested_form_is_the_monomial_form():
    rng = np.random.default_rng(2)
    f = rng.normal(size=7)
    for th in (0.0, 0.3, 0.77, 1.0):
        nested = 0.0
        for i in range(6, -1, -1):
            nested = (f[i] + nested) * (th if i % 2 == 0 else 1 - th)
        mono = sum((MONOMIAL @ f)[j] * th ** (j + 1) for j in range(7))
        assert mono == pytest.approx(nested, rel=1e-13, abs=1e-15)


def test_the_choice_of_step_is_the_same_rule_on_floats_and_arrays():
    """next_mode (one play) and next_modes (many) agree on every case; the cases read as
    the rule: a jump or a rejection of the 8th-order step hands the next trial(s) to 5(4),
    a cut and easy 8th-order step too, and 5(4) counts down unless cut or easy."""
    from itertools import product

    from ddr_escape.sim._dop853 import EASY_5, EASY_8, FALLBACK, next_mode, next_modes

    cases = list(product([0, 1, 2], [False, True], [False, True], [False, True],
                         [0.5 * EASY_8, 0.5 * EASY_5, 0.5, 2.0], [False, True]))
    cases = [c for c in cases if c[3] == (c[4] <= 1.0)]  # ok is the error test
    arrays = [np.array(v) for v in zip(*cases, strict=True)]
    many = next_modes(*arrays)
    assert [next_mode(*c) for c in cases] == many.tolist()
    assert next_mode(0, True, True, True, 0.5, False) == 1
    assert next_mode(0, True, False, False, 2.0, False) == FALLBACK
    assert next_mode(0, True, False, True, 0.5 * EASY_8, True) == 1
    assert next_mode(0, True, False, True, 0.5 * EASY_8, False) == 0  # growth, not the caps
    assert next_mode(2, False, False, True, 0.5, False) == 1
    assert next_mode(1, False, False, True, 0.5, False) == 0
    assert next_mode(1, False, False, True, 0.5, True) == 1
    assert next_mode(1, False, False, False, 2.0, False) == 1
