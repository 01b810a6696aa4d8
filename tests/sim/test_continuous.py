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

GAME = Game(1.0, 0.6, 1.0, 2.0)
STATE = np.array([[0.4, 1.1, 0.1, -0.2, 0.7]])  # realistic (x_p, y_p, x_e, y_e, θ_e)
HELD = np.array([[0.3, 1.0, 0.5, 2.0]])  # an arc of the robot, the pursuer on a line


def _step(h: float):
    z0 = reduced_coordinates(STATE)
    controls = lambda t, z: np.repeat(HELD, z.shape[0], axis=0)  # noqa: E731
    f0 = rate(GAME, z0, HELD)
    z1, _, _, f1, k = rk_step(GAME, controls, np.zeros(1), z0, f0, np.array([h]))
    return z0, z1, f1, k


def _exact(t: float) -> np.ndarray:
    return reduced_coordinates(propagate_many(GAME, STATE, HELD, np.array([t])))


def test_the_extension_meets_the_step_at_both_ends():
    z0, z1, f1, k = _step(0.3)
    assert np.array_equal(dense(z0, k, np.array([0.3]), np.zeros(1)), z0)
    np.testing.assert_allclose(dense(z0, k, np.array([0.3]), np.ones(1)), z1, rtol=0,
                               atol=1e-15)
    f0 = rate(GAME, z0, HELD)
    hh = np.array([0.3])
    np.testing.assert_allclose(dense_rate(z0, k, hh, np.zeros(1)), f0, rtol=0, atol=1e-15)
    np.testing.assert_allclose(dense_rate(z0, k, hh, np.ones(1)), f1, rtol=0, atol=1e-14)


@pytest.mark.parametrize("theta", [0.25, 0.5, 0.9])
def test_the_extension_is_fourth_order_against_the_exact_arc(theta):
    errors = []
    for h in (0.4, 0.2, 0.1):
        z0, _, _, k = _step(h)
        got = dense(z0, k, np.array([h]), np.array([theta]))
        errors.append(float(np.max(np.abs(got - _exact(theta * h)))))
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(orders > 4.5), (errors, orders)  # local error O(h^5)
    assert errors[-1] < 1e-9


def test_the_extension_rate_is_the_flow_rate():
    h = 0.1
    z0, _, _, k = _step(h)
    for theta in (0.3, 0.7):
        z = dense(z0, k, np.array([h]), np.array([theta]))
        np.testing.assert_allclose(dense_rate(z0, k, np.array([h]), np.array([theta])),
                                   rate(GAME, z, HELD), rtol=0, atol=1e-7)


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
    dt, _ = escape_in_step(GAME, np.zeros(n), z0, z1, dense_coefficients(k), h, f0[:, 2])
    exact = escape_many(GAME, states, held, h)
    both = ~np.isnan(exact)
    assert both.sum() > n // 4 and np.array_equal(np.isnan(dt), np.isnan(exact))
    np.testing.assert_allclose(dt[both], exact[both], rtol=0, atol=1e-10)


def test_the_stiffness_estimate_is_h_lambda_on_a_linear_decay():
    """On a linear decay z' = -λ (z - z*) (the flee's heading error, here in x alone) the
    estimate from stages 6 and 7 is h λ exactly: their difference is J times theirs."""
    from ddr_escape.sim._continuous import stiffness, stiffness_one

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
