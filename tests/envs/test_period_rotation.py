"""The one-period reply's own trigonometry (envs._trig) and rotation solve (envs._period_rotation).

The arctangent is within 2 ulps of libm's atan, atan2 and acos. The rotation solve is
the value kernel's (solution._kernel_rotation.rotation_one) with that arithmetic: the same
number of residual evaluations from the same start, the terminal angle within a few ulps and
the value within a few ulps of it.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from ddr_escape import Game
from ddr_escape.envs import _period_rotation as rotation
from ddr_escape.envs import _trig as trig
from ddr_escape.model._policy import EPS
from ddr_escape.solution import _kernel as kernel
from ddr_escape.solution._guess import game_constants, guess_table

GAMES = {"paper": Game.paper(), "rho_v=0.95": Game.from_ratios(rho_v=0.95, rho_l=2.0),
         "rho_l=10": Game.from_ratios(rho_v=0.6, rho_l=10.0)}


def ulps(mine: float, ref: float) -> float:
    return abs(mine - ref) / math.ulp(ref) if ref != 0.0 else abs(mine) / 5e-324


def test_the_arctangent_is_within_two_ulps_of_libm():
    rng = np.random.default_rng(21)
    t = np.concatenate([rng.random(5000) * 3.0, 10.0 ** rng.uniform(-300, 300, 4000),
                        [0.0, 1.0, *trig._ATAN_CUT, *trig._ATAN_C]])
    for v in t:  # around each breakpoint of the reduction too
        for w in (float(v), math.nextafter(float(v), 0.0), math.nextafter(float(v), math.inf)):
            assert ulps(trig.atan_pos(w), math.atan(w)) <= 2.0
    y, x = rng.random(5000), rng.random(5000)
    y[:100] = 0.0
    x[100:200] = 0.0
    for a, b in zip(y, x, strict=True):
        if a == 0.0 and b == 0.0:
            continue
        assert ulps(trig.atan2_pos(float(a), float(b)), math.atan2(a, b)) <= 2.0
    for r in np.concatenate([rng.random(5000), [0.0, 1.0, 1.0 - 1e-12, 1e-300]]):
        assert ulps(trig.acos_poly(float(r)), math.acos(r)) <= 2.0


@pytest.mark.parametrize("name", list(GAMES))
def test_the_rotation_solve_is_the_value_kernels(name):
    game = GAMES[name]
    rd, rho, s_c, s_d = game_constants(game)
    table = guess_table(game)
    rng = np.random.default_rng(22)
    r = rd * np.sqrt(rng.random(6000))
    r[:500] = rd * (1.0 - 1e-3 * rng.random(500))  # next to the circle
    beta = 0.5 * math.pi * rng.random(6000)
    solved = 0
    for ri, bi in zip(r, beta, strict=True):
        X, Y = float(ri * math.sin(bi)), float(ri * math.cos(bi))
        ru = kernel.radius(X, Y)
        if kernel.primary_one(X, Y, ru, rd, rho, False)[5] >= 0:
            continue
        b_ref, b_mine = math.atan2(X, Y), trig.atan2_pos(X, Y)
        assert ulps(b_mine, b_ref) <= 2.0
        lo = s_c if ru >= 1.0 else min(max(s_c, math.acos(ru)), s_d)
        s0 = kernel.guess_at(table, ru, b_ref, lo, s_d)
        excess = kernel.excess_of(X, Y, ru, rd)
        for start in (s0, 0.5 * (lo + s_d)):  # the table's start and the bracket's midpoint
            ref = kernel.rotation_one(ru, b_ref, lo, s_d, start, rd, rho, excess)
            mine = rotation.rotation_poly(ru, b_ref, lo, s_d, start, rd, rho, excess)
            assert mine[6] == ref[6]  # the same evaluations
            assert mine[5] == ref[5]  # the same flags (rotation or the transition surface)
            assert abs(mine[1] - ref[1]) <= 8 * EPS  # s (rad: its rounding is absolute)
            # the value: the two solves' s differ by a few ulps, which the value's slope in s
            # amplifies (22 ulps at ρ_v 0.95, where the value kernel moves cos s and sin s
            # between iterates by series)
            assert abs(mine[0] - ref[0]) <= 32 * EPS * ref[0]
            assert abs(mine[2] - ref[2]) <= 8 * EPS * (1.0 + ref[0])  # the rotation time
        solved += 1
    assert solved > 500
