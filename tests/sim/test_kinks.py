"""The cut short of the edge of ``flee``'s steering band (sim._events.kink_time in the three
loops of sim._flow, sim._flow_one, sim._flow_kernels): exact where the heading error is
linear, never past the edge, the same plays in fewer trial steps."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ddr_escape import Game, simulate, simulate_many
from ddr_escape.sim import _events as events
from ddr_escape.sim import _flow
from ddr_escape.sim import _flow_kernels as flow_kernels
from ddr_escape.sim._pair import Pair

BAND = 0.01
UNIT = 1.0  # b / V_r, s
REL = 1e-9  # simulate's promise (tests/sim/test_many.py): two runs of one engine
ENGINES = 1e-8  # two step sequences, each to its error control (tests/sim/test_dop853_loops.py)


def _heading_error(x: float, y: float) -> float:
    return math.atan2(x, -y)


@pytest.mark.parametrize("e0", [0.3, -2.0, 3.0, -0.02])
def test_a_turn_in_place_before_a_still_centre_is_cut_at_the_edge(e0):
    """Turning in place at the full rate toward the centre's opposite (the rate of (x, y) is
    the rotation (ω y, -ω x)), the heading error falls linearly: the cut lands on the edge."""
    r, w = 1.7, math.copysign(1.0, e0)  # rad/s: the turn that closes the error
    x, y = r * math.sin(e0), -r * math.cos(e0)
    assert _heading_error(x, y) == pytest.approx(e0)
    cut, left = events.kink_time(BAND, UNIT, x, y, w * y, -w * x, w)
    assert left == 0.0
    assert cut == pytest.approx((abs(e0) - BAND) / 1.0, rel=1e-14)
    # (x, y) turned by -w cut: the error is band
    c, s = math.cos(-w * cut), math.sin(-w * cut)
    assert abs(_heading_error(c * x - s * y, s * x + c * y)) == pytest.approx(BAND, abs=1e-14)


def test_receding_near_or_without_an_edge_there_is_no_cut():
    r = 1.0
    x, y = r * math.sin(0.5), -r * math.cos(0.5)
    assert events.kink_time(BAND, UNIT, x, y, -y, x, -1.0)[0] == math.inf  # turning away
    e = BAND + 1e-10  # the edge 1e-10 s ahead: stepped across
    x, y = math.sin(e), -math.cos(e)
    assert events.kink_time(BAND, UNIT, x, y, y, -x, 1.0)[0] == math.inf
    assert events.kink_time(BAND, UNIT, 0.0, 0.0, 1.0, 1.0, 1.0)[0] == math.inf  # on top


@pytest.mark.parametrize("seed", range(6))
def test_a_moving_centre_is_cut_short_of_the_edge(seed):
    """With the centre moving (relative velocity v, any direction) the heading error is not
    linear: the cut ends short of the edge, which the exact motion (the centre straight at
    v, the robot turning in place) reaches later, within the time left."""
    rng = np.random.default_rng(seed)
    r = rng.uniform(0.3, 2.0)
    e0 = rng.choice([-1, 1]) * rng.uniform(0.05, 1.5)
    w = math.copysign(1.0, e0)
    vx, vy = rng.uniform(-0.6, 0.6, 2)  # of the centre, in the robot's frame at t = 0
    x, y = r * math.sin(e0), -r * math.cos(e0)
    cut, left = events.kink_time(BAND, UNIT, x, y, vx + w * y, vy - w * x, w)

    def error(t):  # the centre at (x, y) + v t in the frame at rest, the robot turned w t
        px, py = x + vx * t, y + vy * t
        c, s = math.cos(-w * t), math.sin(-w * t)
        return abs(_heading_error(c * px - s * py, s * px + c * py)) - BAND

    if cut == math.inf:
        return
    ts = np.linspace(0.0, cut, 400)
    assert min(error(t) for t in ts) > 0  # the edge is not reached within the cut
    assert left >= 0.0


def _starts(game, n, seed=7):
    from ddr_escape.model._frames import reduced_to_realistic

    rng = np.random.default_rng(seed)
    r = game.detection_radius * np.sqrt(rng.uniform(0.0, 1.0, n))
    a, th = rng.uniform(0.0, 2 * np.pi, n), rng.uniform(0.0, 2 * np.pi, n)
    xp, yp = reduced_to_realistic(r * np.sin(a), r * np.cos(a), 0.0, 0.0, th)
    return np.column_stack([xp, yp, np.zeros(n), np.zeros(n), th])


def _plays(game, s0, pu, cut: bool, compiled_loop: bool, rtol: float | None = None):
    with pytest.MonkeyPatch.context() as m:
        if not cut:
            m.setattr(Pair, "kink_band", lambda pair: 0.0)
        if not compiled_loop:
            m.setattr(flow_kernels, "stepper", lambda *a: None)
        if rtol is not None:
            m.setattr(_flow, "RTOL", rtol)
        return simulate_many(game, s0, "flee", pu)


@pytest.mark.parametrize("params", [(1.0, 0.6, 1.0, 2.0), (1.0, 0.95, 1.0, 2.0),
                                    (1.0, 0.6, 1.0, 100.0)])
@pytest.mark.parametrize("pu", ["stationary", "chase"])
def test_the_cut_plays_the_same_plays_in_fewer_steps(params, pu):
    """flee against a still or chasing centre, with the cut and the band's stiffness
    (events.band_stiff): the escapes of a reference without them at a 100 times tighter
    tolerance, to the error control, in fewer accepted steps than without them (measured:
    0.5-0.8 of them), in the compiled and the numpy loop; and the one-play loop plays as
    the numpy loop."""
    game = Game(*params)
    s0 = _starts(game, 8)
    old = _plays(game, s0, pu, cut=False, compiled_loop=False)
    ref = _plays(game, s0, pu, cut=False, compiled_loop=False, rtol=1e-13)
    # flee against chase lands on the robot and chatters there: its plays move by 1e-9 for a
    # 1e-13 m move of the start (tests/sim/test_flow_kernels.py), and the engine's own plays
    # (with the cut or without) are within 1.3e-8 of the reference (measured)
    tol = 3e-8 if pu == "chase" else ENGINES
    e = ref.escaped
    for compiled_loop in (False, True):
        new = _plays(game, s0, pu, cut=True, compiled_loop=compiled_loop)
        np.testing.assert_array_equal(new.escaped, e)
        np.testing.assert_allclose(new.escape_time[e], ref.escape_time[e], rtol=tol, atol=0)
        assert new.steps.sum() < 0.9 * old.steps.sum(), (new.steps, old.steps)
    new = _plays(game, s0, pu, cut=True, compiled_loop=False)
    # (the paper's second start against chase moves by 1.4e-9 for a 1e-13 m move of the start)
    rel = REL if pu == "stationary" else 5e-9
    for i in range(2):
        one = simulate(game, s0[i], "flee", pu, samples=2)
        if new.escaped[i]:
            assert one.escape_time == pytest.approx(new.escape_time[i], rel=rel)
        else:
            assert one.escape_time is None


def test_a_play_in_the_band_past_its_stiffness_bound_is_stiff():
    """Inside the band with a step past STIFF_RATIO_8 / λ, λ = 1 / (unit band): stiff."""
    from ddr_escape.model._policy import STIFF_RATIO_8

    h = STIFF_RATIO_8 * UNIT * BAND
    x, y = math.sin(0.5 * BAND), -math.cos(0.5 * BAND)
    assert events.band_stiff(BAND, UNIT, x, y, 1.01 * h)
    assert not events.band_stiff(BAND, UNIT, x, y, 0.99 * h)
    assert not events.band_stiff(BAND, UNIT, math.sin(2 * BAND), -math.cos(2 * BAND), 9 * h)
