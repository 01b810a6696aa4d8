"""The simulator in the game's own units: a play and its rescaled copy are the same play.

Every threshold of the integrators is in units of b and b/V_r (issue 17, defect 1):
scaling b and r_d by k and V_r, V_d by m scales positions by k and times by k/m. With
k and m powers of two the scaling is exact in floating point, so the rescaled play must
take exactly the same steps and give exactly the scaled escape time; with other factors
the escape times agree to the integrators' tolerance.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ddr_escape import Game, simulate
from ddr_escape.sim._strategies import OptimalEvader, PiecewiseConstantEvader

# The audit's play (issue 17): Game(1, 0.6, 100, 400) from this realistic state, an evader
# that plays piecewise-constant wheels until 0.3 time units, then optimally.
STATE_AT_B100 = (-251.24848156598324, -337.3683692227183, -367.8288459126452,
                 -255.51058353775628, 0.7365815871687471)


class OpenThenOptimal:
    """Piecewise-constant wheels until 0.3 b/V_r, then the optimal feedback."""

    def __init__(self, game: Game, wheels) -> None:
        unit = game.half_axle / game.evader_speed
        vr = game.evader_speed
        self.opening = PiecewiseConstantEvader(
            [0.1 * unit, 0.2 * unit], [(vr * a, vr * b) for a, b in wheels]
        )
        self.optimal = OptimalEvader(game)
        self.switch = 0.3 * unit
        self.breakpoints = [0.1 * unit, 0.2 * unit, self.switch]

    def __call__(self, t, state):
        return self.opening(t, state) if t < self.switch else self.optimal(t, state)


WHEELS = [(0.3, -0.8), (-0.5, 0.9), (0.7, 0.2)]


def scaled_play(k: float, m: float, state_unit, pursuer: str = "optimal", wheels=WHEELS):
    """The play in a game with b = k, r_d = 4k, V_r = m, V_d = 0.6m; times in units of k/m."""
    game = Game(m, 0.6 * m, k, 4.0 * k)
    state = tuple(k * v for v in state_unit[:4]) + (state_unit[4],)
    result = simulate(game, state, evader=OpenThenOptimal(game, wheels), pursuer=pursuer)
    return result, k / m


UNIT_STATE = tuple(v / 100.0 for v in STATE_AT_B100[:4]) + (STATE_AT_B100[4],)


@pytest.mark.parametrize(("k", "m"), [(1.0, 1.0), (1 / 8, 1.0), (64.0, 1.0), (8.0, 1 / 4)])
def test_power_of_two_rescaling_is_the_same_play(k, m):
    base, _ = scaled_play(1.0, 1.0, UNIT_STATE)
    result, unit = scaled_play(k, m, UNIT_STATE)
    assert result.extra["steps"] == base.extra["steps"]
    assert result.escape_time / unit == base.escape_time
    assert len(result.extra["sliding_windows"]) == len(base.extra["sliding_windows"])


@pytest.mark.slow
@pytest.mark.parametrize("k", [10.0, 100.0])
def test_decimal_rescaling_gives_the_same_escape_time(k):
    """The audit's play at b = 1, 10, 100: 4.46602 vs 4.46630 before the fix, in units of b.

    A decimal rescaling changes the roundings, and so the continuous method's steps: the
    times agree to its accuracy, 1e-8 relative (measured 1.4e-9 at b = 100).
    """
    base, _ = scaled_play(1.0, 1.0, UNIT_STATE)
    result, unit = scaled_play(k, 1.0, UNIT_STATE)
    assert result.escape_time / unit == pytest.approx(base.escape_time, rel=1e-8)
    assert result.extra["steps"] <= 2 * base.extra["steps"] + 10


@settings(max_examples=10, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    log_k=st.floats(-3, 3),
    r=st.floats(0.2, 0.95),
    angle=st.floats(0, 2 * np.pi),
    heading=st.floats(-np.pi, np.pi),
    pursuer=st.sampled_from(["chase", "stationary"]),
)
def test_random_scales_agree_in_units_of_b(log_k, r, angle, heading, pursuer):
    """Plays at b from 1e-3 to 1e3 give the escape time of b = 1, in units of b/V_r.

    (Against the optimal pursuer the tests above do this; here the pursuers that need
    no sliding-mode windows keep the random plays short.)
    """
    k = 10.0**log_k
    state_unit = (4 * r * np.sin(angle), 4 * r * np.cos(angle), 0.0, 0.0, heading)
    base, _ = scaled_play(1.0, 1.0, state_unit, pursuer=pursuer)
    result, unit = scaled_play(k, 1.0, state_unit, pursuer=pursuer)
    assert (result.escape_time is None) == (base.escape_time is None)
    if base.escape_time is not None:
        assert result.escape_time / unit == pytest.approx(base.escape_time, rel=1e-8, abs=1e-9)
