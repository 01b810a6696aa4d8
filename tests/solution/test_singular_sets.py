"""The value, the gradient and the feedback on every singular set, and the scalar and
vectorised paths agreeing there and next to the terminal circle."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ddr_escape import Game, Region
from ddr_escape.solution._feedback import feedback

from robustness_helpers import (
    EPS,
    SINGULAR_GAMES,
    mu_of,
    singular_states,
    strict_numerics,
)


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
