"""Extreme parameters (ρ_v near 1, ρ_l near 1 and large) against the numerical integration."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ddr_escape import Game
from ddr_escape.solution import _construction as c
from ddr_escape.solution._characteristics import integrate_characteristic
from ddr_escape.solution._rotation import _rotation_range, rotation_range

from robustness_helpers import (
    EPS,
    EXTREME_RATIOS,
    _Hang,
    checked_rotation_range,
    mu_of,
    strict_numerics,
    time_limit,
)

# ---------------------------------------------------------------------------- 3. extreme parameters




@pytest.mark.parametrize(("rho_v", "rho_l"), EXTREME_RATIOS)
def test_extreme_parameters_agree_with_the_numerical_integration(rho_v, rho_l):
    """Closed forms and V against ``integrate_characteristic`` at extreme parameters.

    For terminal angles across (0, a), retro times up to 0.999 of the end of
    validity: the integrated state equals ``retro_state`` to 1e-9 r_d (plus the
    integrator's 1e-12 V_r τ drift over very long trajectories), and
    V(integrated state) equals τ to 1e-9 V(0) + μ(s) (|Δz| + 8 eps (r_d + V_r τ)) (the
    value's conditioning is |∇V| = μ; the constructed state is rounded to eps V_r τ).
    No warning or floating-point exception (overflow, invalid, divide) is raised, and
    nothing is inf or NaN.
    """
    game = Game.from_ratios(rho_v, rho_l)
    checked_rotation_range(game)
    rd = game.detection_radius
    v0 = rd / (game.evader_speed - game.pursuer_speed)
    a = math.acos(rho_v)
    s_all = a * np.array([1e-6, 0.01, 0.1, 0.3, 0.5, 0.7, 0.9, 0.99, 0.999999])
    s_all = np.append(s_all, rotation_range(game))  # the ends of the transition surface
    s_all = s_all[(s_all > 0) & (np.abs(np.cos(s_all)) > rho_v)]
    for s in s_all:
        with strict_numerics():
            end = float(c.end_of_validity(game, s))
        assert np.isfinite(end) and end > 0
        tau = end * np.linspace(0, 0.999, 12)
        ref = integrate_characteristic(game, float(s), tau)
        with strict_numerics():
            x, y = c.retro_state(game, s, tau)
            v_closed = game.value(x, y)
            v_num = game.value(ref.x, ref.y)
        for arr in (x, y, v_closed, v_num):
            assert np.all(np.isfinite(arr))
        dz = np.hypot(ref.x - x, ref.y - y)
        # the reference's own error grows with the length of the path it integrates
        # (rtol 1e-12 per step over V_r τ metres; τ reaches 2e9 s at ρ_v = 1 - 1e-9)
        assert np.all(dz <= 1e-9 * rd + 1e-12 * game.evader_speed * tau), (s, dz.max())
        mu = float(mu_of(game, np.array(s)))
        # eq. (18) computes y as (r_d + τ V_d) cos s - τ V_r: for long trajectories
        # (τ ~ 1e9 s at ρ_v = 1 - 1e-9) the state itself carries ~eps V_r τ of rounding
        rounding = 8 * EPS * (rd + game.evader_speed * tau)
        tol = 1e-9 * v0 + mu * (dz + rounding)
        assert np.all(np.abs(v_num - tau) <= tol), (s, np.max(np.abs(v_num - tau) / tol))
        assert np.all(np.abs(v_closed - tau) <= 1e-9 * v0 + mu * rounding)


@pytest.mark.parametrize("rho_v", [0.999, 1 - 1e-6, 1 - 1e-9])
def test_exit_time_primary_keeps_its_precision_near_rho_v_one(rho_v):
    """exit_time_primary = 2 r_d (V_r c − V_d) / D with D = V_r² + V_d² − 2 V_r V_d c.

    Written as printed, D cancels catastrophically for ρ_v → 1 and s → 0, where
    D = (V_r − V_d)² + 2 V_r V_d (1 − c) is ~(1 − ρ_v)² V_r². The cancellation-free
    form (1 − c = 2 sin²(s/2)) is the reference; 1e-12 relative is asked.
    """
    game = Game.from_ratios(rho_v, 2.0)
    vr, vd, rd = game.evader_speed, game.pursuer_speed, game.detection_radius
    s = math.acos(rho_v) * np.array([1e-9, 1e-3, 0.1, 0.5, 0.9])
    cs = np.cos(s)
    ref = 2 * rd * (vr * cs - vd) / ((vr - vd) ** 2 + 4 * vr * vd * np.sin(s / 2) ** 2)
    with strict_numerics():
        got = c.exit_time_primary(game, s)
    assert np.all(np.abs(got - ref) <= 1e-12 * ref), np.abs(got - ref) / ref


@pytest.mark.parametrize("rho_v", [1 - 1e-6, 1 - 1e-9])
def test_rotation_range_terminates_quickly_near_rho_v_one(rho_v):
    """rotation_range must return promptly (here: within 1 s) for ρ_v close to 1."""
    game = Game.from_ratios(rho_v, 2.0)
    _rotation_range.cache_clear()
    try:
        with time_limit(1.0):
            s_c, s_d = rotation_range(game)
    except _Hang:
        pytest.fail(f"rotation_range did not return within 1 s for rho_v = {rho_v!r}")
    assert 0 < s_c <= s_d < math.acos(rho_v)
