"""Properties of the value over the parameters and the states: finiteness, symmetry,
Lipschitz bounds where they hold, scale laws, peak memory."""

from __future__ import annotations

import math
import tracemalloc

import numpy as np
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from ddr_escape import Game

from parameter_sets import GAMES
from robustness_helpers import (
    EPS,
    checked_rotation_range,
    disk_states,
    games_st,
    log_uniform,
    mu_of,
    strict_numerics,
)

# ---------------------------------------------------------------------------- 1. properties


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(game=games_st, seed=st.integers(0, 2**32 - 1))
def test_value_is_finite_nonnegative_and_symmetric(game, seed):
    """V is finite and >= 0 everywhere (inside, on and outside the circle), NaN only
    for non-finite input, and V(x, y) = V(−x, y) = V(x, −y) exactly."""
    checked_rotation_range(game)
    x, y = disk_states(game, 300, seed, r_max=1.5)
    rd = game.detection_radius
    th = np.random.default_rng(seed).uniform(0, 2 * np.pi, 40)
    x = np.concatenate([x, rd * np.sin(th), 0.5 * rd * np.sin(th), [0.0, 0.0, rd, -rd]])
    y = np.concatenate([y, rd * np.cos(th), np.zeros(40), [0.0, rd, 0.0, 0.0]])
    with strict_numerics():
        v = game.value(x, y)
        sol = game.solve(x, y)
    assert np.all(np.isfinite(v)) and np.all(v >= 0)
    assert np.array_equal(v, sol.value)
    assert np.all(v[np.hypot(x, y) > rd * (1 + 1e-12)] == 0)
    assert np.all(v[np.hypot(x, y) < rd * (1 - 1e-12)] > 0)
    assert np.array_equal(v, game.value(-x, y))
    assert np.array_equal(v, game.value(x, -y))
    assert np.array_equal(v, game.value(-x, -y))
    bad = np.array([np.nan, np.inf, -np.inf, 0.0, np.nan])
    vb = game.value(bad, np.array([0.0, 0.0, 0.0, np.inf, np.nan]))
    assert np.all(np.isnan(vb))


def test_gradient_norm_is_bounded_on_inner_disks():
    """|∇V| = μ(s(z)) <= L_ρ := 1/((V_r − V_d) sqrt(1 − ρ²/r_d²)) whenever |z| <= ρ < r_d.

    Derivation. Let z be a state with terminal angle s, c = |cos s|, and
    D(c) = V_r² + V_d² − 2 V_r V_d c = (V_r − V_d)² + 2 V_r V_d (1 − c).

    * On the primary line of s (eq. 18), |z|² = r_d² − 2τ r_d (V_r c − V_d) + τ² D,
      a convex quadratic in τ whose minimum over all τ is
      r_min² = r_d² (1 − (V_r c − V_d)² / D).
    * In the rotation phase (fold to x, y >= 0, s in (s_c, s_d) ⊂ (0, π/2)),
      w = z e^{iφ} moves on a vertical line: Re w = b cos s, Im w = R + V_d T with
      R = x_s sin s + y_s cos s >= 0, because the switch point (x_s, y_s) has x_s > 0
      and y_s >= 0 (the switch comes before the x-axis). So |z| grows during the
      rotation: |z| >= |z_s| >= r_min, z_s being a point of the primary line.

    Hence every state with terminal angle s has |z| >= r_min(s). If |z| <= ρ then
    (V_r c − V_d)² >= (1 − ρ²/r_d²) D >= (1 − ρ²/r_d²)(V_r − V_d)², i.e.
    μ(s) <= L_ρ. The bound is attained at the origin (s = 0, μ = 1/(V_r − V_d)).
    """
    for game in [*GAMES.values(), Game.from_ratios(0.999, 1000.0), Game.from_ratios(0.0, 1.001)]:
        rd, vr, vd = game.detection_radius, game.evader_speed, game.pursuer_speed
        for frac in (0.0, 0.3, 0.9, 0.999):
            rho = frac * rd
            x, y = disk_states(game, 4000, 11, r_max=frac)
            # the circle of radius ρ itself, where the bound is tightest
            th = np.linspace(0, 2 * np.pi, 721)
            x, y = np.append(x, rho * np.sin(th)), np.append(y, rho * np.cos(th))
            sol = game.solve(x, y)
            norm = np.hypot(sol.gradient_x, sol.gradient_y)
            bound = 1.0 / ((vr - vd) * math.sqrt(1.0 - frac**2))
            assert np.all(norm <= bound * (1 + 1e-9)), (game, frac, norm.max() / bound)
            assert np.allclose(norm, mu_of(game, sol.terminal_angle), rtol=1e-12)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    game=games_st,
    frac=st.floats(0.0, 0.999),
    seed=st.integers(0, 2**32 - 1),
)
def test_value_is_lipschitz_on_inner_disks(game, frac, seed):
    """|V(p) − V(q)| <= L_ρ |p − q| for p, q in the disk of radius ρ = frac · r_d.

    L_ρ = 1/((V_r − V_d) sqrt(1 − ρ²/r_d²)) bounds |∇V| on that disk (see
    :func:`test_gradient_norm_is_bounded_on_inner_disks`). The disk is convex, V is
    continuous inside the circle and C¹ off the axes and the transition surface,
    which a segment crosses finitely often; integrating ∇V along [p, q] gives the
    bound. Tolerance: rounding of V, 1e-13 V(0) (V(0) = r_d/(V_r − V_d)). As ρ → r_d
    the constant blows up, as it must: V is not Lipschitz near the boundary of the
    usable part and jumps across the non-usable arc.
    """
    checked_rotation_range(game)
    rd, vr, vd = game.detection_radius, game.evader_speed, game.pursuer_speed
    px, py = disk_states(game, 400, seed, r_max=frac)
    qx, qy = disk_states(game, 400, seed + 1, r_max=frac)
    # also short segments, where the bound is tight
    rng = np.random.default_rng(seed)
    k = 1e-6 * rd * rng.standard_normal((2, 400))
    lx, ly = px * (1 - 1e-6) + k[0], py * (1 - 1e-6) + k[1]
    inner = np.hypot(lx, ly) <= frac * rd
    px, py = np.concatenate([px, px[inner]]), np.concatenate([py, py[inner]])
    qx, qy = np.concatenate([qx, lx[inner]]), np.concatenate([qy, ly[inner]])
    lip = 1.0 / ((vr - vd) * math.sqrt(1.0 - frac**2))
    dv = np.abs(game.value(px, py) - game.value(qx, qy))
    v0 = rd / (vr - vd)
    assert np.all(dv <= lip * np.hypot(px - qx, py - qy) * (1 + 1e-9) + 1e-13 * v0)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(game=games_st, c_frac=st.floats(0.02, 1.0), seed=st.integers(0, 2**32 - 1))
def test_value_is_lipschitz_where_the_terminal_angle_stays_in_the_usable_part(
    game, c_frac, seed
):
    """On a convex set K of states with |cos s| >= c > ρ_v: |V(p) − V(q)| <= L_c |p − q|.

    L_c = 1/(V_r c − V_d): on K, |∇V| = μ(s) <= L_c, and V is continuous on K and C¹
    off finitely many curves (axes, transition surface), so the mean value inequality
    holds along each segment of K. Here K is a segment [p, q] itself; c is taken as
    the minimum of |cos s| over 129 points of the segment (a sampled minimum, so the
    constant is allowed 1e-6 relative slack), and segments are kept only if that c
    exceeds ρ_v + c_frac (1 − ρ_v). Tolerance: 1e-13 V(0) for rounding.
    """
    checked_rotation_range(game)
    rd, vr, vd, rv = game.detection_radius, game.evader_speed, game.pursuer_speed, game.rho_v
    px, py = disk_states(game, 60, seed)
    rng = np.random.default_rng(seed + 7)
    length = rd * 10.0 ** rng.uniform(-6, 0, 60)
    ang = rng.uniform(0, 2 * np.pi, 60)
    qx, qy = px + length * np.sin(ang), py + length * np.cos(ang)
    t = np.linspace(0, 1, 129)[:, None]
    sx, sy = px + t * (qx - px), py + t * (qy - py)
    inside = np.all(np.hypot(sx, sy) < rd, axis=0)
    cmin = np.min(np.abs(np.cos(game.solve(sx, sy).terminal_angle)), axis=0)
    keep = inside & (cmin >= rv + c_frac * (1 - rv))
    assume(np.any(keep))
    lip = 1.0 / (vr * cmin[keep] - vd)
    dv = np.abs(game.value(px[keep], py[keep]) - game.value(qx[keep], qy[keep]))
    dz = np.hypot(px - qx, py - qy)[keep]
    assert np.all(dv <= lip * dz * (1 + 1e-6) + 1e-13 * rd / (vr - vd))


def test_the_value_is_not_globally_lipschitz_near_the_boundary_of_the_usable_part():
    """Near the BUP the difference quotient is unbounded (V ~ sqrt of the distance)."""
    g = GAMES["paper"]
    a = np.arccos(g.rho_v)
    p = g.detection_radius * np.array([np.sin(a), np.cos(a)])
    quotients = []
    for h in (1e-4, 1e-6, 1e-8, 1e-10):
        q = p * (1 - h)
        quotients.append(float(g.value(*q) - g.value(*p)) / (h * g.detection_radius))
    assert all(b > 5 * a_ for a_, b in zip(quotients[:-1], quotients[1:], strict=True))


def _scale_tolerance(game: Game, sol) -> np.ndarray:
    """1e-12 relative plus the conditioning 8 eps r_d μ(s) (the state is rounded)."""
    return 1e-12 * sol.value + 8 * EPS * game.detection_radius * mu_of(game, sol.terminal_angle)


@settings(max_examples=50, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(game=games_st, k=log_uniform(1e-3, 1e3), seed=st.integers(0, 2**32 - 1))
def test_scale_laws(game, k, seed):
    """Lengths × k ⇒ V × k; both speeds × k ⇒ V / k (to 1e-12 relative + conditioning)."""
    checked_rotation_range(game)
    x, y = disk_states(game, 400, seed, r_max=1.05)
    sol = game.solve(x, y)
    tol = _scale_tolerance(game, sol)
    longer = Game(game.evader_speed, game.pursuer_speed, k * game.half_axle,
                  k * game.detection_radius)
    checked_rotation_range(longer)
    # x, y scaled by k move by ~eps r_d k: allow the same conditioning on the scaled game
    v_long = longer.value(k * x, k * y)
    assert np.all(np.abs(v_long - k * sol.value) <= k * tol * 2), np.max(
        np.abs(v_long - k * sol.value) / (k * tol)
    )
    faster = Game(k * game.evader_speed, k * game.pursuer_speed, game.half_axle,
                  game.detection_radius)
    checked_rotation_range(faster)
    v_fast = faster.value(x, y)
    assert np.all(np.abs(v_fast - sol.value / k) <= tol / k * 2)


# ---------------------------------------------------------------------------- 4. memory


def peak_extra_bytes_per_state(game: Game, n: int, seed: int = 0) -> float:
    """Peak memory (tracemalloc) of game.value on n states, beyond inputs and output."""
    x, y = disk_states(game, n, seed, r_max=1.1)
    game.value(x[:10], y[:10])  # warm caches (rotation_range)
    tracemalloc.start()
    try:
        tracemalloc.reset_peak()
        base = tracemalloc.get_traced_memory()[0]
        out = game.value(x, y)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    return (peak - base - out.nbytes) / n


def test_value_peak_memory_is_small():
    """Below 100 bytes per state beyond the output, for 2·10^6 states (issue 7)."""
    per_state = peak_extra_bytes_per_state(GAMES["paper"], 2_000_000)
    assert per_state < 100, per_state
