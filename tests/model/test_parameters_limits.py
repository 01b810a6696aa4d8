"""The documented limits of ρ_v and ρ_l are accepted whatever the scale (issue 23, item 7).

``Game.from_ratios(0.999999999, ..., evader_speed=1.25)`` builds V_d = ρ_v V_r, whose ratio
reads back as 0.9999999990000001; until 0.3 that was refused as beyond the limit.
"""

from __future__ import annotations

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ddr_escape import Game
from ddr_escape.cli import main
from ddr_escape.model import _policy as policy

scales = st.floats(-49.0, 49.0).map(lambda e: 10.0 ** e)
mantissas = st.floats(1.0, 9.99)


def test_the_audit_s_case():
    g = Game.from_ratios(policy.MAX_RHO_V, 2.0, evader_speed=1.25)
    assert g.rho_v == 0.9999999990000001  # one ulp beyond the limit, by rounding
    assert math.isfinite(float(g.value(0.5, 0.5)))


@settings(max_examples=300, deadline=None)
@given(m=mantissas, v=scales, b=scales)
def test_a_game_at_both_limits_is_accepted_at_any_scale(m, v, b):
    v, b = m * v, b
    if not (policy.MIN_SCALE <= policy.MAX_RHO_L * b <= policy.MAX_SCALE):
        b = 1.0
    g = Game.from_ratios(policy.MAX_RHO_V, policy.MAX_RHO_L, evader_speed=v, half_axle=b)
    assert abs(g.rho_v - policy.MAX_RHO_V) <= 4 * policy.EPS
    assert abs(g.rho_l / policy.MAX_RHO_L - 1) <= 4 * policy.EPS


@pytest.mark.parametrize("kwargs, name", [
    (dict(evader_speed=1.0, pursuer_speed=policy.MAX_RHO_V + 1e-14, half_axle=1.0,
          detection_radius=2.0), "rho_v"),
    (dict(evader_speed=1.0, pursuer_speed=0.5, half_axle=1.0,
          detection_radius=policy.MAX_RHO_L * (1 + 1e-14)), "rho_l"),
])
def test_beyond_the_limit_by_more_than_rounding_is_still_refused(kwargs, name):
    with pytest.raises(ValueError, match=name):
        Game(**kwargs)


@pytest.mark.parametrize("argv", [
    ["value", "0", "0", "--rho-v", "0.999999999", "--evader-speed", "1.25"],
    ["value", "0", "0", "--rho-l", "1000000", "--half-axle", "0.3"],
])
def test_the_command_line_accepts_the_documented_limits(capsys, argv):
    assert main(argv) == 0, capsys.readouterr().err
