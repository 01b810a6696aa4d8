"""The 8th-order step in the engine's three loops (sim._dop853 in sim._flow, sim._flow_one,
sim._flow_kernels): it misses no escape, plays as the 5(4)-only engine to the error
control, takes fewer steps, and the loops agree."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ddr_escape import Game, simulate, simulate_many
from ddr_escape.model import _policy as policy
from ddr_escape.model._frames import reduced_to_realistic
from ddr_escape.sim import _flow_kernels as flow_kernels

from parameter_sets import GAMES

FAST = Game(1.0, 0.95, 1.0, 2.0)
REL = 1e-9  # simulate's promise (tests/sim/test_many.py): the same steps, two loops
# The 8th-order engine against the 5(4)-only one: each is accurate to its error control
# (1e-11 a step), not the same steps; over a play the two differ by up to 1.3e-9 relative
# (measured on 14,400 starts near the circle, flee's stiff and chattering plays 2.2e-8), the
# accuracy promised against solve_ivp (tests/sim/test_play_accuracy.py) is 1e-8
ENGINES = 1e-8


def _plays(game, s0, ev, pu, order8: bool, compiled_loop: bool = True):
    with pytest.MonkeyPatch.context() as m:
        m.setattr(policy, "HIGH_ORDER_STEP", order8)
        if not compiled_loop:
            m.setattr(flow_kernels, "stepper", lambda *a: None)
        return simulate_many(game, s0, ev, pu)


def _near_circle(game, radii, angles, headings) -> np.ndarray:
    """Realistic starts at reduced radius ``radii`` (of r_d), the evader at the origin."""
    r = game.detection_radius * np.asarray(radii)
    a = np.asarray(angles)
    th = np.asarray(headings)
    xp, yp = reduced_to_realistic(r * np.sin(a), r * np.cos(a), 0.0, 0.0, th)
    n = r.size
    return np.column_stack([xp, yp, np.zeros(n), np.zeros(n), th])


@settings(max_examples=12, deadline=None)
@given(st.lists(st.tuples(st.floats(0.8, 0.999), st.floats(0.0, 6.283),
                          st.floats(0.0, 6.283)), min_size=4, max_size=4),
       st.sampled_from([("straight", "chase"), ("optimal", "chase"), ("straight", "optimal"),
                        ("optimal", "stationary")]),
       st.sampled_from(["paper", "fast"]))
def test_no_escape_is_missed_near_the_circle(starts, pair, gname):
    """Starts near the circle (where the 8th-order steps need the gap test or their
    extension): the same plays escape, at the same times to the error control, as with the
    Dormand-Prince 5(4) step alone (the engine before issue 21, itself held against
    solve_ivp by tests/sim/test_play_accuracy.py), in the compiled and the numpy loop."""
    game = GAMES["paper"] if gname == "paper" else FAST
    radii, angles, headings = (np.array(v) for v in zip(*starts, strict=True))
    s0 = _near_circle(game, radii, angles, headings)
    ref = _plays(game, s0, *pair, order8=False, compiled_loop=False)
    for compiled_loop in (True, False):
        got = _plays(game, s0, *pair, order8=True, compiled_loop=compiled_loop)
        np.testing.assert_array_equal(got.escaped, ref.escaped)
        e = ref.escaped
        np.testing.assert_allclose(got.escape_time[e], ref.escape_time[e], rtol=ENGINES,
                                   atol=0)


@pytest.mark.parametrize("pair", [("straight", "chase"), ("optimal", "chase"),
                                  ("straight", "optimal")])
def test_the_8th_order_step_takes_fewer_steps_to_the_same_plays(pair):
    rng = np.random.default_rng(4)
    n = 8
    s0 = _near_circle(FAST, np.sqrt(rng.uniform(0, 1, n)), rng.uniform(0, 6.283, n),
                      rng.uniform(0, 6.283, n))
    old = _plays(FAST, s0, *pair, order8=False)
    new = _plays(FAST, s0, *pair, order8=True)
    np.testing.assert_array_equal(new.escaped, old.escaped)
    e = old.escaped
    assert e.sum() >= n // 2
    np.testing.assert_allclose(new.escape_time[e], old.escape_time[e], rtol=ENGINES, atol=0)
    # (measured: 0.2-0.3 of the steps against chase; 0.8 against the optimal pursuer, whose
    # plays keep many short 5(4) steps: switches, and the approach to the circle)
    share = 0.9 if pair[1] == "optimal" else 0.5
    assert new.steps.sum() < share * old.steps.sum(), (new.steps, old.steps)
    # the one-play loop (simulate) plays the same plays
    for i in range(3):
        one = simulate(FAST, s0[i], *pair, samples=2)
        if e[i]:
            assert one.escape_time == pytest.approx(new.escape_time[i], rel=REL)
        else:
            assert one.escape_time is None


@pytest.mark.parametrize("pair", [("straight", "chase"), ("optimal", "chase"),
                                  ("straight", "optimal"), ("flee", "chase")])
def test_the_compiled_and_numpy_loops_take_the_same_8th_order_steps(pair):
    rng = np.random.default_rng(9)
    n = 6
    s0 = _near_circle(FAST, np.sqrt(rng.uniform(0, 1, n)), rng.uniform(0, 6.283, n),
                      rng.uniform(0, 6.283, n))
    fast = _plays(FAST, s0, *pair, order8=True)
    ref = _plays(FAST, s0, *pair, order8=True, compiled_loop=False)
    np.testing.assert_array_equal(fast.escaped, ref.escaped)
    e = ref.escaped
    # the same formulas in the same order, but numpy's trigonometry and libm's may differ
    # in the last ulp (tests/sim/test_flow_kernels.py); flee's plays turn stiff
    tol = 1e-7 if pair[0] == "flee" else 1e-10
    np.testing.assert_allclose(fast.escape_time[e], ref.escape_time[e], rtol=tol, atol=0)
    if "optimal" not in pair and pair[0] != "flee":
        np.testing.assert_array_equal(fast.steps, ref.steps)
