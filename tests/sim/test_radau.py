"""Tests of the play engine's stiff step (ddr_escape.sim._radau) and of its use (sim._stiff).

References independent of the step: the exact motion under held controls
(:func:`ddr_escape.sim.propagate_many`, closed-form arcs), the collocation conditions
computed here with numpy's polynomials, and ``scipy.integrate.solve_ivp`` (Radau, rtol
1e-12) on the closed loop through tests/play_reference.py, which imports nothing of
ddr_escape.sim's integrators.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ddr_escape import Game
from ddr_escape.model._frames import reduced_one, reduced_to_realistic
from ddr_escape.model._policy import NEWTON_NOISE
from ddr_escape.sim import _radau as radau
from ddr_escape.sim import _stiff as stiff
from ddr_escape.sim._arcs import propagate_many
from ddr_escape.sim._continuous import dense_poly, rate, reduced_coordinates
from ddr_escape.sim._simulator import simulate
from ddr_escape.sim._strategies import Strategy, evader_strategy, pursuer_strategy
from play_reference import reference_play

GAME = Game(1.0, 0.6, 1.0, 2.0)
BIG = Game(1.0, 0.6, 1.0, 100.0)  # rho_l = 100
STATE = np.array([[0.4, 1.1, 0.1, -0.2, 0.7]])  # realistic (x_p, y_p, x_e, y_e, θ_e)
HELD = np.array([[0.3, 1.0, 0.5, 2.0]])  # an arc of the robot, the pursuer on a line
SCALE = np.array([2.0, 2.0, 1.0, 2.0, 2.0])


def _held(rows, t, z):
    return np.repeat(HELD, z.shape[0], axis=0)


def _step(h: float, held=HELD, state=STATE, tol=1e-11):
    z0 = reduced_coordinates(state)
    controls = lambda rows, t, z: np.repeat(held, z.shape[0], axis=0)  # noqa: E731
    f0 = rate(GAME, z0, held)
    jac = radau.jacobian(GAME, controls, np.zeros(1), z0, f0, SCALE)
    out = radau.radau_step(GAME, controls, np.zeros(1), z0, f0, np.array([h]), jac,
                           np.full(5, tol), None)
    return z0, out


def _exact(t: float, held=HELD, state=STATE) -> np.ndarray:
    return reduced_coordinates(propagate_many(GAME, state, held, np.array([t])))


# ---------------------------------------------------------------- the coefficients
def test_the_coefficients_are_radau_iia_collocation():
    """Nodes: the zeros of d²/dx² (x² (x - 1)³) (the Radau right points); A[i, j] = the
    integral over [0, c_i] of the j-th Lagrange polynomial on the nodes; γ0 an eigenvalue
    of A; the error weights annihilate the method's own solution of y' = 1 (E · c = -γ0)."""
    p = np.polynomial.Polynomial([0, 0, 1]) * np.polynomial.Polynomial([-1, 1]) ** 3
    nodes = np.sort(p.deriv(2).roots().real)
    np.testing.assert_allclose(radau.C, nodes, rtol=0, atol=1e-15)
    for j in range(3):
        others = [radau.C[m] for m in range(3) if m != j]
        lag = np.polynomial.Polynomial.fromroots(others) / np.prod(
            [radau.C[j] - c for c in others])
        prim = lag.integ()
        for i in range(3):
            assert radau.A[i, j] == pytest.approx(prim(radau.C[i]) - prim(0), abs=1e-15)
    eig = np.linalg.eigvals(radau.A)
    assert np.min(np.abs(eig - radau.GAMMA0)) < 1e-14
    # y' = 1 from 0: Z_i = c_i h, the estimate γ0 h + Σ E_i c_i h must vanish
    assert radau.GAMMA0 + float(radau.E @ radau.C) == pytest.approx(0.0, abs=1e-14)


def test_stability_function_vanishes_at_infinity():
    """L-stability: for y' = λ y the step's amplification R(hλ) = 1 + hλ bᵀ(I - hλA)⁻¹1 is
    below 1 in modulus on the left half-plane and tends to 0 as hλ -> -∞."""
    b = radau.A[-1]
    one = np.ones(3)
    for z in (-1.0, -10.0, -1e3, -1e6, -1 + 5j, -0.01 + 50j):
        amp = 1 + z * b @ np.linalg.solve(np.eye(3) - z * radau.A, one)
        assert abs(amp) < 1.0
    big = 1 + (-1e8) * b @ np.linalg.solve(np.eye(3) + 1e8 * radau.A, one)
    assert abs(big) < 1e-7


# ---------------------------------------------------------------- the order
@pytest.mark.parametrize("quantity, order", [("step", 6), ("estimate", 4), ("dense", 4)])
def test_the_step_orders_against_the_exact_arc(quantity, order):
    """Local error O(h^6) (order 5), error estimate O(h^4), collocation polynomial O(h^4)
    inside the step (stage order 3), on a smooth problem with an exact solution."""
    errors = []
    for h in (0.4, 0.2, 0.1, 0.05):
        z0, (z1, err, _, _, q, _) = _step(h)
        if quantity == "step":
            errors.append(float(np.max(np.abs(z1 - _exact(h)))))
        elif quantity == "estimate":
            errors.append(float(np.max(np.abs(err))))
        else:
            got = dense_poly(z0, q, np.array([h]), np.array([0.37]))
            errors.append(float(np.max(np.abs(got - _exact(0.37 * h)))))
    errors = np.array(errors)
    orders = np.log2(errors[:-1] / errors[1:])
    tail = orders[errors[1:] > 1e-14]  # above rounding
    assert tail.size >= 2
    assert np.all(tail > order - 0.4), (errors, orders)


@given(u1=st.floats(-1, 1), u2=st.floats(-1, 1), vp=st.floats(0, 0.6),
       psi=st.floats(0, 2 * math.pi), th=st.floats(-math.pi, math.pi))
@settings(max_examples=25, deadline=None)
def test_the_step_is_fifth_order_on_any_held_controls(u1, u2, vp, psi, th):
    """Halving h divides the local error by about 2^6 (at least 2^5) on any arc, until
    rounding; the collocation polynomial meets the step's end."""
    held = np.array([[u1, u2, vp, psi]])
    state = np.array([[0.3, -0.9, 0.2, 0.1, th]])
    errs = []
    for h in (0.2, 0.1):
        z0, (z1, _, _, _, q, _) = _step(h, held, state)
        errs.append(float(np.max(np.abs(z1 - _exact(h, held, state)))))
        np.testing.assert_allclose(dense_poly(z0, q, np.array([h]), np.ones(1)), z1,
                                   rtol=0, atol=1e-14)
    if errs[1] > 1e-13:
        assert errs[0] / errs[1] > 2 ** 5
    assert errs[1] < 1e-9


def test_a_stiff_mode_is_damped_at_long_steps():
    """A closed loop with a fast decaying mode (the flee's heading error, rate 100 V_r/b):
    at h λ = 100 to 1000 the implicit step damps it (the robot turns by the heading error,
    the centre comes in line behind it), where the explicit step at h λ = 10 amplifies it
    a thousandfold."""
    from ddr_escape.sim._continuous import rk_step

    fle = evader_strategy(BIG, "flee")
    still = pursuer_strategy(BIG, "stationary")
    d = 1e-7  # the centre 50 m behind the robot, 1e-7 rad off its axis: the heading error
    z0 = np.array([[50.0 * math.sin(d), -50.0 * math.cos(d), 0.0, 0.0, 0.0]])

    def controls(rows, t, z):
        out = np.empty((z.shape[0], 4))
        for i, row in enumerate(z):
            x, y, th, xe, ye = row
            xp, yp = reduced_to_realistic(x, y, xe, ye, th)
            out[i, :2] = fle.one(0.0, (float(xp), float(yp), xe, ye, th))
            out[i, 2:] = still.one(0.0, None)
        return out

    f0 = rate(BIG, z0, controls(None, None, z0))
    scale = np.array([100.0, 100.0, 1.0, 100.0, 100.0])
    jac = radau.jacobian(BIG, controls, np.zeros(1), z0, f0, scale)
    assert radau.spectral_radius(jac)[0] == pytest.approx(100.0, rel=1e-3)
    for h in (1.0, 3.0, 10.0):
        z1, err, _, _, _, _ = radau.radau_step(BIG, controls, np.zeros(1), z0, f0,
                                               np.array([h]), jac, 1e-11 * scale, None)
        assert np.all(np.isfinite(err))
        assert abs(z1[0, 0]) < 0.05 * abs(z0[0, 0])  # the centre in line behind
        assert z1[0, 2] == pytest.approx(d, rel=0.05)  # the robot turned by the error
    z1 = rk_step(BIG, lambda t, z: controls(None, t, z), np.zeros(1), z0, f0,
                 np.array([0.1]))[0]
    assert abs(z1[0, 0]) > 1e3 * abs(z0[0, 0])


# ---------------------------------------------------------------- the switching rule
def test_step_factor_exponents():
    e = np.array([1e-5, 1e-5])
    fac = stiff.step_factor(e, np.array([False, True]), 2)
    assert fac[0] == pytest.approx(min(0.9 * 1e-5 ** -0.2, 5.0))
    assert fac[1] == pytest.approx(min(0.9 * 15 / 16 * 1e-5 ** -0.25, 5.0))
    assert stiff.step_factor(np.array([np.inf]), np.array([True]))[0] == 0.5
    for en in (1e-3, 0.5, 2.0, 50.0):
        for s in (False, True):
            assert stiff.step_factor_one(en, s, 3) == pytest.approx(
                stiff.step_factor(np.array([en]), np.array([s]), 3)[0])


def _flee_start(game, r_frac=0.9, behind=0.6, heading=0.3):
    """A flee start in ``game``: the centre at r_frac r_d, ``behind`` rad off straight
    behind the robot (so it turns a little, then drives away aligned)."""
    r = r_frac * game.detection_radius
    x, y = r * math.sin(behind), -r * math.cos(behind)
    xp, yp = reduced_to_realistic(x, y, 0.0, 0.0, heading)
    return np.array([float(xp), float(yp), 0.0, 0.0, heading])


@pytest.mark.parametrize("pursuer", ["stationary", "chase"])
def test_a_flee_play_at_rho_l_100_takes_the_stiff_step_and_is_right(monkeypatch, pursuer):
    """At rho_l = 100 the aligned flee robot makes the loop stiff: the engine switches to
    the implicit step (most of the play's steps), and the escape time agrees with
    solve_ivp's Radau at rtol 1e-12 to 1e-8 relative (it is about 1e-11)."""
    calls = {"implicit": 0, "explicit": 0}
    spans = {"implicit": 0.0, "explicit": 0.0}  # the time the trial steps cover, s
    real_implicit = stiff.radau_step_one

    def counted(*args, **kwargs):
        calls["implicit"] += 1
        spans["implicit"] += float(args[5])
        return real_implicit(*args, **kwargs)

    from ddr_escape.sim import _flow_one as flow_one
    real_explicit = flow_one.rk_step_one

    def counted_rk(*args, **kwargs):
        calls["explicit"] += 1
        spans["explicit"] += float(args[5])
        return real_explicit(*args, **kwargs)

    monkeypatch.setattr(stiff, "radau_step_one", counted)
    monkeypatch.setattr(flow_one, "rk_step_one", counted_rk)
    s0 = _flee_start(BIG, r_frac=0.2)  # the centre 20 m off: an escape after 80 s or more
    res = simulate(BIG, s0, "flee", pursuer, samples=2)
    assert spans["implicit"] > 0.8 * res.escape_time, (calls, spans)
    # the explicit step alone takes at least escape_time / (0.04 b/V_r) steps here
    assert calls["implicit"] + calls["explicit"] < res.escape_time / 0.04 / 3, calls
    ev, pu = evader_strategy(BIG, "flee"), pursuer_strategy(BIG, pursuer)
    ref = reference_play(BIG, s0, ev.one, pu.one, 1000.0, rtol=1e-12, atol=1e-13,
                         method="Radau", max_nfev=400_000)
    assert ref.escape_time is not None and res.escape_time is not None
    assert res.escape_time == pytest.approx(ref.escape_time, rel=1e-8)


def test_simulate_many_takes_the_stiff_step_too():
    """The many-play loop follows the same rule: the same escape times as one play at a
    time, to 1e-9 relative, on flee plays of rho_l = 100."""
    from ddr_escape.sim._many import simulate_many

    starts = np.array([_flee_start(BIG, 0.9, 0.6, 0.3), _flee_start(BIG, 0.5, -0.4, 2.0),
                       _flee_start(BIG, 0.8, 2.5, -1.0)])
    plays = simulate_many(BIG, starts, "flee", "chase")
    for s, t in zip(starts, plays.escape_time, strict=True):
        one = simulate(BIG, s, "flee", "chase", samples=2).escape_time
        assert t == pytest.approx(one, rel=1e-9)


@given(u1=st.floats(-1, 1), u2=st.floats(-1, 1), vp=st.floats(0, 0.6),
       psi=st.floats(0, 2 * math.pi), h=st.floats(0.01, 0.5))
@settings(max_examples=25, deadline=None)
def test_the_one_play_step_is_the_many_play_step(u1, u2, vp, psi, h):
    """radau_step_one (floats, one play) and radau_step (arrays) are the same method: the
    same new point, error estimate and extension to rounding, from the same Jacobian."""
    held = np.array([[u1, u2, vp, psi]])
    z0 = reduced_coordinates(STATE)
    f0 = rate(GAME, z0, held)

    def one(t, z):
        return tuple(held[0])

    jac = radau.jacobian_one(GAME, one, 0.0, z0[0].tolist(), f0[0].tolist(), SCALE.tolist())
    jac_many = radau.jacobian(GAME, lambda r, t, z: np.repeat(held, z.shape[0], axis=0),
                              np.zeros(1), z0, f0, SCALE)
    np.testing.assert_allclose(jac, jac_many[0], rtol=1e-12, atol=1e-12)
    tol = np.full(5, 1e-9)
    a = radau.radau_step_one(GAME, one, 0.0, z0[0].tolist(), f0[0].tolist(), h, jac, tol,
                             math.inf)
    b = radau.radau_step(GAME, lambda r, t, z: np.repeat(held, z.shape[0], axis=0),
                         np.zeros(1), z0, f0, np.array([h]), jac[None], tol, None)
    np.testing.assert_allclose(a[0], b[0][0], rtol=0, atol=1e-13)
    if np.all(np.isfinite(b[1])):
        np.testing.assert_allclose(a[1], b[1][0], rtol=1e-6, atol=1e-16)
        np.testing.assert_allclose(a[4], b[4][0], rtol=0, atol=1e-12)


class _LateStart:
    """A pursuer that stays put until t_s, then runs at full speed along a fixed world
    heading: a jump in time, undeclared (the engine must locate it) unless ``declared``."""

    name = "late-start"

    def __init__(self, game, t_s, heading, declared=False):
        self.game, self.t_s, self.heading = game, t_s, heading
        if declared:
            self.breakpoints = [t_s]

    def __call__(self, t, s):
        return (0.0, 0.0) if t < self.t_s else (self.game.pursuer_speed, self.heading)


def test_an_undeclared_jump_in_time_is_located_in_a_stiff_play():
    """The flee robot is aligned and stiff when the pursuer's controls jump (at 40 s, an
    undeclared jump in time): the engine locates it (shortening the implicit steps to it,
    then, with steps short enough for the explicit step to be stable, the explicit ones),
    turns stiff again after it, and the escape time is the reference's (solve_ivp Radau,
    restarted at the jump) to 1e-8 relative."""
    s0 = _flee_start(BIG, r_frac=0.2)
    res = simulate(BIG, s0, "flee", _LateStart(BIG, 40.0, 2.0), samples=2)
    assert np.any(np.abs(res.switch_times - 40.0) < 1e-9), res.switch_times
    ev = evader_strategy(BIG, "flee")
    ref = reference_play(BIG, s0, ev.one, _LateStart(BIG, 40.0, 2.0, declared=True), 1000.0,
                         rtol=1e-12, atol=1e-13, method="Radau", max_nfev=400_000)
    assert ref.escape_time is not None and res.escape_time is not None
    assert res.escape_time == pytest.approx(ref.escape_time, rel=1e-8)


class _Tripwire(Strategy):
    """Stays put until the robot is 50 m ahead of it (reduced y = -50 m, a declared
    surface), then chases at full speed: a state switch crossed transversally."""

    role = "pursuer"
    name = "tripwire"

    def __init__(self, game):
        self.game = game

    def surfaces(self):
        return (_wire,)

    def one(self, t, state):
        xp, yp, xe, ye, th = (float(v) for v in state)
        if reduced_one((xp, yp, xe, ye, th))[1] > -50.0:
            return 0.0, 0.0
        return self.game.pursuer_speed, math.atan2(ye - yp, xe - xp)


def _wire(x, y):
    return y + 50.0, np.zeros_like(x), np.ones_like(y)


def test_a_declared_switch_is_located_with_the_implicit_step_in_force(monkeypatch):
    """A switch on a declared surface reached while the play is stiff is located and crossed
    with implicit trial steps (the play in stiff mode at the crossing), and the escape time
    is the reference's to 1e-8 relative."""
    from ddr_escape.sim import _flow as flow

    seen = []
    real_cross = flow.Flow._cross

    def cross(self, di):
        seen.append((float(self.out.t[di][0]), bool(self.stiff[di][0])))
        return real_cross(self, di)

    monkeypatch.setattr(flow.Flow, "_cross", cross)
    s0 = _flee_start(BIG, r_frac=0.2)
    wire = _Tripwire(BIG)
    res = simulate(BIG, s0, "flee", wire, samples=2)
    assert len(seen) == 1 and seen[0][1], seen
    ev = evader_strategy(BIG, "flee")
    ref = reference_play(BIG, s0, ev.one, wire.one, 1000.0, rtol=1e-12, atol=1e-13,
                         method="Radau", max_nfev=400_000)
    assert ref.escape_time is not None and res.escape_time is not None
    assert res.escape_time == pytest.approx(ref.escape_time, rel=1e-8)


def _flee_behind(game: Game):
    """Controls (rows, t, z) -> (M, 4) of flee against a chasing centre, and a state where the
    centre is in line behind the robot (x = 0: flee's V_r - b|ω| is kinked there), 20 m out."""
    fle, cha = evader_strategy(game, "flee"), pursuer_strategy(game, "chase")

    def controls(rows, t, z):
        out = np.empty((z.shape[0], 4))
        for i, (x, y, th, xe, ye) in enumerate(z):
            xp, yp = reduced_to_realistic(x, y, xe, ye, th)
            s = (float(xp), float(yp), float(xe), float(ye), float(th))
            out[i, :2], out[i, 2:] = fle.one(0.0, s), cha.one(0.0, s)
        return out

    return controls, np.array([[0.0, -0.25, 3.3, -20.0, -4.0]])


def test_the_jacobian_takes_the_mean_slope_of_a_kink():
    """At flee's kink (x = 0, the centre behind) the two one-sided slopes of ẏ in x are
    ±V_r/(band |y|) = ±400/s (the forward speed V_r - b|ω|); the central difference gives
    their mean, 0 to the differences' rounding, and θ_e's row keeps the gain ω = 100 e."""
    game = Game(1.0, 0.95, 1.0, 2.0)
    controls, z0 = _flee_behind(game)
    scale = np.array([2.0, 2.0, 1.0, 2.0, 2.0])
    f0 = rate(game, z0, controls(None, None, z0))
    jac = radau.jacobian(game, controls, np.zeros(1), z0, f0, scale)[0]
    d = 2e-8
    for side in (1.0, -1.0):
        z1 = z0.copy()
        z1[0, 0] = side * d
        slope = (rate(game, z1, controls(None, None, z1)) - f0)[0, 1] / (side * d)
        assert slope == pytest.approx(side * 400.0, rel=1e-3)
    assert abs(jac[1, 0]) < 1e-3 * 400.0
    assert jac[2, 0] == pytest.approx(400.0, rel=1e-3)  # dω/dx = (V_r/b)/(band |y|)
    np.testing.assert_allclose(radau.jacobian_one(game, lambda t, z: tuple(
        controls(None, None, np.array([z]))[0]), 0.0, z0[0].tolist(), f0[0].tolist(),
        scale.tolist()), jac, rtol=1e-12, atol=1e-9)


def test_the_rounding_floor_is_the_world_coordinates_through_the_jacobian():
    """newton_floor: NEWTON_NOISE h Σ_j |J_cj| ε m_j per coordinate, m_j the world
    coordinates' size (|x| + |y| + |x_e| + |y_e|) and θ_e's; its one-play twin the same."""
    game = Game(1.0, 0.95, 1.0, 2.0)
    controls, z0 = _flee_behind(game)
    scale = np.array([2.0, 2.0, 1.0, 2.0, 2.0])
    f0 = rate(game, z0, controls(None, None, z0))
    jac = radau.jacobian(game, controls, np.zeros(1), z0, f0, scale)
    floor = radau.newton_floor(jac, z0, np.array([4.0]))[0]
    w = 0.25 + 20.0 + 4.0
    m = np.array([w, w, 3.3, w, w])
    want = NEWTON_NOISE * 4.0 * np.finfo(float).eps * (np.abs(jac[0]) @ m)
    np.testing.assert_allclose(floor, want, rtol=1e-12)
    assert floor[2] == pytest.approx(NEWTON_NOISE * 4 * 400 * w * 2.22e-16, rel=0.01)
    np.testing.assert_allclose(radau.newton_floor_one(jac[0], z0[0].tolist(), 4.0), floor,
                               rtol=1e-15)
