"""The value next to the terminal circle and its usable part (issue 17, defect 8).

There x² + y² − r_d² and y V_r − r_d V_d cancel. The library computes them in
compensated arithmetic; the reference here computes the primary root of eq. (18)'s
quadratic from the exact rational input with 60-digit decimals. What remains is the
rounding of the root's own formula: a few ulps of τ.

Where ρ_v is small the rotation region reaches the circle next to the end of the usable
part, and the rotation residual cancels there too. Its reference is independent of the
library's construction: the best rotate-in-place-then-drive plan (the rotation region's
optimal play), minimised over the turn angle in 50-digit arithmetic, against a region
that may be anywhere within V_d t of its start.
"""

from __future__ import annotations

import math
from decimal import Decimal, getcontext
from fractions import Fraction

import mpmath as mp
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ddr_escape import Game, Region, feedback
from ddr_escape.model._policy import NEWTON_ULPS
from ddr_escape.solution._compensated import circle_gap, product_difference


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


def exact_rotation_time(game: Game, x: float, y: float, turn_hint: float) -> float:
    """The fastest plan "turn in place by θ, then drive straight" from (x, y), in 50 digits.

    The plan escapes at the first t with |q(t) − c| = r_d + V_d t (q the robot's position,
    c the region's start): the region can be anywhere within V_d t of c. T(θ) is
    minimised by a scan (log-spaced and around ``turn_hint``, the library's turn in rad,
    used only as a place to look) and a golden-section search.
    """
    with mp.workdps(50):
        X, Y = mp.mpf(x), mp.mpf(y)
        vr, vd, b = (mp.mpf(v) for v in (game.evader_speed, game.pursuer_speed,
                                          game.half_axle))
        rd = mp.mpf(game.detection_radius)

        def plan_time(theta):
            best = mp.inf
            turn = abs(theta) * b / vr
            for way in (1, -1):
                hx, hy = way * mp.sin(theta), way * mp.cos(theta)
                reach = rd + vd * turn
                a = vr * vr - vd * vd
                half = -(hx * X + hy * Y) * vr - reach * vd
                c = X * X + Y * Y - reach * reach
                disc = half * half - a * c
                if disc >= 0:
                    u = (-half + mp.sqrt(disc)) / a
                    if u >= 0:
                        best = min(best, turn + u)
            return best

        hint = mp.mpf(abs(turn_hint))
        scan = [mp.mpf(0)] + [mp.mpf(10) ** (k / mp.mpf(8)) for k in range(-120, 1)]
        if hint > 0:
            scan += [hint * (1 + mp.mpf(k) / 20) for k in range(-19, 21)]
        best_t, best_th = min((plan_time(sg * th), sg * th) for th in scan for sg in (1, -1))
        if best_th == 0:
            return float(best_t)
        lo, hi = sorted((best_th * mp.mpf("0.8"), best_th * mp.mpf("1.25")))
        for _ in range(160):
            m1, m2 = lo + (hi - lo) * mp.mpf("0.381966"), lo + (hi - lo) * mp.mpf("0.618034")
            if plan_time(m1) < plan_time(m2):
                hi = m2
            else:
                lo = m1
        return float(min(best_t, plan_time((lo + hi) / 2)))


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
    if int(sol.region) == Region.PRIMARY:
        exact = exact_primary_time(game, x, y)
        assert float(sol.value) == pytest.approx(exact, rel=64 * np.finfo(float).eps,
                                                 abs=1e-300)
    else:
        # the rotation region (or the transition surface between): the plan's time, up to
        # the solve's resolution in s. It stops within NEWTON_ULPS ulps of s, near π/2
        # here, and dV/ds ≈ −2 (b/V_r per rad); β and s add a few ulps of rounding
        turn = float(sol.rotation_time) * game.evader_speed / game.half_axle
        exact = exact_rotation_time(game, x, y, turn)
        resolution = ((2 * NEWTON_ULPS + 4) * np.finfo(float).eps * math.pi / 2
                      * game.half_axle / game.evader_speed)
        assert float(sol.value) == pytest.approx(exact, rel=1e-9, abs=resolution)
    vector = feedback(game, np.array([x]), np.array([y]))
    assert float(feedback(game, x, y)[0]) == float(vector[0][0])


def test_the_rotation_region_next_to_the_circle():
    """Found by hypothesis: ρ_v ≈ 1.2e-7, r = r_d (1 − 1e-16) at the end of the usable part.

    The library gave 1.2497e-07 s (TRANSITION); the best turn-then-drive plan takes
    1.5911e-07 s: the residual's √(r² − cos² s) − r_d had cancelled.
    """
    game = Game.from_ratios(1.192092896e-07, 1 + 10**0.9934627661550046)
    rd = game.detection_radius
    s = math.acos(1.192092896e-07)
    r = rd * (1 - 1e-16)
    x, y = r * math.sin(s), r * math.cos(s)
    sol = game.solve(x, y)
    exact = exact_rotation_time(game, x, y, float(sol.rotation_time))
    assert int(sol.region) == Region.ROTATION
    assert float(sol.value) == pytest.approx(exact, rel=1e-8)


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
