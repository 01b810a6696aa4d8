"""Compensated arithmetic for the quantities that cancel next to the terminal circle.

Next to the circle x² + y² − r_d² is the difference of two nearly equal numbers, and
next to the boundary of the usable part so is y V_r − r_d V_d. Rounding x² + y² (or
hypot) first loses an ulp of r², which there is the whole answer: at ρ_v = 0.999,
ρ_l = 1000 the value came out 1 % off. These functions compute both with Dekker's
exact products and Knuth's exact sums, to a relative error of a few ulps of the
result itself, for arrays (:func:`circle_gap`, :func:`product_difference`) and for
one state (:func:`circle_gap_one`, :func:`product_difference_one`).
"""

from __future__ import annotations

import numpy as np

__all__ = ["circle_gap", "circle_gap_one", "product_difference", "product_difference_one"]

_SPLIT = 134217729.0  # 2**27 + 1: Veltkamp's splitting constant for float64


def _two_product(a, b):
    """(p, e) with p = fl(a b) and a b = p + e exactly (Dekker; no overflow assumed)."""
    p = a * b
    ta = _SPLIT * a
    a_hi = ta - (ta - a)
    a_lo = a - a_hi
    tb = _SPLIT * b
    b_hi = tb - (tb - b)
    b_lo = b - b_hi
    e = ((a_hi * b_hi - p) + a_hi * b_lo + a_lo * b_hi) + a_lo * b_lo
    return p, e


def _two_sum(a, b):
    """(s, e) with s = fl(a + b) and a + b = s + e exactly (Knuth)."""
    s = a + b
    bb = s - a
    e = (a - (s - bb)) + (b - bb)
    return s, e


def circle_gap(x: np.ndarray, y: np.ndarray, r: float) -> np.ndarray:
    """x² + y² − r², elementwise, to a few ulps of the result (arrays, same shape)."""
    px, ex = _two_product(x, x)
    py, ey = _two_product(y, y)
    pr, er = _two_product(r, r)
    s1, e1 = _two_sum(px, py)
    s2, e2 = _two_sum(s1, -pr)
    return s2 + (((e1 + e2) + (ex + ey)) - er)


def product_difference(y: np.ndarray, a: float, b: float) -> np.ndarray:
    """y − a b, elementwise, with the product a b rounded only once at the end."""
    p, e = _two_product(a, b)
    return (y - p) - e


def circle_gap_one(x: float, y: float, r: float) -> float:
    """:func:`circle_gap` of one state in Python floats: the same IEEE operations, bit for bit."""
    return circle_gap(x, y, r)  # type: ignore[arg-type, return-value]


def product_difference_one(y: float, a: float, b: float) -> float:
    """:func:`product_difference` of one state in Python floats."""
    return product_difference(y, a, b)  # type: ignore[arg-type, return-value]
