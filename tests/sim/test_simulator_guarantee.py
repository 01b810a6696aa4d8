"""The value is a guarantee: the optimal evader escapes by V against any pursuer.

Issue 17, defect 2.

The ODE integrator used to step over the evader's switch from rotation to translation
(a bang-bang jump that fell between the solver's stages), and the optimal evader then
escaped up to 5 s late. Against any pursuer, built-in or random, the optimal evader's
escape time must be at most V plus the integrator's tolerance.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ddr_escape import Game, realistic_to_reduced, reduced_to_realistic, simulate
from ddr_escape.sim._strategies import ConstantPursuer, PiecewiseConstantPursuer


def late_by(game: Game, state, pursuer) -> float:
    """Escape time of the optimal evader minus V, in units of b/V_r."""
    value = float(game.value(*realistic_to_reduced(*state)))
    result = simulate(game, state, evader="optimal", pursuer=pursuer)
    assert result.escape_time is not None
    return (result.escape_time - value) * game.evader_speed / game.half_axle


def tolerance(game: Game, state) -> float:
    value = float(game.value(*realistic_to_reduced(*state)))
    return 1e-7 * (1.0 + value * game.evader_speed / game.half_axle)


def test_the_audit_state_escapes_by_v():
    """`simulate --state ... --rho-v 0 --rho-l 38.526 --pursuer stationary`: 21.77 s, V = 16.54."""
    game = Game.from_ratios(0.0, 38.526)
    state = (-18.211859079185395, -14.83489915331267, 0.0, 0.0, -0.8697990007626117)
    for pursuer in ("stationary", "chase", "optimal"):
        assert late_by(game, state, pursuer) <= tolerance(game, state), pursuer


@pytest.mark.slow
@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    rho_v=st.one_of(st.just(0.0), st.floats(0.0, 0.9)),
    log_rho_l=st.floats(math.log10(1.001), 3.0),
    r=st.floats(0.0, 0.98),
    angle=st.floats(0.0, 2 * math.pi),
    heading=st.floats(-math.pi, math.pi),
    kind=st.sampled_from(["chase", "stationary", "constant", "piecewise"]),
    seed=st.integers(0, 2**16),
)
def test_the_optimal_evader_escapes_by_v_against_any_pursuer(
    rho_v, log_rho_l, r, angle, heading, kind, seed
):
    if kind in ("constant", "piecewise"):
        # Random pursuers can hold the optimal (bang-bang) evader in a sliding mode along
        # the transition surface, which no strategy declares: the engine follows it in
        # short zero-order holds (sim._events), which at large rho_l cost seconds, so
        # random pursuers stop at rho_l = 10.
        log_rho_l = min(log_rho_l, 1.0)
    game = Game.from_ratios(rho_v, 10.0**log_rho_l)
    rd = game.detection_radius
    xp, yp = reduced_to_realistic(r * rd * math.sin(angle), r * rd * math.cos(angle), 0, 0, heading)
    state = (float(xp), float(yp), 0.0, 0.0, heading)
    rng = np.random.default_rng(seed)
    if kind == "constant":
        pursuer = ConstantPursuer(game.pursuer_speed * rng.uniform(), rng.uniform(0, 2 * math.pi))
    elif kind == "piecewise":
        value = float(game.value(*realistic_to_reduced(*state)))
        times = np.sort(rng.uniform(0, value + 1e-9, 3))
        controls = [(game.pursuer_speed * rng.uniform(), rng.uniform(0, 2 * math.pi))
                    for _ in range(4)]
        pursuer = PiecewiseConstantPursuer(times, controls)
    else:
        pursuer = kind
    assert late_by(game, state, pursuer) <= tolerance(game, state)
