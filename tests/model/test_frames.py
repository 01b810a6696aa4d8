"""Tests of ddr_escape.frames: the transformation of eq. (2) and its inverse."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from ddr_escape.model._frames import (
    pursuer_heading_from_reduced,
    realistic_to_reduced,
    reduced_heading_from_realistic,
    reduced_to_realistic,
)

coord = st.floats(-1e3, 1e3)
angle = st.floats(-10, 10)


@given(xp=coord, yp=coord, xe=coord, ye=coord, th=angle)
def test_round_trip_realistic_reduced_realistic(xp, yp, xe, ye, th):
    x, y = realistic_to_reduced(xp, yp, xe, ye, th)
    xp2, yp2 = reduced_to_realistic(x, y, xe, ye, th)
    assert xp2 == pytest.approx(xp, abs=1e-9)
    assert yp2 == pytest.approx(yp, abs=1e-9)
    # a rotation keeps the distance
    assert np.hypot(x, y) == pytest.approx(np.hypot(xp - xe, yp - ye), abs=1e-9)


def test_conventions_heading_is_plus_y_and_x_is_the_robots_right():
    # robot at the origin heading along world +x (θ = 0): ahead is reduced +y
    assert np.allclose(realistic_to_reduced(1.0, 0.0, 0.0, 0.0, 0.0), (0.0, 1.0))
    # the robot's right (world -y when heading +x) is reduced +x
    assert np.allclose(realistic_to_reduced(0.0, -1.0, 0.0, 0.0, 0.0), (1.0, 0.0))


def test_vectorised_and_broadcast():
    rng = np.random.default_rng(0)
    xp, yp = rng.normal(size=(2, 7, 3))
    x, y = realistic_to_reduced(xp, yp, 0.5, -0.2, rng.normal(size=3))
    assert x.shape == y.shape == (7, 3)


def test_bad_input():
    with pytest.raises(ValueError, match="shapes"):
        realistic_to_reduced(np.zeros(3), np.zeros(4), 0, 0, 0)
    with pytest.raises(ValueError, match="xp"):
        realistic_to_reduced(1j, 0, 0, 0, 0)


@given(v2=angle, th=angle)
def test_heading_round_trip(v2, th):
    psi = pursuer_heading_from_reduced(v2, th)
    assert np.isclose(np.cos(reduced_heading_from_realistic(psi, th) - v2), 1.0)
