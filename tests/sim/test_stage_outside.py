"""The optimal pursuer's stage outside the disk: the primary closed form continued.

A trial step that leaves the disk evaluates its late stages outside the circle. There the
game is over and the solution's feedback heads the pursuer at the robot, which meets the
inside field with a kink: the step's error estimate rejected such steps several times per
play. The optimal strategies read instead the inside field's analytic continuation
(:func:`ddr_escape.solution._kernel_outside.outside_heading_one`), in all four of their forms (the
compiled stage, the plain-float twin, ``one`` and ``many``); the game's own feedback and
value are unchanged.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from ddr_escape import Game
from ddr_escape.model._frames import reduced_to_realistic
from ddr_escape.sim._flow_kernels import _pair_forms
from ddr_escape.sim._pair import Pair
from ddr_escape.sim._stage_controls import _reduced_at
from ddr_escape.sim._strategies import OptimalPursuer, optimal_controls
from ddr_escape.solution import _kernel as kernel
from ddr_escape.solution._feedback import realistic_feedback
from ddr_escape.solution._guess import game_constants
from ddr_escape.solution._kernel_outside import outside_heading_one

GAMES = {"paper": Game.paper(), "rho_v=0.95": Game(1.0, 0.95, 1.0, 2.0),
         "rho_l=100": Game(1.0, 0.6, 1.0, 100.0), "scaled": Game(3.0, 1.2, 0.5, 7.0)}


def _usable_angles(game: Game) -> np.ndarray:
    """Angles β from the y-axis inside the usable part (cos β > ρ_v), away from its ends."""
    top = math.acos(game.pursuer_speed / game.evader_speed)
    return np.array([0.05, 0.3, 0.6]) * top


def _heading(game: Game, x: float, y: float) -> float:
    """The optimal pursuer's reduced heading angle atan2(p_x, p_y) of the stage's field."""
    _, rho, _, _ = game_constants(game)
    px, py = outside_heading_one(x, y, game.half_axle, game.detection_radius, rho,
                                        True)
    if math.isnan(px):
        play = kernel.play_controls_one(x, y, game.evader_speed, game.pursuer_speed,
                                        game.half_axle, game.detection_radius, rho,
                                        *game_constants(game)[2:], True, None)
        px, py = play[3], play[4]
    return math.atan2(px, py)


@pytest.mark.parametrize("name", list(GAMES))
def test_the_continued_heading_extrapolates_the_inside_field(name):
    """Across the circle the stage's heading is one smooth function: its value outside is
    the cubic extrapolation of four values inside to O(h⁴) (the gap falls by 4⁴ = 256 when
    h falls by 4; the old "game over" heading -(x, y)/r missed it by O(h)), on every
    quadrant's usable arc."""
    game = GAMES[name]
    rd = game.detection_radius
    for beta in _usable_angles(game):
        for sx in (1.0, -1.0):
            for sy in (1.0, -1.0):
                def at(r, sx=sx, sy=sy, beta=beta):
                    return _heading(game, sx * r * math.sin(beta), sy * r * math.cos(beta))

                def gap(h, at=at):
                    inside = np.unwrap([at(rd - k * h) for k in (4, 3, 2, 1)])
                    # Lagrange's cubic through r_d - 4h .. r_d - h, at r_d + h
                    cubic = -inside[0] * 4 + inside[1] * 15 - inside[2] * 20 + inside[3] * 10
                    return abs(math.remainder(at(rd + h) - cubic, 2 * math.pi))
                # (the field's length scale: the distance to the usable arc's end, where the
                # root of eq. (18) turns complex)
                h = 1e-3 * rd * (math.cos(beta) - game.pursuer_speed / game.evader_speed)
                over = math.atan2(-sx * math.sin(beta), -sy * math.cos(beta))
                kink = abs(math.remainder(at(rd + h) - over, 2 * math.pi))
                assert gap(h) <= 1e-2 * kink, (beta, sx, sy, gap(h), kink)
                assert gap(h / 4) <= gap(h) / 100 + 1e-12, (beta, sx, sy, gap(h), gap(h / 4))


@pytest.mark.parametrize("name", list(GAMES))
def test_the_continuation_starts_at_the_games_answer_on_the_circle(name):
    """Next to the circle the continued heading is -(x, y)/r, play_one's there (to a few
    ulps of the gap); inside and within play_one's rounding of the circle it is not defined
    (NaN), nor beyond the usable part, nor far outside, nor for non-finite states."""
    game = GAMES[name]
    _, rho, _, _ = game_constants(game)
    b, rd = game.half_axle, game.detection_radius
    for beta in _usable_angles(game):
        r = rd * (1 + 1e-10)
        x, y = r * math.sin(beta), r * math.cos(beta)
        px, py = outside_heading_one(x, y, b, rd, rho, True)
        assert math.hypot(px, py) == pytest.approx(1.0, abs=4e-16)
        assert px == pytest.approx(-math.sin(beta), abs=1e-9)
        assert py == pytest.approx(-math.cos(beta), abs=1e-9)
        for inside in (0.5 * rd, rd, rd * (1 + 2e-16)):
            got = outside_heading_one(inside * math.sin(beta), inside * math.cos(beta),
                                             b, rd, rho, True)
            assert all(math.isnan(v) for v in got)
    top = math.acos(rho)
    for x, y in [(1.01 * rd * math.sin(top + 0.1), 1.01 * rd * math.cos(top + 0.1)),
                 (1.01 * rd, 0.0), (0.0, -2.5 * rd), (math.nan, rd), (math.inf, 0.0)]:
        assert all(math.isnan(v) for v in outside_heading_one(x, y, b, rd, rho, True))


def _outside_states(game: Game, n: int, seed: int) -> np.ndarray:
    """Realistic states whose reduced state lies up to 5 % of r_d outside the circle,
    around it (the usable arcs and the rest), any heading."""
    rng = np.random.default_rng(seed)
    rd = game.detection_radius
    r = rd * (1 + rng.uniform(1e-9, 0.05, n))
    a = rng.uniform(0.0, 2 * np.pi, n)
    th = rng.uniform(0.0, 2 * np.pi, n)
    xp, yp = reduced_to_realistic(r * np.sin(a), r * np.cos(a), 0.0, 0.0, th)
    return np.column_stack([xp, yp, np.zeros(n), np.zeros(n), th])


@pytest.mark.parametrize("name", list(GAMES))
@pytest.mark.parametrize(("evader", "pursuer"),
                         [("straight", "optimal"), ("flee", "optimal"), ("optimal", "chase")])
def test_the_four_forms_of_the_optimal_strategies_agree_outside(name, evader, pursuer):
    """Outside the disk the compiled stage (``_reduced_at``, run by CPython), the plain-float
    twin (``optimal_controls``), ``Pair.one`` and ``Pair.many`` give the same controls (to
    1e-12): the optimal pursuer's continued heading where it is defined and the game's
    elsewhere, the optimal evader's wheels as before (the primary region's, continued)."""
    game = GAMES[name]
    states = _outside_states(game, 200, seed=len(name))
    pair = Pair(game, evader, pursuer)
    forms = _pair_forms(pair)
    assert forms is not None
    ev, pe, pu, pp, table = forms[:5]
    many = pair.many(0.0, states)
    continued = 0
    _, rho, s_c, s_d = game_constants(game)
    for i, s in enumerate(states):
        one = pair.one(0.0, s)
        np.testing.assert_allclose(one[:3], many[i, :3], rtol=1e-12, atol=1e-12)
        assert abs(math.remainder(one[3] - many[i, 3], 2 * math.pi)) <= 1e-12
        th = float(s[4])
        sn, cs = math.sin(th), math.cos(th)
        # the reduced state, as the engine holds it: z = (x, y, θ_e, x_e, y_e)
        dx, dy = float(s[0] - s[2]), float(s[1] - s[3])
        x, y = dx * sn - dy * cs, dx * cs + dy * sn
        stage = _reduced_at(ev, pe, pu, pp, table, sn, cs, x, y, th, float(s[2]), float(s[3]))
        np.testing.assert_allclose(stage[:3], many[i, :3], rtol=1e-12, atol=1e-12)
        assert abs(math.remainder(stage[3] - many[i, 3], 2 * math.pi)) <= 1e-12
        if pursuer != "optimal":
            twin = optimal_controls(*pe[:7], pe[7], table, *(float(v) for v in s))
            np.testing.assert_allclose(twin[:2], many[i, :2], rtol=1e-12, atol=1e-12)
            continue
        twin = optimal_controls(*pp[:7], pp[7], table, *(float(v) for v in s))
        assert abs(math.remainder(twin[3] - many[i, 3], 2 * math.pi)) <= 1e-12
        px, _ = outside_heading_one(x, y, game.half_axle, game.detection_radius, rho,
                                           True)
        continued += not math.isnan(px)
    assert continued >= 10 or pursuer != "optimal"


@pytest.mark.parametrize("name", list(GAMES))
def test_the_games_feedback_outside_is_unchanged(name):
    """The continuation is the strategies' only: the game's feedback outside the disk is
    still "game over" (the pursuer heads at the robot, v2 = atan2(-x, -y)), as play_one's."""
    game = GAMES[name]
    states = _outside_states(game, 50, seed=3)
    _, _, _, psi = realistic_feedback(game, *states.T)
    th = states[:, 4]
    dx, dy = states[:, 0] - states[:, 2], states[:, 1] - states[:, 3]
    x, y = dx * np.sin(th) - dy * np.cos(th), dx * np.cos(th) + dy * np.sin(th)
    over = th - np.arctan2(-x, -y)  # ψ_p = θ_e - v2
    np.testing.assert_allclose(np.cos(psi - over), 1.0, atol=1e-12)
    strategy = OptimalPursuer(game).many(0.0, states)
    assert np.sum(np.cos(strategy[:, 1] - over) < 1.0 - 1e-9) >= 3
