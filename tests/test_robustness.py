"""Robustness of the exact solution (issue 7).

Property tests over the parameters and the states, every singular set, extreme
parameters against the independent numerical integration, peak memory, and bad
input. Notation as in docs/paper-notes.md: s is the terminal angle of a state
(``game.solve(x, y).terminal_angle``), c = |cos s|, μ(s) = 1/(V_r c − V_d) is the
norm of the value's gradient, a = arccos ρ_v the half-width of a usable arc.
"""

from __future__ import annotations

import contextlib
import math
import signal
import tracemalloc
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from ddr_escape import Game, Region
from ddr_escape import construction as c
from ddr_escape.feedback import feedback
from ddr_escape.integration import integrate_characteristic
from ddr_escape.value import _rotation_range, rotation_range

from parameter_sets import GAMES

EPS = np.finfo(float).eps

# ---------------------------------------------------------------------------- helpers


@contextlib.contextmanager
def strict_numerics():
    """Every warning is an error, and so is every floating-point exception but underflow.

    (Underflow to a subnormal or zero is harmless, and numpy ignores it by default.)
    """
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with np.errstate(all="raise", under="ignore"):
            yield


class _Hang(Exception):
    pass


@contextlib.contextmanager
def time_limit(seconds: float):
    """Raise ``_Hang`` if the block runs longer than ``seconds`` (SIGALRM, main thread)."""

    def handler(signum, frame):
        raise _Hang

    old = signal.signal(signal.SIGALRM, handler)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


_HANGS: dict[Game, str] = {}


def checked_rotation_range(game: Game, seconds: float = 2.0) -> tuple[float, float]:
    """``rotation_range(game)``, failing the test (once per game) if it does not return.

    ``rotation_range`` (value.py) steps ``hi`` down from arccos ρ_v one ulp at a time until
    |cos hi| > ρ_v. Near ρ_v = 1 one ulp of hi moves cos hi by far less than one ulp
    of cos, so the loop needs ~1e-16 / (sin a · ulp(a)) iterations: 4e5 for
    ρ_v = 1 − 1e-6, ~4e8 (hours) for ρ_v = 1 − 1e-9. Every value()/solve() of a
    rotation-region state goes through it.
    """
    if game in _HANGS:
        pytest.fail(_HANGS[game])
    try:
        with time_limit(seconds):
            return rotation_range(game)
    except _Hang:
        _HANGS[game] = (
            f"rotation_range({game}) did not return within {seconds} s (rho_v = "
            f"{game.rho_v!r}): the nextafter loop of rotation_range does not terminate in time"
        )
        pytest.fail(_HANGS[game])


def log_uniform(lo: float, hi: float):
    return st.floats(math.log10(lo), math.log10(hi)).map(lambda e: 10.0**e)


# The parameter space of issue 7: ρ_v in [0, 0.999], ρ_l in (1, 1000], and the scale
# (V_r, b) over six decades each.
rho_v_st = st.one_of(st.just(0.0), st.just(0.999), st.floats(0.0, 0.999))
rho_l_st = st.one_of(st.just(1.0 + 1e-6), st.just(1000.0), log_uniform(1.0 + 1e-6, 1000.0))
games_st = st.builds(
    Game.from_ratios,
    rho_v=rho_v_st,
    rho_l=rho_l_st,
    evader_speed=log_uniform(1e-3, 1e3),
    half_axle=log_uniform(1e-3, 1e3),
)


def disk_states(game: Game, n: int, seed: int, r_max: float = 1.0):
    """n states uniform (by area) in the disk of radius r_max · r_d."""
    rng = np.random.default_rng(seed)
    r = r_max * game.detection_radius * np.sqrt(rng.uniform(0, 1, n))
    th = rng.uniform(0, 2 * np.pi, n)
    return r * np.sin(th), r * np.cos(th)


def mu_of(game: Game, s: np.ndarray) -> np.ndarray:
    """μ(s) = 1/(V_r |cos s| − V_d); 0 where s is NaN (the game is over)."""
    with np.errstate(divide="ignore"):
        m = 1.0 / (game.evader_speed * np.abs(np.cos(s)) - game.pursuer_speed)
    return np.where(np.isnan(s), 0.0, m)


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


# ---------------------------------------------------------------------------- 2. singular sets

EXTREME_GAMES = {
    "rho_v=0": Game.from_ratios(0.0, 2.0),
    "rho_v=0,rho_l=1+1e-6": Game.from_ratios(0.0, 1.0 + 1e-6),
    "rho_v=0.999": Game.from_ratios(0.999, 2.0),
    "rho_v=0.999,rho_l=1000": Game.from_ratios(0.999, 1000.0),
    "rho_v=0.999,rho_l=1.001": Game.from_ratios(0.999, 1.001),
    "rho_v=1-1e-9": Game.from_ratios(1 - 1e-9, 2.0),
    "rho_l=1+1e-6": Game.from_ratios(0.5, 1.0 + 1e-6),
    "rho_l=1.001": Game.from_ratios(0.5, 1.001),
    "rho_l=1000": Game.from_ratios(0.6, 1000.0),
    "tiny": Game(1e-3, 5e-4, 1e-3, 3e-3),
    "huge": Game(1e3, 2e2, 1e3, 5e3),
}
SINGULAR_GAMES = {**GAMES, **EXTREME_GAMES}


def singular_states(game: Game, perturb: bool = True) -> tuple[np.ndarray, np.ndarray, list]:
    """States on every singular set, and (if ``perturb``) within 1e-12 r_d of them.

    The axes (dispersal surface = x-axis), the circle of radius b, the transition
    surface, the terminal circle, the boundary of the usable part and the origin.
    Returns x, y and a label per state.
    """
    rd, b = game.detection_radius, game.half_axle
    pts: list[tuple[float, float, str]] = [(0.0, 0.0, "origin")]
    for t in np.linspace(0, 1, 9):
        for x, y in ((t * rd, 0.0), (-t * rd, 0.0)):
            pts.append((x, y, "x-axis"))
        for x, y in ((0.0, t * rd), (0.0, -t * rd)):
            pts.append((x, y, "y-axis"))
    for x, y in ((b, 0.0), (-b, 0.0)):
        pts.append((x, y, "x-axis at b"))
    th = np.linspace(0, 2 * np.pi, 49)
    for r, name in ((b, "circle b"), (rd, "terminal circle")):
        pts += [(r * math.sin(t), r * math.cos(t), name) for t in th]
    a = math.acos(game.rho_v)
    for ang in (a, math.pi - a, math.pi + a, -a):
        pts.append((rd * math.sin(ang), rd * math.cos(ang), "BUP"))
    s_c, s_d = checked_rotation_range(game)
    if s_d > s_c:
        s = np.linspace(s_c, s_d, 17)
        s = np.concatenate([s, np.pi - s, np.pi + s, 2 * np.pi - s])
        s = s[game.in_usable_part(s) & (np.abs(np.sin(s)) > 0)]
        xs, ys = c.switch_state(game, s)
        pts += [(float(x), float(y), "transition") for x, y in zip(xs, ys, strict=True)]
    x = np.array([p[0] for p in pts])
    y = np.array([p[1] for p in pts])
    labels = [p[2] for p in pts]
    if perturb:
        d = 1e-12 * rd
        xs_, ys_, ls_ = [x], [y], list(labels)
        for dx, dy in ((d, 0), (-d, 0), (0, d), (0, -d)):
            xs_.append(x + dx)
            ys_.append(y + dy)
            ls_ += [f"{lab} + ({dx:.0e}, {dy:.0e})" for lab in labels]
        for f in (1 + 1e-12, 1 - 1e-12):
            xs_.append(x * f)
            ys_.append(y * f)
            ls_ += [f"{lab} × {f!r}" for lab in labels]
        x, y, labels = np.concatenate(xs_), np.concatenate(ys_), ls_
    return x, y, labels


@pytest.mark.parametrize("name", list(SINGULAR_GAMES))
def test_everything_is_defined_on_the_singular_sets(name):
    """Value, region, gradient and controls are finite there, with no warning raised."""
    game = SINGULAR_GAMES[name]
    x, y, labels = singular_states(game)
    with strict_numerics():
        v = game.value(x, y)
        sol = game.solve(x, y)
        lower = game.solve(x, y, dispersal="lower")
        reg = game.region(x, y)
        _, gx, gy = game.value_and_gradient(x, y)
        u1, u2, v1, v2 = feedback(game, x, y)
    for arr in (v, sol.value, lower.value, gx, gy, u1, u2, v1, v2,
                sol.rotation_time, sol.translation_time, sol.rotation_rate):
        bad = ~np.isfinite(arr)
        assert not np.any(bad), [labels[i] for i in np.nonzero(bad)[0][:5]]
    assert np.all(v >= 0)
    assert np.array_equal(v, sol.value) and np.array_equal(v, lower.value)
    assert np.all(np.isin(reg, [int(r) for r in Region if r != Region.INVALID]))
    assert np.all(np.abs(u1) == game.evader_speed) and np.all(np.abs(u2) == game.evader_speed)
    # the gradient's norm is μ(s) wherever the game is not over
    live = sol.region != Region.ESCAPED
    norm = np.hypot(gx, gy)[live]
    mu = mu_of(game, sol.terminal_angle[live])
    # μ = 1/(V_r c − V_d) loses eps V_r μ relative to the rounding of c near the BUP
    assert np.all(np.abs(norm - mu) <= 1e-12 * mu + 4 * EPS * game.evader_speed * mu * mu)


def test_pursuer_heading_is_in_its_documented_range_on_the_singular_sets():
    """feedback documents v2 in [0, 2π); np.mod(-tiny, 2π) rounds to 2π exactly.

    Reproducer: feedback(Game.paper(), 2.4492935982947064e-16, -2.0) (the point
    r_d (sin π, cos π) of the circle) returns v2 == 2π, vectorised and scalar alike.
    """
    bad = []
    for name, game in SINGULAR_GAMES.items():
        if game.rho_v > 0.9999:
            continue  # rotation_range hangs there (see checked_rotation_range)
        x, y, labels = singular_states(game)
        v2 = feedback(game, x, y)[3]
        sca = np.array([feedback(game, float(a), float(b))[3] for a, b in zip(x, y, strict=True)])
        for arr, path in ((v2, "vectorised"), (sca, "scalar")):
            wrong = np.nonzero(~((arr >= 0) & (arr < 2 * np.pi)))[0]
            bad += [(name, path, labels[i], float(x[i]), float(y[i])) for i in wrong[:1]]
    assert not bad, bad[:6]


@pytest.mark.parametrize("name", list(SINGULAR_GAMES))
def test_scalar_and_vectorised_feedback_agree_on_the_singular_sets(name):
    """The scalar fast path (Python floats) and the vectorised call agree there.

    The wheel speeds must be equal; the pursuer's heading v2 = φ + π to 1e-9 rad, or
    1e-6 rad within 1e-12 r_d of the boundary of the usable part, where φ = s is
    ill-conditioned (V grows like the square root of the distance to the BUP, and
    the two paths round the state onto the circle differently).
    """
    game = SINGULAR_GAMES[name]
    x, y, labels = singular_states(game)
    with strict_numerics():
        vec = feedback(game, x, y)
        sca = [feedback(game, float(a), float(b)) for a, b in zip(x, y, strict=True)]
    sca = np.array(sca, dtype=float).T
    assert np.all(np.isfinite(sca))
    for k in range(3):
        bad = vec[k] != sca[k]
        assert not np.any(bad), [(labels[i], x[i], y[i]) for i in np.nonzero(bad)[0][:5]]
    dv2 = np.abs(np.angle(np.exp(1j * (vec[3] - sca[3]))))
    r = np.hypot(x, y)
    with np.errstate(invalid="ignore"):
        near_bup = (np.abs(np.abs(y) / r - game.rho_v) < 1e-9) & (
            np.abs(r - game.detection_radius) < 1e-9 * game.detection_radius
        )
    bad = dv2 > np.where(near_bup, 1e-6, 1e-9)
    assert not np.any(bad), [
        (labels[i], float(x[i]), float(y[i]), float(dv2[i])) for i in np.nonzero(bad)[0][:5]
    ]


@pytest.mark.parametrize("ratios", [(0.6, 2.0), (0.6, 1000.0), (0.3, 5.0), (0.9, 1.05)])
def test_scalar_and_vectorised_feedback_agree_within_rounding_of_the_terminal_circle(ratios):
    """States r_d (sin t, cos t) (1 + k eps), k = 0..6: the two paths must agree.

    Both paths count states up to 4 ulp outside the circle as on it, so they must
    classify and solve them alike: wheel speeds equal, v2 to 1e-9 rad (1e-6 rad
    within 1e-6 of the BUP, see the singular-set test).
    """
    game = Game.from_ratios(*ratios)
    rd = game.detection_radius
    t = np.linspace(0, 2 * np.pi, 1201)
    t = np.concatenate([t, np.arccos(game.rho_v) + np.array([1e-12, 1e-15, -1e-15])])
    bad = []
    for k in range(7):
        f = 1 + k * EPS
        x, y = rd * np.sin(t) * f, rd * np.cos(t) * f
        vec = feedback(game, x, y)
        sca = np.array([feedback(game, float(a), float(b)) for a, b in zip(x, y, strict=True)]).T
        dv2 = np.abs(np.angle(np.exp(1j * (vec[3] - sca[3]))))
        near_bup = np.abs(np.abs(np.cos(t)) - game.rho_v) < 1e-6
        wrong = (vec[0] != sca[0]) | (vec[1] != sca[1]) | (dv2 > np.where(near_bup, 1e-6, 1e-9))
        bad += [(k, float(x[i]), float(y[i]), float(dv2[i])) for i in np.nonzero(wrong)[0]]
    assert not bad, (len(bad), bad[:4])


def test_scalar_feedback_next_to_the_boundary_of_the_usable_part():
    """Reproducer: 1 ulp outside the circle after the scalar path's projection.

    (800.0000000000009, 600.0000000000001) lies 8e-13 m (< 4 ulp) outside r_d = 1000,
    next to the BUP of ρ_v = 0.6. The vectorised path projects it onto the circle and
    nudges it inside (value._onto_circle); the scalar path scales it by r_d/r only,
    which leaves it 1.1e-13 m outside, and solve_folded then takes the rotation branch
    (V = 0.75 s instead of 1.9e-5 s) and returns a costate angle off by 3e-4 rad.
    """
    game = Game.from_ratios(0.6, 1000.0)
    x, y = 800.0000000000009, 600.0000000000001
    vec = feedback(game, np.array([x]), np.array([y]))
    sca = feedback(game, x, y)
    assert sca[0] == vec[0][0] and sca[1] == vec[1][0]
    assert abs(math.remainder(float(sca[3]) - float(vec[3][0]), 2 * math.pi)) < 1e-6


def _evader_switches(controls: np.ndarray) -> int:
    """Changes of (u1, u2) between consecutive samples."""
    u = controls[:, :2]
    return int(np.count_nonzero(np.any(u[1:] != u[:-1], axis=1)))


SIMULATION_GAMES = ["paper", "stationary", "fast_region", "large_l", "rho_v=0.999",
                    "rho_l=1.001", "rho_l=1000"]


def _simulate_from(game: Game, x: float, y: float):
    """Optimal vs optimal from reduced (x, y), exactly: the evader at the origin heading
    along world +x (θ_e = 0) gives x = −(y_p − y_e), y = x_p − x_e with no rounding."""
    from ddr_escape.simulation import simulate

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        return simulate(game, (float(y), -float(x), 0.0, 0.0, 0.0), samples=50)


@pytest.mark.parametrize("name", SIMULATION_GAMES)
def test_simulations_from_the_singular_sets_do_not_chatter(name):
    """Optimal vs optimal from singular states: at most one evader control switch.

    Optimal play is a rotation in place followed by a full-speed translation (the
    second switch the switching functions would call for never comes before the end
    of validity, docs/paper-notes.md gap 3), so the evader's (u1, u2) changes at most
    once between consecutive samples of ``result.controls``. On the dispersal surface
    the documented choice (upper arc) is one of the two optimal plays, so the same
    bound holds: the state leaves the surface at once and the choice is not revisited.
    From states strictly inside the disk the escape time equals V to 1e-9 (1 + V) s
    plus 1e-6 r_d μ(s) (the conditioning near the BUP). A crash counts as a failure.
    """
    pytest.importorskip("ddr_escape.simulation")
    game = SINGULAR_GAMES[name]
    x, y, labels = singular_states(game)
    sol = game.solve(x, y)
    live = np.nonzero(sol.region != Region.ESCAPED)[0]
    live = np.random.default_rng(0).choice(live, size=min(live.size, 60), replace=False)
    crashes, chatter, late = [], [], []
    for i in live:
        where = (labels[i], float(x[i]), float(y[i]))
        try:
            res = _simulate_from(game, x[i], y[i])
        except Exception as exc:  # noqa: BLE001 - collect them all, report below
            crashes.append((*where, repr(exc)))
            continue
        n = _evader_switches(res.controls)
        if n > 1:
            chatter.append((*where, n))
        if math.hypot(x[i], y[i]) < game.detection_radius * (1 - 1e-9):
            mu = float(mu_of(game, sol.terminal_angle[i]))
            tol = 1e-9 * (1 + float(sol.value[i])) + 1e-6 * mu * game.detection_radius
            if not res.escaped or abs(res.escape_time - float(sol.value[i])) > tol:
                late.append((*where, res.escape_time, float(sol.value[i])))
    assert not (crashes or chatter or late), (crashes[:3], chatter[:3], late[:3])


def test_simulation_and_value_agree_on_the_terminal_circle():
    """value() counts states within 4 ulp outside the circle as on it (V > 0 on the
    non-usable arc); simulate() uses the same rule for a game that is over at t = 0.

    This state is r_d (sin 120°, cos 120°) rounded: the boundary of the usable part
    of this game (|cos s| = ρ_v), where |∇V| = μ is unbounded, so V is ~1e-7 s of
    pure rounding and the two may differ by that much."""
    game = GAMES["large_l"]
    x, y = 17.320508075688775, -9.999999999999996  # r_d (sin 120°, cos 120°), rounded
    v = float(game.value(x, y))
    assert v > 0  # on the non-usable arc: the limit from inside
    res = _simulate_from(game, x, y)
    assert res.escape_time == pytest.approx(v, abs=1e-6)


# ---------------------------------------------------------------------------- 3. extreme parameters


EXTREME_RATIOS = [
    (0.0, 1.0 + 1e-6), (0.0, 1.001), (0.0, 2.0), (0.0, 1000.0),
    (0.999, 1.0 + 1e-6), (0.999, 1.001), (0.999, 2.0), (0.999, 1000.0),
    (1 - 1e-9, 1.001), (1 - 1e-9, 2.0), (1 - 1e-9, 1000.0),
    (0.5, 1.0 + 1e-6), (0.5, 1.001), (0.5, 1000.0),
]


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


# ---------------------------------------------------------------------------- 5. input


PAPER = GAMES["paper"]


@pytest.mark.parametrize(
    ("bad", "kind"),
    [
        (1j, "complex"),
        (np.array([1 + 2j]), "complex"),
        (np.array([1.0, None], dtype=object), "object"),
        (np.array([1.0], dtype=object), "object"),
        ("1.0", "string"),
        (np.array(["a"]), "string"),
        (b"1", "bytes"),
        ([[1.0, 2.0], [3.0]], ""),
        (None, "object"),
        ({"x": 1}, "object"),
    ],
)
@pytest.mark.parametrize("which", ["x", "y"])
def test_bad_state_input_raises_value_error_naming_the_parameter(bad, kind, which):
    args = {"x": 0.5, "y": 0.5, which: bad}
    for fn in (PAPER.value, PAPER.solve, PAPER.region, PAPER.value_and_gradient,
               lambda x, y: feedback(PAPER, x, y)):
        with pytest.raises(ValueError, match=rf"\b{which}\b.*{kind}"):
            fn(args["x"], args["y"])


def test_shape_mismatch_names_both_parameters():
    for fn in (PAPER.value, PAPER.solve, lambda x, y: feedback(PAPER, x, y)):
        with pytest.raises(ValueError, match=r"x \(3,\), y \(2,\)"):
            fn(np.zeros(3), np.zeros(2))
        with pytest.raises(ValueError, match="broadcast"):
            fn(np.zeros((0, 3)), np.zeros(2))


def test_non_finite_states_give_nan():
    x = np.array([np.nan, np.inf, -np.inf, 0.0, 0.0, 0.0, np.nan])
    y = np.array([0.0, 0.0, 0.0, np.nan, np.inf, -np.inf, np.inf])
    with strict_numerics():
        v = PAPER.value(x, y)
        sol = PAPER.solve(x, y)
        fb = feedback(PAPER, x, y)
    assert np.all(np.isnan(v)) and np.all(np.isnan(sol.value))
    assert np.all(sol.region == Region.INVALID)
    assert np.all(np.isnan(sol.gradient_x)) and np.all(np.isnan(sol.gradient_y))
    for arr in fb:
        assert np.all(np.isnan(arr))
    for a, b in zip(x, y, strict=True):
        with strict_numerics():
            assert np.all(np.isnan(feedback(PAPER, float(a), float(b))))
            assert np.isnan(PAPER.value(float(a), float(b)))


def test_accepted_array_kinds_and_shapes():
    ref = PAPER.value(np.array([0.0, 1.0, 0.5]), np.array([1.0, 0.0, 0.5]))
    # lists, tuples, integer and boolean arrays, numpy scalars, 0-d arrays
    assert np.array_equal(PAPER.value([0, 1, 0.5], (1, 0, 0.5)), ref)
    assert np.array_equal(PAPER.value(np.array([0, 1]), np.array([1, 0])), ref[:2])
    assert np.array_equal(PAPER.value(np.array([0, 1], np.int8), np.array([1, 0], np.uint64)),
                          ref[:2])
    assert np.array_equal(PAPER.value(np.array([False, True]), np.array([True, False])),
                          ref[:2])
    assert np.array_equal(PAPER.value(np.float32(0.5), np.float32(0.5)), ref[2])
    v = PAPER.value(np.array(0.5), np.array(0.5))
    assert v.shape == () and v == ref[2]
    assert PAPER.value(0.5, 0.5).shape == ()
    # empty inputs keep their shapes
    for shape in [(0,), (0, 3), (3, 0), (2, 0, 4)]:
        z = np.zeros(shape)
        assert PAPER.value(z, z).shape == shape
        sol = PAPER.solve(z, 0.0)
        assert sol.value.shape == shape and sol.region.shape == shape
        assert all(a.shape == shape for a in feedback(PAPER, z, z))
    assert PAPER.value(np.zeros((0, 3)), np.zeros(3)).shape == (0, 3)
    # broadcasting
    assert PAPER.value(np.zeros((3, 1)), np.zeros((1, 4))).shape == (3, 4)
    # non-contiguous and read-only views
    big = np.linspace(-1, 1, 40).reshape(4, 10)
    big.setflags(write=False)
    assert np.array_equal(PAPER.value(big[:, ::3], big[:, ::3].T.T),
                          PAPER.value(big[:, ::3].copy(), big[:, ::3].copy()))
    # scalar feedback: Python and numpy scalars and ints take the fast path, bools do not
    for a, b in ((0.5, 0.5), (np.float64(0.5), np.float32(0.5)), (1, 0), (np.int64(1), 0)):
        out = feedback(PAPER, a, b)
        ref_out = feedback(PAPER, np.array([float(a)]), np.array([float(b)]))
        assert all(o.shape == () for o in out)
        assert [float(o) for o in out[:3]] == [float(r[0]) for r in ref_out[:3]]
    assert all(np.shape(o) == () for o in feedback(PAPER, True, False))


def test_state_is_not_modified():
    x = np.array([0.5, -1.5, 2.5, np.nan])
    y = np.array([-0.2, 0.0, 0.1, 0.0])
    x0, y0 = x.copy(), y.copy()
    PAPER.value(x, y)
    PAPER.solve(x, y)
    feedback(PAPER, x, y)
    assert np.array_equal(x, x0, equal_nan=True) and np.array_equal(y, y0)


GOOD = {"evader_speed": 1.0, "pursuer_speed": 0.5, "half_axle": 1.0, "detection_radius": 2.0}


@pytest.mark.parametrize("name", list(GOOD))
@pytest.mark.parametrize(
    "bad", [None, "1.0", True, False, np.bool_(True), 1j, np.nan, np.inf, -np.inf, [1.0],
            np.array([1.0])],
)
def test_game_rejects_non_numbers_naming_the_parameter(name, bad):
    with pytest.raises(ValueError, match=name):
        Game(**{**GOOD, name: bad})


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"evader_speed": 0.0}, "evader_speed"),
        ({"evader_speed": -1.0}, "evader_speed"),
        ({"pursuer_speed": -0.1}, "pursuer_speed"),
        ({"pursuer_speed": 1.0}, "pursuer_speed"),
        ({"pursuer_speed": 2.0}, "pursuer_speed"),
        ({"half_axle": 0.0}, "half_axle"),
        ({"half_axle": -1.0}, "half_axle"),
        ({"detection_radius": 1.0}, "detection_radius"),
        ({"detection_radius": 0.5}, "detection_radius"),
        ({"half_axle": 3.0}, "detection_radius"),
        ({"evader_speed": np.float32(0.4)}, "pursuer_speed"),
        ({"half_axle": np.int64(-2)}, "half_axle"),
    ],
)
def test_game_rules_name_the_parameter(kwargs, name):
    with pytest.raises(ValueError, match=name):
        Game(**{**GOOD, **kwargs})


def test_game_accepts_numpy_scalars_and_ints():
    g = Game(np.float32(1.0), np.int64(0), np.float64(1.0), 2)
    assert all(type(getattr(g, k)) is float for k in GOOD)
    assert g == Game(1.0, 0.0, 1.0, 2.0)
    g = Game(1, np.float16(0.5), np.uint8(1), np.int32(3))
    assert g.rho_v == 0.5 and g.rho_l == 3.0


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"rho_v": 1.0}, "rho_v"),
        ({"rho_v": -0.1}, "rho_v"),
        ({"rho_v": np.nan}, "rho_v"),
        ({"rho_v": None}, "rho_v"),
        ({"rho_v": True}, "rho_v"),
        ({"rho_v": "0.5"}, "rho_v"),
        ({"rho_l": 1.0}, "rho_l"),
        ({"rho_l": 0.5}, "rho_l"),
        ({"rho_l": np.inf}, "rho_l"),
        ({"rho_l": None}, "rho_l"),
        ({"evader_speed": 0.0}, "evader_speed"),
        ({"evader_speed": "1"}, "evader_speed"),
        ({"half_axle": -1.0}, "half_axle"),
        ({"half_axle": False}, "half_axle"),
    ],
)
def test_from_ratios_names_the_parameter(kwargs, name):
    args = {"rho_v": 0.5, "rho_l": 2.0, **kwargs}
    with pytest.raises(ValueError, match=name):
        Game.from_ratios(**args)


def test_from_ratios_extremes_are_valid_games():
    for rv, rl in EXTREME_RATIOS:
        g = Game.from_ratios(rv, rl)
        assert g.pursuer_speed < g.evader_speed and g.half_axle < g.detection_radius
