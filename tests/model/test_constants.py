"""The angle wraps of ddr_escape.model._constants: the same bits as Python's floor modulo."""

from __future__ import annotations

import math

from hypothesis import given
from hypothesis import strategies as st

from ddr_escape.model._constants import TWO_PI, _mod_two_pi, wrap_pi, wrap_two_pi

EDGES = [0.0, -0.0, TWO_PI, -TWO_PI, 2 * TWO_PI, -2 * TWO_PI, math.nextafter(2 * TWO_PI, 0.0),
         math.nextafter(-2 * TWO_PI, 0.0), math.nextafter(TWO_PI, 10.0),
         math.nextafter(-TWO_PI, -10.0), math.pi, -math.pi, math.nextafter(TWO_PI, 0.0),
         math.nextafter(-TWO_PI, 0.0), -1e-17, 1e-17, 5e-324, -5e-324, 100.0, -100.0,
         math.inf, -math.inf]


def same(a: float, b: float) -> bool:
    """Equal to the bit (the sign of 0 included), or both NaN."""
    if math.isnan(a) or math.isnan(b):
        return math.isnan(a) and math.isnan(b)
    return a == b and math.copysign(1.0, a) == math.copysign(1.0, b)


@given(st.one_of(st.floats(-20.0, 20.0), st.floats(-13.0, 13.0), st.floats(allow_nan=True),
                 st.sampled_from(EDGES)))
def test_the_fast_modulo_is_python_modulo_to_the_bit(x):
    assert same(_mod_two_pi(x), x % TWO_PI)


@given(st.floats(-1e6, 1e6))
def test_the_wraps_keep_their_ranges_and_formulas(x):
    w = wrap_two_pi(x)
    assert 0.0 <= w < TWO_PI
    out = x % TWO_PI
    assert same(w, 0.0 if out >= TWO_PI else out)
    p = wrap_pi(x)
    assert -math.pi < p <= math.pi
    assert same(p, math.pi - (math.pi - x) % TWO_PI)
