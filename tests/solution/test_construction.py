"""Verification of the closed forms of Section V against numerical integration.

The reference is :func:`ddr_escape.integration.integrate_characteristic`:
``solve_ivp`` (DOP853, rtol 1e-12) of the retro-time state and costate equations
(eqs. 16-17) with the evader's bang-bang controls picked from the switching
functions and the pursuer's from the costate, never from the closed forms.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

from ddr_escape import Game
from ddr_escape.model._dynamics import reduced_dynamics
from ddr_escape.model._hamiltonian import minmax_hamiltonian
from ddr_escape.solution import _construction as c
from ddr_escape.solution._characteristics import integrate_characteristic

from parameter_sets import GAMES


def usable_samples(game: Game, per_arc: int = 9) -> np.ndarray:
    """Terminal angles across all four usable arcs, including near s = 0 and the BUP."""
    a = np.arccos(game.rho_v)
    base = np.concatenate([[1e-3], np.linspace(0.02, 0.98, per_arc - 2) * a, [a * (1 - 1e-4)]])
    return np.concatenate([base, np.pi - base, np.pi + base, 2 * np.pi - base])


def test_closed_forms_match_numerical_integration_up_to_the_end_of_validity(game):
    worst = 0.0
    for s in usable_samples(game):
        end = float(c.end_of_validity(game, s))
        tau = np.linspace(0.0, end, 60)
        num = integrate_characteristic(game, s, tau)
        x, y = c.retro_state(game, s, tau)
        lx, ly = c.retro_costate(game, s, tau)
        mu = c.costate_scale(game, s)
        scale = game.detection_radius
        err = max(
            np.max(np.abs(x - num.x)) / scale,
            np.max(np.abs(y - num.y)) / scale,
            np.max(np.abs(lx / mu - num.lam_x)),
            np.max(np.abs(ly / mu - num.lam_y)),
        )
        worst = max(worst, err)
        assert err < 1e-8, (s, err)
    assert worst < 1e-8


def test_at_most_one_switch_before_the_end_of_validity_and_it_is_the_predicted_one(game):
    for s in usable_samples(game):
        end = float(c.end_of_validity(game, s))
        num = integrate_characteristic(game, s, [0.0, end])
        ts = float(c.switch_time(game, s))
        if ts < end:
            assert len(num.switches) == 1
            t_sw, wheel = num.switches[0]
            assert t_sw == pytest.approx(ts, rel=1e-9, abs=1e-9)
            assert wheel == c.switching_wheel(game, s)
        else:
            assert num.switches == []


def test_table_one_follows_from_the_switching_functions():
    g = GAMES["paper"]
    a = np.arccos(g.rho_v)
    vr = g.evader_speed
    # Table I: (interval, wheel, speed before, speed after)
    rows = [
        ((0, a), 1, -vr, vr),
        ((np.pi - a, np.pi), 1, vr, -vr),
        ((np.pi, np.pi + a), 2, vr, -vr),
        ((2 * np.pi - a, 2 * np.pi), 2, -vr, vr),
    ]
    for (lo, hi), wheel, before, after in rows:
        s = np.linspace(lo, hi, 9)[1:-1]
        assert np.all(c.switching_wheel(g, s) == wheel)
        ts = c.switch_time(g, s)
        u_before = c.retro_controls(g, s, 0.5 * ts)[wheel - 1]
        u_after = c.retro_controls(g, s, 1.5 * ts)[wheel - 1]
        assert np.all(u_before == before) and np.all(u_after == after)
    assert c.switching_wheel(g, [0.0, np.pi]).tolist() == [0, 0]


def test_the_rotation_formula_printed_in_the_paper_disagrees_with_the_integration():
    """Eq. (22) as printed has -V_d T sin φ and -V_d T cos φ; the integration says +."""
    g = GAMES["paper"]
    s = 0.3
    ts = float(c.switch_time(g, s))
    end = float(c.end_of_validity(g, s))
    tau = np.linspace(ts, end, 20)
    num = integrate_characteristic(g, s, tau)
    xs, ys = c.switch_state(g, s)
    w = float(c.rotation_rate(g, s))
    T = tau - ts
    phi = s - w * T
    x_paper = -ys * np.sin(w * T) + xs * np.cos(w * T) - T * g.pursuer_speed * np.sin(phi)
    y_paper = xs * np.sin(w * T) + ys * np.cos(w * T) - T * g.pursuer_speed * np.cos(phi)
    assert np.max(np.hypot(x_paper - num.x, y_paper - num.y)) > 0.5
    x, y = c.retro_state(g, s, tau)
    assert np.max(np.hypot(x - num.x, y - num.y)) < 1e-9


def test_paper_pursuer_heading_v2_equal_s_is_off_by_pi():
    """The text after eq. (16) says v2* = s; eq. (13) with λ = -(sin s, cos s) gives s + π."""
    g = GAMES["paper"]
    s = np.linspace(0.05, 0.9, 7)
    _, _, _, v2 = c.retro_controls(g, s, 0.1)
    assert np.allclose(np.cos(v2 - (s + np.pi)), 1.0)
    # and the pursuer indeed approaches the evader: d|x_R|/dt < 0 under v2 = s + π
    x, y = c.retro_state(g, s, 0.1)
    u1, u2, v1, v2 = c.retro_controls(g, s, 0.1)
    fx, fy = reduced_dynamics(g, x, y, u1, u2, v1, v2)
    fx_p, fy_p = reduced_dynamics(g, x, y, u1, u2, v1, s)
    assert np.all(x * fx + y * fy < x * fx_p + y * fy_p)


def test_min_max_hamiltonian_vanishes_along_constructed_trajectories(game):
    for s in usable_samples(game, per_arc=5):
        tau = np.linspace(0, float(c.end_of_validity(game, s)), 25)
        x, y = c.retro_state(game, s, tau)
        lx, ly = c.retro_costate(game, s, tau)
        np.testing.assert_allclose(minmax_hamiltonian(game, x, y, lx, ly), 0.0, atol=1e-9)


def test_constructed_controls_are_the_optimal_ones_from_the_switching_functions(game):
    from ddr_escape.model._hamiltonian import optimal_evader_controls, optimal_pursuer_controls

    for s in usable_samples(game, per_arc=5):
        end = float(c.end_of_validity(game, s))
        ts = float(c.switch_time(game, s))
        tau = np.linspace(0, end, 41)
        tau = tau[np.abs(tau - ts) > 1e-6 * max(end, 1)]  # not exactly on the switch
        x, y = c.retro_state(game, s, tau)
        lx, ly = c.retro_costate(game, s, tau)
        u1, u2, v1, v2 = c.retro_controls(game, s, tau)
        e1, e2 = optimal_evader_controls(game, x, y, lx, ly)
        _, p2 = optimal_pursuer_controls(game, lx, ly)
        assert np.array_equal(u1, e1) and np.array_equal(u2, e2)
        assert np.allclose(np.cos(v2 - p2), 1.0)


def forward_play(game: Game, s: float, tau0: float):
    """Integrate eq. (3) forward from retro_state(s, tau0) under the constructed controls."""
    x0, y0 = c.retro_state(game, s, tau0)
    ts = float(c.switch_time(game, s))
    pieces = [(0.0, max(tau0 - ts, 0.0)), (max(tau0 - ts, 0.0), tau0)]
    z = np.array([float(x0), float(y0)])
    for t0, t1 in pieces:
        if t1 <= t0:
            continue

        def rhs(t, zz):
            u1, u2, v1, v2 = c.retro_controls(game, s, tau0 - t)
            return np.array(reduced_dynamics(game, zz[0], zz[1], u1, u2, v1, v2), dtype=float)

        sol = solve_ivp(rhs, (t0, t1), z, rtol=1e-12, atol=1e-13, method="DOP853")
        z = sol.y[:, -1]
    return z


def test_forward_play_reaches_the_terminal_circle_at_s_after_tau(game):
    for s in usable_samples(game, per_arc=5):
        tau0 = 0.999 * float(c.end_of_validity(game, s))
        z = forward_play(game, s, tau0)
        target = game.detection_radius * np.array([np.sin(s), np.cos(s)])
        assert np.hypot(*(z - target)) < 1e-8 * game.detection_radius


def test_end_of_validity_causes(game):
    """Trajectories end on the x-axis, or leave the disk; check both by evaluation."""
    s = usable_samples(game)
    v = c.validity(game, s)
    x, y = c.retro_state(game, s, v.end)
    r = np.hypot(x, y)
    on_axis = np.abs(y) < 1e-9 * game.detection_radius
    on_circle = np.abs(r - game.detection_radius) < 1e-9 * game.detection_radius
    assert np.all(np.where(v.reaches_axis, on_axis, on_circle))
    # before the end the trajectory is strictly inside the disk and on its own side
    for si, end in zip(s, v.end, strict=True):
        tau = np.linspace(0, end, 200)[1:-1]
        xi, yi = c.retro_state(game, si, tau)
        assert np.all(np.hypot(xi, yi) < game.detection_radius * (1 + 1e-12))
        assert np.all(np.sign(yi) == np.sign(np.cos(si)))
        assert np.all(np.sign(xi) * np.sign(np.sin(si)) >= 0)


def test_leaving_the_disk_happens_and_the_paper_does_not_mention_it():
    g = GAMES["paper"]
    v = c.validity(g, [0.3, 0.5, 0.85])
    assert v.reaches_axis.tolist() == [True, False, False]
    assert v.in_rotation.tolist() == [True, True, False]


def test_section_seven_trajectory_reaches_the_dispersal_surface_at_the_papers_time():
    g = GAMES["paper"]
    assert float(c.end_of_validity(g, 0.3)) == pytest.approx(3.84, abs=0.005)
    assert float(c.switch_time(g, 0.3)) == pytest.approx(np.cos(0.3) / np.sin(0.3))


def test_outside_the_usable_part_raises(game):
    if game.rho_v == 0:
        pytest.skip("for rho_v = 0 only s = pi/2, 3pi/2 are outside; no float is exactly there")
    a = np.arccos(game.rho_v)
    for s in [np.pi / 2, a + 1e-6, np.pi - a - 1e-6, 3 * np.pi / 2, np.nan]:
        with pytest.raises(ValueError, match="usable part"):
            c.retro_state(game, s, 1.0)


def test_retro_state_is_vectorised_and_broadcasts(game):
    s = np.linspace(0.01, 0.9 * np.arccos(game.rho_v), 5)[:, None]
    tau = np.linspace(0, 1, 3)[None, :]
    x, y = c.retro_state(game, s, tau)
    assert x.shape == y.shape == (5, 3)
    assert np.allclose(x[:, 1], c.retro_state(game, s[:, 0], 0.5)[0])


def test_symmetries_of_the_construction(game):
    s = np.linspace(0.01, 0.99 * np.arccos(game.rho_v), 7)
    tau = 0.7 * c.end_of_validity(game, s)
    x, y = c.retro_state(game, s, tau)
    for mirror, sx, sy in [(np.pi - s, 1, -1), (np.pi + s, -1, -1), (2 * np.pi - s, -1, 1)]:
        xm, ym = c.retro_state(game, mirror, tau)
        assert np.allclose(xm, sx * x, atol=1e-12) and np.allclose(ym, sy * y, atol=1e-12)
        assert np.allclose(c.end_of_validity(game, mirror), c.end_of_validity(game, s))


def test_evader_heading_and_pursuer_line(game):
    """Eq. (23): θ_e turns at ω; ψ_p = θ_e - v2 stays constant for the whole play."""
    s = 0.6 * np.arccos(game.rho_v)
    tau = np.linspace(0, float(c.end_of_validity(game, s)), 30)
    dtheta = c.heading_change(game, s, tau)
    _, _, _, v2 = c.retro_controls(game, s, tau)
    psi = dtheta - v2  # ψ_p - θ_e(0)
    assert np.allclose(np.cos(psi - c.pursuer_heading_offset(game, s)), 1.0)
    ts = float(c.switch_time(game, s))
    w = float(c.rotation_rate(game, s))
    assert np.allclose(dtheta, -w * np.maximum(tau - ts, 0))


@settings(max_examples=40, deadline=None)
@given(
    rho_v=st.floats(0.0, 0.98),
    rho_l=st.floats(1.05, 50.0),
    frac_s=st.floats(0.01, 0.99),
    frac_tau=st.floats(0.0, 1.0),
)
def test_property_closed_form_equals_integration(rho_v, rho_l, frac_s, frac_tau):
    g = Game.from_ratios(rho_v, rho_l)
    s = frac_s * np.arccos(rho_v)
    end = float(c.end_of_validity(g, s))
    tau = frac_tau * end
    num = integrate_characteristic(g, s, [0.0, tau] if tau > 0 else [0.0])
    x, y = c.retro_state(g, s, tau)
    assert abs(float(x) - num.x[-1]) < 1e-8 * g.detection_radius
    assert abs(float(y) - num.y[-1]) < 1e-8 * g.detection_radius
