"""The value over the whole supported range (issue 17, defect 3).

The library gives the right value wherever it accepts the parameters: inside the
supported range of :mod:`ddr_escape.model._policy` the value lies between the
elementary bounds, and rotation-region states are not mislabelled as the transition
surface; outside it, ``Game`` refuses the parameters with a ``ValueError``.

Elementary bounds. The evader cannot leave faster than running straight away from a
region that chases it, so V >= (r_d - r)/(V_r - V_d). Turning in place by
β = atan2(|x|, |y|) puts the centre on the robot's axis (b β / V_r s, during which the
region closes in by at most V_d b β / V_r), and driving straight away then takes at
most (r_d - r + V_d b β / V_r)/(V_r - V_d); so V <= (r_d - r + b β)/(V_r - V_d).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ddr_escape import Game, Region
from ddr_escape.model import _policy as policy


def elementary_bounds(game: Game, x: np.ndarray, y: np.ndarray):
    gap = game.evader_speed - game.pursuer_speed
    r = np.hypot(x, y)
    lower = (game.detection_radius - r) / gap
    upper = (game.detection_radius - r + game.half_axle * np.arctan2(np.abs(x), np.abs(y))) / gap
    return lower, upper


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    rho_v=st.one_of(st.just(0.0), st.just(policy.MAX_RHO_V), st.floats(0.0, policy.MAX_RHO_V)),
    log_rho_l=st.one_of(st.just(math.log10(policy.MAX_RHO_L)), st.floats(1e-6, 6.0)),
    seed=st.integers(0, 2**16),
)
def test_the_value_lies_between_the_elementary_bounds(rho_v, log_rho_l, seed):
    game = Game.from_ratios(rho_v, min(10.0**log_rho_l, policy.MAX_RHO_L))
    rng = np.random.default_rng(seed)
    r = game.detection_radius * np.sqrt(rng.uniform(0, 1, 2000))
    a = rng.uniform(0, 2 * np.pi, 2000)
    x, y = r * np.sin(a), r * np.cos(a)
    value = game.value(x, y)
    lower, upper = elementary_bounds(game, x, y)
    tol = 1e-12 * game.detection_radius / (game.evader_speed - game.pursuer_speed)
    assert np.all(value >= lower - tol)
    assert np.all(value <= upper + tol)


@pytest.mark.parametrize("rho_v", [0.6, 0.999, 1 - 1e-6, policy.MAX_RHO_V])
@pytest.mark.parametrize("rho_l", [1e3, 1e6])
def test_rotation_states_are_not_labelled_transition(rho_v, rho_l):
    """The snap of sub-rounding rotations labelled 85-99.8 % of the disk TRANSITION at
    ρ_v = 1 - 1e-9 (and the feedback then translated where it should rotate)."""
    game = Game.from_ratios(rho_v, rho_l)
    rng = np.random.default_rng(0)
    r = game.detection_radius * np.sqrt(rng.uniform(0, 1, 5000))
    a = rng.uniform(0, 2 * np.pi, 5000)
    sol = game.solve(r * np.sin(a), r * np.cos(a))
    assert np.mean(sol.region == Region.TRANSITION) < 1e-3
    rotating = sol.region == Region.ROTATION
    assert np.all(sol.rotation_time[rotating] > 0)


@pytest.mark.parametrize(
    ("rho_v", "rho_l", "name"),
    [(0.6, 1e17, "rho_l"), (0.6, 2e6, "rho_l"), (1 - 1e-10, 2.0, "rho_v")],
)
def test_games_outside_the_supported_range_are_refused(rho_v, rho_l, name):
    with pytest.raises(ValueError, match=name):
        Game.from_ratios(rho_v, rho_l)


@pytest.mark.parametrize(
    "kwargs",
    [
        {"evader_speed": 1e300, "pursuer_speed": 5e299, "half_axle": 1e-300,
         "detection_radius": 2e-300},
        {"evader_speed": 1.0, "pursuer_speed": 0.5, "half_axle": 1e-60, "detection_radius": 1.0},
        {"evader_speed": 10**400, "pursuer_speed": 0.5, "half_axle": 1.0, "detection_radius": 2.0},
    ],
)
def test_unrepresentable_games_are_refused_with_a_value_error(kwargs):
    with pytest.raises(ValueError, match="evader_speed|half_axle|detection_radius"):
        Game(**kwargs)
