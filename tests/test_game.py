"""Tests of ddr_escape.game: parameters, validation and ratios."""

from __future__ import annotations

import dataclasses
import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from ddr_escape import Game


def test_ratios_of_the_paper_game():
    g = Game.paper()
    assert (g.evader_speed, g.pursuer_speed, g.half_axle, g.detection_radius) == (1, 0.6, 1, 2)
    assert g.rho_v == pytest.approx(0.6)
    assert g.rho_l == 2.0
    assert g.turn_rate == 1.0


def test_is_immutable():
    g = Game.paper()
    with pytest.raises(dataclasses.FrozenInstanceError):
        g.evader_speed = 2.0


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"evader_speed": 0.0}, "evader_speed"),
        ({"evader_speed": -1.0}, "evader_speed"),
        ({"pursuer_speed": -0.1}, "pursuer_speed"),
        ({"pursuer_speed": 1.0}, "pursuer_speed"),
        ({"pursuer_speed": 1.5}, "pursuer_speed"),
        ({"half_axle": 0.0}, "half_axle"),
        ({"detection_radius": 1.0}, "detection_radius"),
        ({"detection_radius": 0.5}, "detection_radius"),
        ({"detection_radius": math.inf}, "detection_radius"),
        ({"half_axle": math.nan}, "half_axle"),
        ({"evader_speed": "1"}, "evader_speed"),
        ({"evader_speed": 1 + 0j}, "evader_speed"),
        ({"pursuer_speed": True}, "pursuer_speed"),
    ],
)
def test_invalid_parameters_raise_value_error_naming_the_parameter(kwargs, name):
    params = {"evader_speed": 1.0, "pursuer_speed": 0.6, "half_axle": 1.0, "detection_radius": 2.0}
    params.update(kwargs)
    with pytest.raises(ValueError, match=name):
        Game(**params)


@given(
    rho_v=st.floats(0, 0.999),
    rho_l=st.floats(1.001, 1000),
    vr=st.floats(0.01, 100),
    b=st.floats(0.01, 100),
)
def test_from_ratios_round_trips(rho_v, rho_l, vr, b):
    g = Game.from_ratios(rho_v, rho_l, evader_speed=vr, half_axle=b)
    assert g.rho_v == pytest.approx(rho_v, rel=1e-12, abs=1e-15)
    assert g.rho_l == pytest.approx(rho_l, rel=1e-12)


@pytest.mark.parametrize(("rho_v", "rho_l"), [(1.0, 2.0), (-0.1, 2.0), (0.5, 1.0), (0.5, 0.5)])
def test_from_ratios_validates(rho_v, rho_l):
    with pytest.raises(ValueError, match="rho_"):
        Game.from_ratios(rho_v, rho_l)
