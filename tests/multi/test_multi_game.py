"""MultiGame: validated parameters, the shape of its inputs and outputs."""

from __future__ import annotations

import numpy as np
import pytest

from ddr_escape.model import _policy as policy
from ddr_escape.multi import MultiGame


def test_parameters_are_kept_and_each_region_is_a_single_region_game():
    mg = MultiGame(2.0, 0.5, [(0.6, 2.0), (1.2, 3.0)])
    assert mg.n_regions == 2
    np.testing.assert_array_equal(mg.speeds, [0.6, 1.2])
    np.testing.assert_array_equal(mg.radii, [2.0, 3.0])
    assert mg.turn_rate == 4.0
    g = mg.games[1]
    assert (g.evader_speed, g.pursuer_speed) == (2.0, 1.2)
    assert (g.half_axle, g.detection_radius) == (0.5, 3.0)
    assert mg.as_dict()["regions"][0] == {"speed": 0.6, "radius": 2.0}


@pytest.mark.parametrize(
    ("args", "name"),
    [
        ((0.0, 1.0, [(0.5, 2.0)]), "evader_speed"),
        ((1.0, -1.0, [(0.5, 2.0)]), "half_axle"),
        ((float("nan"), 1.0, [(0.5, 2.0)]), "evader_speed"),
        ((1.0, 1.0, []), "regions"),
        ((1.0, 1.0, "ab"), "regions"),
        ((1.0, 1.0, [(0.5, 2.0), (0.5,)]), "regions[1]"),
        ((1.0, 1.0, [(0.5, 2.0), (1.0, 2.0)]), "regions[1].speed"),
        ((1.0, 1.0, [(-0.1, 2.0)]), "regions[0].speed"),
        ((1.0, 1.0, [(0.5, 2.0), (0.5, 1.0)]), "regions[1].radius"),
        ((1.0, 1.0, [(0.5, "x")]), "regions[0].radius"),
        ((1.0, 1.0, [(0.5, 10 * policy.MAX_RHO_L)]), "rho_l"),
        ((1.0, 1.0, [(1.0 - 1e-12, 2.0)]), "rho_v"),
    ],
)
def test_bad_parameters_raise_a_value_error_naming_them(args, name):
    with pytest.raises(ValueError, match=name.replace("[", r"\[").replace("]", r"\]")):
        MultiGame(*args)


def test_regions_may_be_an_array():
    a = MultiGame(1.0, 1.0, np.array([[0.6, 2.0], [0.4, 2.5]]))
    assert a.regions == ((0.6, 2.0), (0.4, 2.5))


def test_centres_must_have_shape_n_by_2():
    mg = MultiGame(1.0, 1.0, [(0.5, 2.0), (0.3, 2.5)])
    with pytest.raises(ValueError, match=r"centres must have shape \(\.\.\., 2, 2\)"):
        mg.bounds(np.zeros((3, 2)))
    with pytest.raises(ValueError, match="centres"):
        mg.bounds(np.zeros((1, 3, 2)))
    with pytest.raises(ValueError, match="centres must be real"):
        mg.bounds(np.zeros((2, 2), dtype=complex))


def test_bounds_broadcast_over_leading_axes_and_map_bad_input_to_nan():
    mg = MultiGame(1.0, 1.0, [(0.5, 2.0), (0.3, 2.5)])
    c = np.zeros((4, 3, 2, 2))
    c[0, 0, 0, 0] = np.nan
    c[1] = 10.0  # outside both: escaped already
    lo, up = mg.bounds(c)
    assert lo.shape == up.shape == (4, 3)
    assert np.isnan(lo[0, 0]) and np.isnan(up[0, 0])
    assert np.all(lo[1] == 0) and np.all(up[1] == 0)
    assert np.all(lo[2:] > 0) and np.all(up[2:] >= lo[2:])
    one_lo, one_up = mg.bounds(np.zeros((2, 2)))
    assert one_lo.shape == one_up.shape == ()
    assert one_up == up[2, 0]
    assert mg.single_values(c).shape == (4, 3, 2)
