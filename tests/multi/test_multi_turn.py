"""The certified root isolation behind the exact upper bound (ddr_escape.multi._turn).

* the majorants bound F, F' (absolute-value evaluation) and F'' on dense grids, for the
  stationary function S_k and the resultant Res_jk;
* every sign change of S_k and Res_jk on a dense grid has a returned root in it;
* the pruning bound never exceeds the plan's escape time inside its cell;
* isolate_roots on a function with known roots finds each of them, to rounding.
"""

from __future__ import annotations

import numpy as np
import pytest

from ddr_escape.multi import MultiGame
from ddr_escape.multi import _pruning as pruning
from ddr_escape.multi import _roots as R
from ddr_escape.multi import _turn as T
from ddr_escape.multi._bounds import plan_times

GAMES = ([(0.6, 2.0), (0.3, 3.0)], [(0.8, 2.5), (0.2, 1.5)], [(0.5, 2.0), (0.45, 2.1)])
DENSE = np.linspace(0.0, np.pi / 2, 4001)


def problems(regions, seed, n=60, half_axle=1.0):
    """(game, branches, stationary problems, pair problems) for random held states."""
    rng = np.random.default_rng(seed)
    mg = MultiGame(1.0, half_axle, regions)
    c = rng.uniform(-3.0, 3.0, (6 * n, 2, 2))
    c = c[(np.linalg.norm(c, axis=-1) <= mg.radii).any(axis=-1)][:n]
    cf = T._Branches(mg, c)
    s = np.repeat(np.arange(len(c)), 4)
    q = np.tile(np.arange(4), len(c))
    stat = cf.quadratics(s, q, np.zeros(s.size, dtype=int))
    pair = T._pair(cf, s, q, np.zeros(s.size, dtype=int), np.ones(s.size, dtype=int))
    return mg, c, cf, stat, pair


def on_grid(f, problems_):
    """F, F' and |F|_abs, |F'|_abs on the dense grid, shape (grid, problems)."""
    rows = np.arange(next(iter(problems_.values())).size)
    vals = [f(T._take(problems_, rows), np.full(rows.size, m), False) for m in DENSE]
    absv = [f(T._take(problems_, rows), np.full(rows.size, m), True) for m in DENSE]
    F = np.stack([v[0] for v in vals])
    F1 = np.stack([v[1] for v in vals])
    return F, F1, np.stack([v[0] for v in absv]), np.stack([v[1] for v in absv])


@pytest.mark.parametrize("regions", GAMES)
@pytest.mark.parametrize("half_axle", [1.0, 0.4])
def test_the_majorants_bound_the_functions_and_their_derivatives(regions, half_axle):
    mg, c, cf, stat, pair = problems(regions, 1, half_axle=half_axle)
    cases = [
        (lambda p, m, a: T._stationary(p, cf.w, m, a), stat,
         T._stationary_majorants(stat, cf.w, cf.vr)),
        (T._resultant, pair, T._resultant_majorants(pair, cf.vr)),
    ]
    for f, prob, (m0, m1, m2) in cases:
        F, F1, Fa, F1a = on_grid(f, prob)
        assert np.all(Fa <= m0 * (1 + 1e-12))
        assert np.all(F1a <= m1 * (1 + 1e-12))
        assert np.all(np.abs(F) <= Fa * (1 + 1e-12))
        # F'' by differences of the exact F' (a grid fine enough for these smooth functions)
        F2 = np.diff(F1, axis=0) / np.diff(DENSE)[:, None]
        assert np.all(np.abs(F2) <= m2 * (1 + 1e-6))
        # and F' is the derivative of F (the jets are right)
        mid = 0.5 * (F1[1:] + F1[:-1])
        np.testing.assert_allclose(np.diff(F, axis=0) / np.diff(DENSE)[:, None], mid,
                                   rtol=1e-4, atol=1e-6 * m1.max())


@pytest.mark.parametrize("regions", GAMES)
def test_every_sign_change_on_a_dense_grid_has_a_root(regions):
    mg, c, cf, stat, pair = problems(regions, 2)
    cases = [
        (lambda rows, m: T._stationary(T._take(stat, rows), cf.w, m),
         lambda p, m, a: T._stationary(p, cf.w, m, a), stat,
         T._stationary_majorants(stat, cf.w, cf.vr)),
        (lambda rows, m: T._resultant(T._take(pair, rows), m), T._resultant, pair,
         T._resultant_majorants(pair, cf.vr)),
    ]
    found_any = 0
    for fn, f, prob, maj in cases:
        rr, x, ur, _, _ = R.isolate_roots(fn, maj, 0.0, np.pi / 2)
        assert ur.size == 0  # no undecided cell on these states
        F = on_grid(f, prob)[0]
        change = np.nonzero(np.sign(F[1:]) * np.sign(F[:-1]) < 0)
        for i, row in zip(*change, strict=True):
            mine = x[rr == row]
            assert np.any((mine >= DENSE[i] - 1e-12) & (mine <= DENSE[i + 1] + 1e-12)), (i, row)
            found_any += 1
        # each returned root is a root: F changes sign within a few ulp of it
        rows = np.arange(rr.size)
        sub = T._take(prob, rr)
        lo = f(sub, x - 1e-13 * np.maximum(x, 1e-3), False)[0]
        hi = f(sub, x + 1e-13 * np.maximum(x, 1e-3), False)[0]
        scale = 64 * np.finfo(float).eps * maj[0][rr]
        assert np.all((np.sign(lo) * np.sign(hi) <= 0) | (np.abs(lo) <= scale)
                      | (np.abs(hi) <= scale)), rows
    assert found_any > 20


def test_isolate_roots_finds_known_roots_to_rounding():
    """F(m) = (m - r1)(m - r2)(m - r3) with roots placed close together."""
    roots = np.array([[0.3, 0.3 + 1e-4, 1.2], [0.05, 0.9, 0.9 + 1e-6]])

    def fn(rows, m):
        r = roots[rows]
        d = m[:, None] - r
        F = d.prod(axis=1)
        F1 = d[:, 1] * d[:, 2] + d[:, 0] * d[:, 2] + d[:, 0] * d[:, 1]
        return F, F1

    # |m - r| <= π/2 on [0, π/2]: |F|_abs <= 4, |F'|_abs <= 3 (π/2)² < 8, |F''| <= 6 π/2 < 10
    maj = (np.full(2, 4.0), np.full(2, 8.0), np.full(2, 10.0))
    rr, x, ur, _, _ = R.isolate_roots(fn, maj, 0.0, np.pi / 2)
    assert ur.size == 0
    for row in range(2):
        gap = np.abs(x[rr == row][:, None] - roots[row][None, :])
        assert np.all(gap.min(axis=0) <= 1e-14)  # every root found ...
        # ... and nothing else, but for cell ends where |F| is within its rounding bound
        mine = x[rr == row]
        extra = gap.min(axis=1) > 1e-14
        value = fn(np.full(extra.sum(), row), mine[extra])[0]
        assert np.all(np.abs(value) <= 64 * np.finfo(float).eps * maj[0][row])


@pytest.mark.parametrize("regions", GAMES)
def test_the_pruning_bound_never_exceeds_the_escape_time_in_its_cell(regions):
    mg, c, cf, _, _ = problems(regions, 3)
    held = cf.p2 <= cf.r * cf.r
    edges = np.linspace(0.0, np.pi / 2, 17)
    lb = pruning.lower_bound(cf, held, pruning.exit_bound(cf, edges), edges)  # (S, 4, 16)
    m = np.linspace(0.0, np.pi / 2, 1601)
    cell = np.minimum(np.searchsorted(edges, m, side="right") - 1, 15)
    for q in range(4):
        turns = T.BRANCH_SIGNS[q] * m
        t = plan_times(mg, c, np.broadcast_to(turns, (len(c), m.size)), T.BRANCH_DIRECTIONS[q])
        assert np.all(lb[:, q, cell] <= t * (1 + 1e-12))
        # and it is not vacuous: it is at least the turning time of the cell's start
        assert np.all(lb[:, q, :] >= mg.half_axle / mg.evader_speed * edges[:-1])


@pytest.mark.parametrize("regions", GAMES)
def test_the_interval_bounds_hold_inside_their_cells(regions):
    """exit_bound <= hi_i(m) and first_point_bound <= min(I_i(m) ∩ [0, ∞)) on every cell."""
    mg, c, cf, _, _ = problems(regions, 4)
    edges = np.linspace(0.0, np.pi / 2, 17)
    exits, first = pruning.exit_bound(cf, edges), pruning.first_point_bound(cf, edges)
    m = np.linspace(0.0, np.pi / 2, 1601)
    cell = np.minimum(np.searchsorted(edges, m, side="right") - 1, 15)
    checked = 0
    for q in range(4):
        for i in range(2):
            # the interval of f_i at each turn, directly from the quadratic
            u = T.BRANCH_DIRECTIONS[q] * np.stack([T.BRANCH_SIGNS[q] * np.sin(m), np.cos(m)])
            a = mg.radii[i] + mg.speeds[i] * mg.half_axle / mg.evader_speed * m
            B = mg.evader_speed * (c[:, i, 0, None] * u[0] + c[:, i, 1, None] * u[1])
            B = B + a * mg.speeds[i]
            C = np.sum(c[:, i] ** 2, axis=-1)[:, None] - a * a
            A = mg.evader_speed ** 2 - mg.speeds[i] ** 2
            D = B * B - A * C
            ok = D >= 0
            hi = (B + np.sqrt(np.maximum(D, 0))) / A
            lo = (B - np.sqrt(np.maximum(D, 0))) / A
            live = ok & (hi >= 0)
            assert np.all((exits[:, q, i, cell] <= hi * (1 + 1e-12) + 1e-12)[live])
            assert np.all((first[:, q, i, cell] <= np.maximum(lo, 0) * (1 + 1e-12) + 1e-12)[live])
            checked += live.sum()
    assert checked > 1000
