"""The value at the centre (the pursuer on the robot) is the closed form r_d / (V_r - V_d).

The closed form is checked against exact rational arithmetic (the correctly rounded
quotient wherever V_r - V_d is exact, Sterbenz' lemma), against the limit of the
value from nearby states (the construction's own solve), and on every path that
returns a value: ``value``, ``solve``, the one-state play, with both kernels.
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ddr_escape import Game, Region
from ddr_escape.solution import _compiled as compiled
from ddr_escape.solution import _scalar as scalar
from ddr_escape.solution._folded import centre_value

from parameter_sets import GAMES


def _exact(game: Game) -> float:
    """r_d / (V_r - V_d) rounded once, from exact rationals."""
    return float(Fraction(game.detection_radius)
                 / (Fraction(game.evader_speed) - Fraction(game.pursuer_speed)))


def test_the_paper_game_gives_5_exactly():
    game = Game.paper()
    assert game.value(0.0, 0.0) == 5.0
    assert game.solve(0.0, 0.0).value == 5.0
    assert game.solve(0.0, 0.0).translation_time == 5.0
    assert scalar.play_full(game, 0.0, 0.0).value == 5.0
    assert float(game.value(-0.0, 0.0)) == 5.0


@settings(max_examples=200, deadline=None)
@given(rho=st.floats(0.5, 0.99), vr=st.floats(0.1, 10.0), rd=st.floats(1.01, 50.0))
def test_correctly_rounded_when_the_difference_is_exact(rho, vr, rd):
    # V_d in [V_r / 2, V_r): V_r - V_d is exact (Sterbenz), so one rounding in all
    game = Game(vr, rho * vr, 1.0, rd)
    assert Fraction(vr) - Fraction(game.pursuer_speed) == Fraction(vr - game.pursuer_speed)
    assert centre_value(game) == _exact(game)
    assert float(game.value(0.0, 0.0)) == _exact(game)


@pytest.mark.parametrize("name", list(GAMES))
@pytest.mark.parametrize("kernel", ["numpy", "compiled"])
def test_every_path_returns_it_and_it_is_the_limit_from_nearby_states(name, kernel):
    if kernel == "compiled":
        pytest.importorskip("numba")  # the fast extra
        assert compiled.warm(wait=True), compiled.status()
    game = GAMES[name]
    want = game.detection_radius / (game.evader_speed - game.pursuer_speed)
    assert abs(want - _exact(game)) <= 2 * np.spacing(want)
    with compiled.use(kernel):
        assert float(game.value(0.0, 0.0)) == want
        many = game.value(np.zeros(5), np.array([0.0, 0.0, 1e-3, 0.0, 0.0]))
        assert many[0] == many[1] == many[3] == want and many[2] != want
        sol = game.solve(0.0, 0.0)
        assert float(sol.value) == want and float(sol.translation_time) == want
        assert float(sol.rotation_time) == 0.0
        assert scalar.play_full(game, 0.0, 0.0).value == want
        # V is continuous at the centre: the construction's own solve nearby agrees
        h = 1e-9 * game.detection_radius
        near = game.value(np.array([h, -h, 0.0, h]), np.array([0.0, 0.0, h, -h]))
        assert np.allclose(near, want, rtol=1e-7, atol=0.0)


def test_solution_region_is_a_region_for_one_state():
    game = Game.paper()
    one = game.solve(0.5, 0.3)
    assert type(one.region) is Region and one.region is Region.PRIMARY
    assert game.solve(0.0, 0.0).region is Region.DISPERSAL
    assert game.solve(np.nan, 0.0).region is Region.INVALID
    many = game.solve([0.5, 5.0], [0.3, 0.0])
    assert isinstance(many.region, np.ndarray) and many.region.dtype == np.int8
    assert many.region.tolist() == [Region.PRIMARY, Region.ESCAPED]
