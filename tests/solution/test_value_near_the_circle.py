"""The value next to the terminal circle and its usable part (issue 17, defect 8).

There x² + y² − r_d² and y V_r − r_d V_d cancel. The library computes them in
compensated arithmetic; the reference here computes the primary root of eq. (18)'s
quadratic from the exact rational input with 60-digit decimals. What remains is the
rounding of the root's own formula: a few ulps of τ.
"""

from __future__ import annotations

import math
from decimal import Decimal, getcontext
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ddr_escape import Game, Region, feedback
from ddr_escape.solution.compensated import circle_gap, product_difference


def exact_primary_time(game: Game, x: float, y: float) -> float:
    """The positive root τ of (V_r² − V_d²) τ² + 2 (|y| V_r − r_d V_d) τ + (x² + y² − r_d²) = 0."""
    getcontext().prec = 60
    vr, vd = Fraction(game.evader_speed), Fraction(game.pursuer_speed)
    rd, X, Y = Fraction(game.detection_radius), Fraction(abs(x)), Fraction(abs(y))
    a = (vr - vd) * (vr + vd)
    half_b = Y * vr - rd * vd
    c = X * X + Y * Y - rd * rd

    def dec(q: Fraction) -> Decimal:
        return Decimal(q.numerator) / Decimal(q.denominator)

    root = (dec(half_b) ** 2 - dec(a) * dec(c)).sqrt()
    tau = (root - dec(half_b)) / dec(a) if half_b <= 0 else -dec(c) / (dec(half_b) + root)
    return float(tau)


def test_the_audit_state():
    """ρ_v = 0.999, ρ_l = 1000: the library gave 1.02756e-3 s, the exact root is 1.03825e-3 s."""
    game = Game.from_ratios(0.999, 1000.0)
    x, y = 44.710111765452751, 999.00000295591212
    assert float(game.value(x, y)) == pytest.approx(exact_primary_time(game, x, y), rel=1e-13)


@settings(max_examples=200, deadline=None)
@given(
    rho_v=st.floats(0.0, 0.9999),
    log_rho_l=st.floats(0.0, 4.0),
    depth=st.floats(-16.0, -3.0),
    offset=st.floats(-1e-3, 1e-3),
    side=st.sampled_from([1.0, -1.0]),
)
def test_primary_values_next_to_the_usable_part_are_exact(rho_v, log_rho_l, depth, offset, side):
    """States just inside the circle, next to the boundary of the usable part."""
    game = Game.from_ratios(rho_v, 1.0 + 10.0**log_rho_l)
    rd = game.detection_radius
    s = math.acos(rho_v) * (1.0 - abs(offset))  # inside the usable arc, near its end
    r = rd * (1.0 - 10.0**depth)
    x, y = r * math.sin(s), side * r * math.cos(s)
    sol = game.solve(x, y)
    if int(sol.region) not in (Region.PRIMARY, Region.TRANSITION):
        return
    exact = exact_primary_time(game, x, y)
    assert float(sol.value) == pytest.approx(exact, rel=64 * np.finfo(float).eps, abs=1e-300)
    vector = feedback(game, np.array([x]), np.array([y]))
    assert float(feedback(game, x, y)[0]) == float(vector[0][0])


def test_compensated_pieces_are_exact_on_rationals():
    rng = np.random.default_rng(0)
    x = rng.uniform(0, 10, 500)
    y = np.sqrt(np.maximum(100.0 - x * x, 0.0)) * (1 + rng.uniform(-1e-12, 1e-12, 500))
    gap = circle_gap(x, y, 10.0)
    for xi, yi, gi in zip(x, y, gap, strict=True):
        exact = Fraction(xi) ** 2 + Fraction(yi) ** 2 - 100
        assert gi == pytest.approx(float(exact), rel=1e-14, abs=1e-300)
    diff = product_difference(y, 10.0, 0.7)
    for yi, di in zip(y, diff, strict=True):
        assert di == pytest.approx(float(Fraction(yi) - Fraction(10.0) * Fraction(0.7)), rel=1e-14)
