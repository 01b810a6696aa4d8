"""Plays that slide on the dispersal surface y = 0 to their horizon (the ``flee`` robot turning
in place with the optimal centre at its side): the engine takes the 8th-order step there, without
the turn cap (sim._sliding.high_order_surfaces, sim._flow.Flow._cap), in the three loops. They
end where the 5(4)-only engine ends them (each to its error control), in far fewer steps, and the
compiled loop plays them as the numpy loop."""

from __future__ import annotations

import numpy as np
import pytest

from ddr_escape import Game, simulate, simulate_many
from ddr_escape.model import _policy as policy
from ddr_escape.model._frames import reduced_to_realistic
from ddr_escape.sim import _flow_kernels as flow_kernels

# Starts 3, 11 and 13 of benchmarks/bench_plays.py's 20 seeded starts of the paper's game:
# the flee robot never escapes the optimal centre, sliding on y = 0 from about 1 s on.
SLIDING = (3, 11, 13)
ENGINES = 1e-9  # m and rad: two engines, each accurate to its error control (measured 4e-12)


def _starts(game: Game) -> np.ndarray:
    """benchmarks/bench_plays.starts(game, 20) (seed 7), rows SLIDING."""
    rng = np.random.default_rng(7)
    n = 20
    r = game.detection_radius * np.sqrt(rng.uniform(0.0, 1.0, n))
    a = rng.uniform(0.0, 2 * np.pi, n)
    th = rng.uniform(0.0, 2 * np.pi, n)
    xp, yp = reduced_to_realistic(r * np.sin(a), r * np.cos(a), 0.0, 0.0, th)
    s0 = np.column_stack([xp, yp, np.zeros(n), np.zeros(n), th])
    return s0[list(SLIDING)]


def _plays(game, s0, order8: bool, compiled_loop: bool):
    with pytest.MonkeyPatch.context() as m:
        m.setattr(policy, "HIGH_ORDER_STEP", order8)
        if not compiled_loop:
            m.setattr(flow_kernels, "stepper", lambda *a: None)
        return simulate_many(game, s0, "flee", "optimal")


def _gap(a: np.ndarray, b: np.ndarray) -> float:
    """Largest difference of realistic states (M, 5): positions in m, headings in rad."""
    d = np.abs(a - b)
    d[:, 4] = np.abs(np.mod(a[:, 4] - b[:, 4] + np.pi, 2 * np.pi) - np.pi)
    return float(np.max(d))


def test_sliding_plays_take_the_high_order_step_and_end_as_the_5_4_engine():
    game = Game.paper()
    s0 = _starts(game)
    ref = _plays(game, s0, order8=False, compiled_loop=False)  # the 5(4) step throughout
    new = _plays(game, s0, order8=True, compiled_loop=False)
    assert np.all(np.isnan(ref.escape_time)) and np.all(np.isnan(new.escape_time))
    np.testing.assert_array_equal(new.end_time, ref.end_time)  # (the horizon)
    assert _gap(new.final_states, ref.final_states) <= ENGINES
    # measured: 138, 235, 161 steps with the 5(4) step alone; 50, 76, 71 with the 8th-order
    # step and no turn cap (main at f98be17, the 8th-order step but not while sliding, and
    # the cap: 121, 156, 125)
    assert np.all(new.steps <= 0.5 * ref.steps)


def test_the_compiled_and_the_one_play_loops_play_the_sliding_plays_alike():
    game = Game.paper()
    s0 = _starts(game)
    numpy_loop = _plays(game, s0, order8=True, compiled_loop=False)
    fast = _plays(game, s0, order8=True, compiled_loop=True)
    # (the two agree to the error control, not to the ulps: a play against the optimal
    # pursuer slides on y = 0 and is sensitive at 1e-12, tests/sim/test_flow_kernels.py;
    # measured 50, 76, 51 steps against 50, 76, 71, the ends 1.2e-13 apart)
    assert np.all(np.isnan(fast.escape_time))
    assert np.all(fast.steps <= 80)
    assert _gap(fast.final_states, numpy_loop.final_states) <= ENGINES
    for i, s in enumerate(s0):  # simulate: the one-play loop (its own location of switches)
        one = simulate(game, s, "flee", "optimal", samples=2)
        assert one.escape_time is None
        assert _gap(one.states[-1:], numpy_loop.final_states[i:i + 1]) <= ENGINES
