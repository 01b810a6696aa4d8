"""Tests of ddr_escape.value: the exact value function and the optimal play at every state."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ddr_escape import Game, Region
from ddr_escape.model._hamiltonian import minmax_hamiltonian
from ddr_escape.solution import _construction as c
from ddr_escape.solution._rotation import rotation_range

from parameter_sets import GAMES

EPS = np.finfo(float).eps


def trajectory_samples(game: Game, n: int = 4000, seed: int = 0):
    """States retro_state(s, τ) on all four arcs, τ uniform up to the end of validity."""
    rng = np.random.default_rng(seed)
    a = np.arccos(game.rho_v)
    s = rng.uniform(1e-6, a * (1 - 1e-9), n)
    s = np.choose(rng.integers(0, 4, n), [s, np.pi - s, np.pi + s, 2 * np.pi - s])
    tau = rng.uniform(0, 1, n) * c.end_of_validity(game, s)
    return s, tau


def test_value_inverts_the_construction(game):
    """V(retro_state(s, τ)) = τ up to each trajectory's end of validity.

    The tolerance is 1e-9 s plus the effect of rounding the state itself: the
    state is known to ~4 eps r_d and V's gradient has norm μ(s) (eq. 15 scaled),
    which grows without bound at the boundary of the usable part.
    """
    s, tau = trajectory_samples(game)
    x, y = c.retro_state(game, s, tau)
    v = game.value(x, y)
    mu = c.costate_scale(game, s)
    tol = 1e-9 + 8 * EPS * game.detection_radius * mu + 1e-12 * tau
    err = np.abs(v - tau)
    assert np.all(err <= tol), (err.max(), s[err.argmax()], tau[err.argmax()])
    # and the solver recovers the terminal angle
    sol = game.solve(x, y)
    ok = tau > 1e-6
    assert np.allclose(np.cos(sol.terminal_angle[ok] - s[ok]), 1.0, atol=1e-12)


def test_value_at_the_origin():
    for g in GAMES.values():
        assert g.value(0.0, 0.0) == pytest.approx(
            g.detection_radius / (g.evader_speed - g.pursuer_speed), rel=1e-14
        )


def test_symmetries(game):
    rng = np.random.default_rng(3)
    r = game.detection_radius * np.sqrt(rng.uniform(0, 1, 2000))
    th = rng.uniform(0, 2 * np.pi, 2000)
    x, y = r * np.sin(th), r * np.cos(th)
    v = game.value(x, y)
    assert np.array_equal(v, game.value(-x, y))
    assert np.array_equal(v, game.value(x, -y))
    assert np.array_equal(v, game.value(-x, -y))


def test_value_is_zero_outside_and_on_the_usable_part_and_positive_elsewhere_on_the_circle(game):
    rd = game.detection_radius
    th = np.linspace(0, 2 * np.pi, 721)
    assert np.all(game.value(1.001 * rd * np.sin(th), 1.001 * rd * np.cos(th)) == 0)
    x, y = rd * np.sin(th), rd * np.cos(th)
    v = game.value(x, y)
    usable = game.in_usable_part(th)
    boundary = np.abs(np.abs(np.cos(th)) - game.rho_v) < 1e-9
    assert np.all(v[usable & ~boundary] <= 1e-12)
    if game.rho_v > 0:
        non_usable = ~usable & ~boundary
        assert np.all(v[non_usable] > 0)
        # the limit from inside
        vin = game.value((1 - 1e-10) * x, (1 - 1e-10) * y)
        assert np.allclose(v[non_usable], vin[non_usable], atol=1e-6)


def test_dense_grid_has_no_nan_and_is_nonnegative(game):
    rd = game.detection_radius
    g1 = np.linspace(-rd, rd, 401)
    X, Y = np.meshgrid(g1, g1)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        v = game.value(X, Y)
        reg = game.region(X, Y)
    assert not np.any(np.isnan(v))
    assert np.all(v >= 0)
    assert np.all(reg != Region.INVALID)
    inside = np.hypot(X, Y) < rd
    assert np.all(v[inside] > 0)


def test_isaacs_equation_with_the_exact_gradient(game):
    """min_u max_v ∇V·f + 1 = 0 at random points (the costate scaled so that H = 0)."""
    rng = np.random.default_rng(4)
    r = game.detection_radius * np.sqrt(rng.uniform(0, 1, 5000))
    th = rng.uniform(0, 2 * np.pi, 5000)
    x, y = r * np.sin(th), r * np.cos(th)
    _, gx, gy = game.value_and_gradient(x, y)
    h = minmax_hamiltonian(game, x, y, gx, gy)
    assert np.max(np.abs(h)) < 1e-7


def test_isaacs_equation_with_finite_differences(game):
    """The same with a finite-difference gradient, where V is smooth (not near a kink)."""
    rng = np.random.default_rng(5)
    rd = game.detection_radius
    r = rd * np.sqrt(rng.uniform(0, 0.95, 4000))
    th = rng.uniform(0, 2 * np.pi, 4000)
    x, y = r * np.sin(th), r * np.cos(th)
    hstep = 3e-5 * rd
    sol = game.solve(x, y)
    # smooth where all four stencil points have the same region and terminal arc
    same = np.ones_like(x, dtype=bool)
    for dx, dy in [(2 * hstep, 0), (-2 * hstep, 0), (0, 2 * hstep), (0, -2 * hstep)]:
        other = game.solve(x + dx, y + dy)
        same &= other.region == sol.region
        same &= np.cos(other.terminal_angle - sol.terminal_angle) > 1 - 1e-6
    same &= sol.region != Region.TRANSITION
    # stay a few steps away from the transition surface and the axes
    same &= (np.abs(x) > 10 * hstep) & (np.abs(y) > 10 * hstep)
    mu = c.costate_scale(game, np.where(same, sol.terminal_angle, 0.0))
    same &= mu < 50 / game.evader_speed  # far from the boundary of the usable part
    x, y = x[same], y[same]
    assert x.size > 1000
    def diff(dx, dy):  # fourth-order central difference
        v = [game.value(x + k * dx, y + k * dy) for k in (-2, -1, 1, 2)]
        return (v[0] - 8 * v[1] + 8 * v[2] - v[3]) / (12 * hstep)

    gx, gy = diff(hstep, 0.0), diff(0.0, hstep)
    h = minmax_hamiltonian(game, x, y, gx, gy)
    assert np.max(np.abs(h)) < 1e-7
    _, ex, ey = game.value_and_gradient(x, y)
    assert np.max(np.hypot(gx - ex, gy - ey)) < 1e-6 * (1 + np.max(np.hypot(ex, ey)))


def test_value_is_continuous_across_the_transition_surface(game):
    s_c, s_d = rotation_range(game)
    if s_d <= s_c:
        pytest.skip("no rotation region")
    s = np.linspace(s_c, s_d, 50)[1:-1]
    xs, ys = c.switch_state(game, s)
    for eps in (1e-4, 1e-6, 1e-8):
        d = eps * game.detection_radius
        v_plus = game.value(xs + d, ys)
        v_minus = game.value(xs - d, ys)
        lip = 2 * c.costate_scale(game, s)  # |∇V| = μ on both sides
        assert np.all(np.abs(v_plus - v_minus) <= lip * 2 * d + 1e-12)
    labels = set(game.region(xs + 1e-4, ys).tolist()) | set(game.region(xs - 1e-4, ys).tolist())
    assert {int(Region.PRIMARY), int(Region.ROTATION)} <= labels


def test_value_is_continuous_across_the_dispersal_surface(game):
    x = np.linspace(-game.detection_radius, game.detection_radius, 201)[1:-1]
    for eps in (1e-6, 1e-9):
        assert np.allclose(game.value(x, eps), game.value(x, 0.0), atol=1e-4)
        assert np.allclose(game.value(x, eps), game.value(x, -eps), atol=1e-12)


def test_regions_of_the_paper_game():
    g = GAMES["paper"]
    assert g.region(0.0, 1.0) == Region.PRIMARY
    assert g.region(1.7, 0.3) == Region.ROTATION
    assert g.region(1.7, 0.0) == Region.DISPERSAL
    assert g.region(0.0, 3.0) == Region.ESCAPED
    assert g.region(0.0, 2.0) == Region.ESCAPED  # usable part
    assert g.region(np.nan, 0.0) == Region.INVALID
    xs, ys = c.switch_state(g, 0.5)
    assert g.region(xs, ys) == Region.TRANSITION


def test_phases_add_up_and_the_rotation_is_what_the_construction_says():
    g = GAMES["paper"]
    s = np.array([0.3, 0.4, 0.6])
    tau = 0.9 * c.end_of_validity(g, s)
    x, y = c.retro_state(g, s, tau)
    sol = g.solve(x, y)
    ts = c.switch_time(g, s)
    assert np.allclose(sol.translation_time, ts, atol=1e-9)
    assert np.allclose(sol.rotation_time, tau - ts, atol=1e-9)
    assert np.allclose(sol.value, sol.rotation_time + sol.translation_time)
    assert np.allclose(sol.rotation_rate, c.rotation_rate(g, s))


def test_nan_and_broadcasting():
    g = GAMES["paper"]
    v = g.value(np.array([0.0, np.nan, np.inf, 0.5]), 0.0)
    assert v[0] == pytest.approx(5.0) and np.isnan(v[1]) and np.isnan(v[2]) and v[3] > 0
    assert g.value(np.zeros((3, 1)), np.zeros(4)).shape == (3, 4)
    assert np.ndim(g.value(0.0, 0.0)) == 0
    with pytest.raises(ValueError, match="broadcast"):
        g.value(np.zeros(3), np.zeros(4))
    with pytest.raises(ValueError, match="x"):
        g.value(1j, 0.0)
    with pytest.raises(ValueError, match="y"):
        g.value(0.0, np.array(["a"]))
    with pytest.raises(ValueError, match="dispersal"):
        g.solve(0.0, 0.0, dispersal="left")


def test_dispersal_choice_changes_the_play_not_the_value():
    g = GAMES["paper"]
    up = g.solve(1.2, 0.0, dispersal="upper")
    down = g.solve(1.2, 0.0, dispersal="lower")
    assert up.value == down.value
    assert np.cos(up.terminal_angle) > 0 > np.cos(down.terminal_angle)
    assert up.gradient_y == pytest.approx(-down.gradient_y)


@settings(max_examples=60, deadline=None)
@given(
    rho_v=st.floats(0.0, 0.99),
    rho_l=st.floats(1.01, 200.0),
    frac_s=st.floats(1e-4, 1 - 1e-4),
    frac_tau=st.floats(0.0, 1.0),
)
def test_property_value_inverts_the_construction(rho_v, rho_l, frac_s, frac_tau):
    g = Game.from_ratios(rho_v, rho_l)
    s = frac_s * np.arccos(rho_v)
    tau = frac_tau * float(c.end_of_validity(g, s))
    x, y = c.retro_state(g, s, tau)
    tol = 1e-9 + 8 * EPS * g.detection_radius * float(c.costate_scale(g, s)) + 1e-12 * tau
    assert abs(float(g.value(x, y)) - tau) <= tol
