"""The compiled loops of the upper bound (ddr_escape.multi._kernels) against the numpy code.

With numba (the ``fast`` extra) the process that uses the compiled single-region kernel
also runs these loops; they must give what numpy gives:

* the plans' escape times, bit for bit where the C library's sin, cos and hypot agree
  with numpy's, and within a few ulps everywhere;
* S_k, Res_jk and their derivatives (both evaluations), and the pruning's cell bounds;
* whole bounds (N = 2, 3), and the answer of the symmetric state of the memory bug.
"""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("numba")

from ddr_escape.multi import MultiGame  # noqa: E402
from ddr_escape.multi import _kernels as kernels  # noqa: E402
from ddr_escape.multi import _pruning as pruning  # noqa: E402
from ddr_escape.multi import _turn as T  # noqa: E402
from ddr_escape.multi._bounds import plan_times  # noqa: E402
from ddr_escape.solution import _compiled as compiled  # noqa: E402

GAMES = ([(0.6, 2.0), (0.3, 3.0)], [(0.2, 1.5), (0.8, 2.5), (0.4, 2.0)])


def states(mg, n, seed):
    c = np.random.default_rng(seed).uniform(-3.2, 3.2, (4 * n, mg.n_regions, 2))
    return c[(np.linalg.norm(c, axis=-1) <= mg.radii).any(axis=-1)][:n]


@pytest.mark.parametrize("regions", GAMES)
def test_compiled_plan_times_and_bounds_agree_with_numpy(regions):
    mg = MultiGame(1.0, 0.7, regions)
    P = states(mg, 400, 1)
    rng = np.random.default_rng(2)
    turn = rng.uniform(-np.pi / 2, np.pi / 2, (len(P), 12))
    direction = np.where(rng.uniform(size=turn.shape) < 0.5, -1.0, 1.0)
    with compiled.use("numpy"):
        assert kernels.compiled() is None
        ref = plan_times(mg, P, turn, direction)
        lo_ref, up_ref = mg.bounds(P)
    with compiled.use("compiled"):
        assert kernels.compiled() is not None
        got = plan_times(mg, P, turn, direction)
        lo, up = mg.bounds(P)
    assert np.max(np.abs(got - ref) / np.maximum(ref, 1.0)) <= 8 * np.finfo(float).eps
    assert np.mean(got == ref) > 0.9
    # the lower bound is the single-region value's, whose two kernels agree to rounding
    assert np.max(np.abs(lo - lo_ref) / np.maximum(lo_ref, 1.0)) <= 1e-13
    assert np.max(np.abs(up - up_ref) / np.maximum(up_ref, 1.0)) <= 1e-13


@pytest.mark.parametrize("absolute", [False, True])
def test_compiled_stationary_resultant_and_cell_bounds_agree_with_numpy(absolute):
    mg = MultiGame(1.0, 1.0, GAMES[1])
    P = states(mg, 200, 3)
    cf = T._Branches(mg, P)
    s = np.repeat(np.arange(len(P)), 4)
    q = np.tile(np.arange(4), len(P))
    m = np.random.default_rng(4).uniform(0.0, np.pi / 2, s.size)
    rows = np.arange(s.size)
    with compiled.use("compiled"):
        kern = kernels.compiled()
        for k in range(mg.n_regions):
            stat = cf.quadratics(s, q, k)
            got = T._stationary_fn(stat, cf.w, absolute, kern)(rows, m)
            ref = T._stationary(stat, cf.w, m, absolute)
            scale = T._stationary(stat, cf.w, m, True)
            for g, r, sc in zip(got, ref, scale, strict=True):
                assert np.all(np.abs(g - r) <= 1e-13 * sc + 1e-300)
        for j, k in ((0, 1), (0, 2), (1, 2)):
            pair = T._pair(cf, s, q, j, k)
            got = T._resultant_fn(pair, absolute, kern)(rows, m)
            ref = T._resultant(pair, m, absolute)
            scale = T._resultant(pair, m, True)
            for g, r, sc in zip(got, ref, scale, strict=True):
                assert np.all(np.abs(g - r) <= 1e-13 * sc + 1e-300)
        edges = np.linspace(0.0, np.pi / 2, 17)
        for first, fn in ((False, pruning.exit_bound), (True, pruning.first_point_bound)):
            got = pruning._compiled_bounds(kern, cf, edges, first)
            with compiled.use("numpy"):
                ref = fn(cf, edges)
            assert np.array_equal(np.isinf(got), np.isinf(ref))
            fin = np.isfinite(ref)
            assert np.all(np.abs(got[fin] - ref[fin]) <= 1e-13 * np.maximum(ref[fin], 1.0))


def test_compiled_newton_finds_the_roots_of_the_numpy_steps_bit_for_bit():
    """kernels.newton_many runs roots._solve's steps one bracket at a time: the same roots,
    to the bit, for S_k and Res_jk (the numpy iteration over the same compiled points)."""
    from ddr_escape.multi import _roots as roots

    mg = MultiGame(1.0, 1.0, GAMES[1])
    P = states(mg, 300, 5)
    cf = T._Branches(mg, P)
    s = np.repeat(np.arange(len(P)), 4)
    q = np.tile(np.arange(4), len(P))
    with compiled.use("compiled"):
        kern = kernels.compiled()
        stat = cf.quadratics(s, q, 1)
        pair = T._pair(cf, s, q, 0, 1)
        for fn, fn_abs, majorants in (
            (T._stationary_fn(stat, cf.w, False, kern), T._stationary_fn(stat, cf.w, True, kern),
             T._stationary_majorants(stat, cf.w, cf.vr)),
            (T._resultant_fn(pair, False, kern), T._resultant_fn(pair, True, kern),
             T._resultant_majorants(pair, cf.vr)),
        ):
            assert hasattr(fn, "newton")
            rows, x, *_ = roots.isolate_roots(fn, majorants, 0.0, np.pi / 2, fn_abs=fn_abs)
            rows2, x2, *_ = roots.isolate_roots(lambda r, m, fn=fn: fn(r, m), majorants, 0.0,
                                                np.pi / 2, fn_abs=fn_abs)
            assert x.size > 100
            assert np.array_equal(rows, rows2) and np.array_equal(x, x2)


def test_compiled_the_symmetric_state_of_the_memory_bug():
    mg = MultiGame(1, 1, [(0.5, 2)] * 2)
    with compiled.use("compiled"):
        lo, up = mg.bounds([[-2, 0], [2, 0]])
    assert up == pytest.approx(8.0 / 3.0, rel=1e-12)
    assert 0 < lo <= up
