"""The value's last ulps depend on the call alone, never on what the process ran before.

Newton's start in the rotation region is the game's table for calls of
``GUESS_MIN_STATES`` states or more, and the bracket's midpoint below: a call of fewer
states gives the same bits whether or not an earlier call built the table (found by the
web server's test: a worker process and the server's own thread answered the same
request with terminal angles one ulp apart).
"""

from __future__ import annotations

import numpy as np

from ddr_escape import Game
from ddr_escape.solution import _guess as guess
from ddr_escape.solution._feedback import feedback
from ddr_escape.solution._value import value


def _states(game: Game, n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    r = game.detection_radius * np.sqrt(rng.uniform(0.0, 1.0, n))
    a = rng.uniform(0.0, 2.0 * np.pi, n)
    return r * np.sin(a), r * np.cos(a)


def test_small_calls_give_the_same_bits_before_and_after_the_table_exists():
    for game in (Game.paper(), Game.from_ratios(0.95, 100.0), Game.from_ratios(0.3, 3.0)):
        x, y = _states(game, 500, 1)
        guess._TABLES.clear()
        before_v = value(game, x, y)
        before_f = np.column_stack(feedback(game, x, y))
        before_one = game.solve(1.7 * game.half_axle, 0.3 * game.half_axle)
        guess.guess_table(game)  # what a big call elsewhere in the process would build
        assert (game.rho_v, game.rho_l) in guess._TABLES
        assert np.array_equal(value(game, x, y), before_v)
        assert np.array_equal(np.column_stack(feedback(game, x, y)), before_f)
        after_one = game.solve(1.7 * game.half_axle, 0.3 * game.half_axle)
        assert float(after_one.terminal_angle) == float(before_one.terminal_angle)
        assert float(after_one.value) == float(before_one.value)


def test_a_big_call_uses_the_table_and_agrees_to_a_few_ulps():
    game = Game.paper()
    x, y = _states(game, guess.GUESS_MIN_STATES, 2)
    big = value(game, x, y)
    small = np.concatenate([value(game, x[i:i + 256], y[i:i + 256])
                            for i in range(0, x.size, 256)])
    assert np.allclose(big, small, rtol=32 * np.finfo(float).eps, atol=0.0)
