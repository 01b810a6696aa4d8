"""The game's parameters: every rule and the supported range named in its ValueError."""

from __future__ import annotations

import numpy as np
import pytest

from ddr_escape import Game

from robustness_helpers import EXTREME_RATIOS

GOOD = {"evader_speed": 1.0, "pursuer_speed": 0.5, "half_axle": 1.0, "detection_radius": 2.0}


@pytest.mark.parametrize("name", list(GOOD))
@pytest.mark.parametrize(
    "bad", [None, "1.0", True, False, np.bool_(True), 1j, np.nan, np.inf, -np.inf, [1.0],
            np.array([1.0])],
)
def test_game_rejects_non_numbers_naming_the_parameter(name, bad):
    with pytest.raises(ValueError, match=name):
        Game(**{**GOOD, name: bad})


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"evader_speed": 0.0}, "evader_speed"),
        ({"evader_speed": -1.0}, "evader_speed"),
        ({"pursuer_speed": -0.1}, "pursuer_speed"),
        ({"pursuer_speed": 1.0}, "pursuer_speed"),
        ({"pursuer_speed": 2.0}, "pursuer_speed"),
        ({"half_axle": 0.0}, "half_axle"),
        ({"half_axle": -1.0}, "half_axle"),
        ({"detection_radius": 1.0}, "detection_radius"),
        ({"detection_radius": 0.5}, "detection_radius"),
        ({"half_axle": 3.0}, "detection_radius"),
        ({"evader_speed": np.float32(0.4)}, "pursuer_speed"),
        ({"half_axle": np.int64(-2)}, "half_axle"),
    ],
)
def test_game_rules_name_the_parameter(kwargs, name):
    with pytest.raises(ValueError, match=name):
        Game(**{**GOOD, **kwargs})


def test_game_accepts_numpy_scalars_and_ints():
    g = Game(np.float32(1.0), np.int64(0), np.float64(1.0), 2)
    assert all(type(getattr(g, k)) is float for k in GOOD)
    assert g == Game(1.0, 0.0, 1.0, 2.0)
    g = Game(1, np.float16(0.5), np.uint8(1), np.int32(3))
    assert g.rho_v == 0.5 and g.rho_l == 3.0


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"rho_v": 1.0}, "rho_v"),
        ({"rho_v": -0.1}, "rho_v"),
        ({"rho_v": np.nan}, "rho_v"),
        ({"rho_v": None}, "rho_v"),
        ({"rho_v": True}, "rho_v"),
        ({"rho_v": "0.5"}, "rho_v"),
        ({"rho_l": 1.0}, "rho_l"),
        ({"rho_l": 0.5}, "rho_l"),
        ({"rho_l": np.inf}, "rho_l"),
        ({"rho_l": None}, "rho_l"),
        ({"evader_speed": 0.0}, "evader_speed"),
        ({"evader_speed": "1"}, "evader_speed"),
        ({"half_axle": -1.0}, "half_axle"),
        ({"half_axle": False}, "half_axle"),
    ],
)
def test_from_ratios_names_the_parameter(kwargs, name):
    args = {"rho_v": 0.5, "rho_l": 2.0, **kwargs}
    with pytest.raises(ValueError, match=name):
        Game.from_ratios(**args)


def test_from_ratios_extremes_are_valid_games():
    for rv, rl in EXTREME_RATIOS:
        g = Game.from_ratios(rv, rl)
        assert g.pursuer_speed < g.evader_speed and g.half_axle < g.detection_radius
