"""The value's twins, side by side: every one-state function and its array twin agree.

``ddr_escape.solution._folded.TWINS`` lists the pairs (issue 21, item 5). Each test below runs
one pair on the same random states of three games and compares them to a few ulps; the first
test checks that the list is complete, so a new one-state function without a twin fails.
"""

from __future__ import annotations

import importlib
import inspect
import math

import numpy as np
import pytest

from ddr_escape import Game
from ddr_escape.model._parameters import unit_game
from ddr_escape.solution import _folded as folded
from ddr_escape.solution import _guess as guess
from ddr_escape.solution import _kernel as kernel
from ddr_escape.solution import _kernel_rotation as kernel_rotation
from ddr_escape.solution import _rotation as rotation
from ddr_escape.solution._folded import TWINS

GAMES = [Game(1.0, 0.6, 1.0, 2.0), Game(1.0, 0.95, 1.0, 2.0), Game(1.0, 0.3, 1.0, 10.0)]
# the compiled loops and helpers of the one-state kernel that are not a twin of an array
# function: they are the loop numba compiles, or the play's own unfolding
NOT_TWINS = {"fold_many", "value_many", "play_one", "play_controls_one", "unfold",
             "wrap", "radius"}


def _resolve(dotted: str):
    module, name = dotted.split(".")
    return getattr(importlib.import_module(f"ddr_escape.solution.{module}"), name)


def test_every_one_state_function_has_its_twin():
    listed = {one for one, _ in TWINS}
    ones = {f"_kernel_rotation.{n}" if n in kernel_rotation.__all__ else f"_kernel.{n}"
            for n in kernel.__all__ if n not in NOT_TWINS}
    assert ones == listed
    for one, many in TWINS:
        assert inspect.isfunction(_resolve(one)), one
        assert inspect.isfunction(_resolve(many)), many
        assert _resolve(many).__doc__ and "twin" in _resolve(many).__doc__, many


def _folded_states(game: Game, n: int, seed: int):
    """Folded states X, Y >= 0 of the unit game inside the disk, some next to the circle."""
    rng = np.random.default_rng(seed)
    rd = unit_game(game).detection_radius
    r = rd * np.sqrt(rng.uniform(0.0, 1.0, n))
    r[: n // 10] = rd * (1.0 - 10.0 ** rng.uniform(-15, -3, n // 10))
    a = rng.uniform(0.0, 0.5 * math.pi, n)
    X, Y = r * np.sin(a), r * np.cos(a)
    return X, Y, np.sqrt(X * X + Y * Y)


def _close(a, b, rel=1e-12):
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    both_nan = np.isnan(a) & np.isnan(b)
    assert np.all(both_nan | (np.abs(a - b) <= rel * (1.0 + np.abs(b)))), np.nanmax(
        np.abs(a - b))


@pytest.mark.parametrize("game", GAMES, ids=["paper", "rho_v 0.95", "rho_l 10"])
def test_fold_and_primary(game):
    unit = unit_game(game)
    rd, rho, s_c, s_d = guess.game_constants(game)
    X, Y, r = _folded_states(game, 1000, 1)  # below GUESS_MIN_STATES: both start midway
    value, s, rot_t, trans_t, cosine, flags = folded.fold(unit, X, Y, r, True)
    assert np.array_equal(folded.fold(unit, X, Y, r, False), value)
    tau, s_p, cos_p, flags_p, is_primary = folded.primary(unit, X, Y, r)
    for n in range(X.size):
        one = kernel.fold_one(X[n], Y[n], r[n], rd, rho, s_c, s_d, None, True)
        _close(one[:4], (value[n], s[n], rot_t[n], trans_t[n]))
        assert one[5] == flags[n]
        p = kernel.primary_one(X[n], Y[n], r[n], rd, rho, True)
        assert (p[5] >= 0) == is_primary[n]
        if is_primary[n]:
            _close((p[0], p[1], p[4]), (tau[n], s_p[n], cos_p[n]))
            assert p[5] == flags_p[n]
            _close(one[4], cosine[n])
    assert 0 < is_primary.sum() < X.size or game.pursuer_speed == 0.3


@pytest.mark.parametrize("game", GAMES, ids=["paper", "rho_v 0.95", "rho_l 10"])
def test_rotation_solve_residual_and_excess(game):
    unit = unit_game(game)
    rd, rho, s_c, s_d = guess.game_constants(game)
    X, Y, r = _folded_states(game, 3000, 2)
    rot = ~folded.primary(unit, X, Y, r, False)[4]
    X, Y, r = X[rot][:400], Y[rot][:400], r[rot][:400]
    assert X.size > 50
    beta = np.arctan2(X, Y)
    lo, hi = rotation.rotation_bracket(unit, r)
    excess = rotation.excess_of(X, Y, r, rd)
    V, T, tau_s, s = folded.rotation(unit, r, X, Y, X.size)
    s_many, T_many, tau_many, _ = rotation.solve_unit(unit, lo, hi, r, beta, 0.5 * (lo + hi),
                                                      excess=excess)
    probe = 0.5 * (lo + hi)
    res_many = rotation.residual(probe, r, beta, rd, rho, excess)
    for n in range(X.size):
        e = kernel_rotation.excess_of(X[n], Y[n], r[n], rd)
        assert e == excess[n]
        one = kernel_rotation.rotation_one(r[n], beta[n], lo[n], hi[n], 0.5 * (lo[n] + hi[n]),
                                           rd, rho, e)
        _close((one[0], one[1], one[2]), (V[n], s[n], T[n]))
        sol = kernel_rotation.solve_rotation_one(r[n], beta[n], lo[n], hi[n],
                                                 0.5 * (lo[n] + hi[n]), rd, rho, e)
        _close(sol[:3], (s_many[n], T_many[n], tau_many[n]))
        res = kernel_rotation.residual(probe[n], r[n], beta[n], rd, rho, e)
        _close(res, [c[n] for c in res_many])


def test_onto_circle_and_guess():
    game = GAMES[0]
    unit = unit_game(game)
    rd = unit.detection_radius
    rng = np.random.default_rng(3)
    a = rng.uniform(0.0, 0.5 * math.pi, 200)
    X, Y = rd * np.sin(a) * (1 + 3e-16), rd * np.cos(a) * (1 + 3e-16)
    radius = np.sqrt(X * X + Y * Y)
    assert np.any(radius > rd)
    Xm, Ym, rm = folded.onto_circle(X, Y, radius, rd)
    for n in np.nonzero(radius > rd)[0]:
        assert kernel.onto_circle_one(X[n], Y[n], radius[n], rd) == (Xm[n], Ym[n], rm[n])
    assert np.all(rm <= rd)

    table = guess.guess_table(unit)
    X, Y, r = _folded_states(game, 500, 4)
    beta = np.arctan2(X, Y)
    lo, hi = rotation.rotation_bracket(unit, r)
    many = guess.initial_guess(table, r, beta, lo, hi)
    for n in range(X.size):
        assert kernel_rotation.guess_at(table, r[n], beta[n], lo[n], hi[n]) == pytest.approx(
            many[n], rel=1e-14, abs=1e-15)
