"""The numerical value (ddr_escape.multi._numerical, .semi_lagrangian) on small grids.

Every solve here takes a second or less: 4-D grids of 9^4 to 17^4 nodes, 2-D grids of
up to 161^2. The claims (docs/multi.md, "The numerical value"): the scheme is monotone
and consistent, it is exact on the slices where the value is known (within its error),
and the result lies inside the certified bounds.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ddr_escape.multi import MultiGame
from ddr_escape.multi import _semi_lagrangian as sl
from ddr_escape.multi._numerical import NumericalValue, grid_bounds, numerical_value
from ddr_escape.solution._value import value

MG = MultiGame(1.0, 1.0, [(0.5, 2.0), (0.3, 2.5)])
_CACHE: dict[object, object] = {}


def solved(n: int, **kw) -> NumericalValue:
    key = (n, tuple(sorted(kw.items())))
    if key not in _CACHE:
        if ("bounds", n) not in _CACHE:
            _CACHE[("bounds", n)] = grid_bounds(MG, np.linspace(-2.625, 2.625, n))
        _CACHE[key] = numerical_value(MG, n, bounds=_CACHE[("bounds", n)], **kw)
    return _CACHE[key]


def setup(n: int, planes: int, speeds=(0.5, 0.3), b: float = 1.0):
    axis = np.linspace(-2.625, 2.625, n)
    h = axis[1] - axis[0]
    rot = (sl.rotation_matrix(axis, h / b), sl.rotation_matrix(axis, -h / b))
    return axis, h, tuple(v * h for v in speeds[:planes]), rot


def states(axis: np.ndarray, planes: int) -> np.ndarray:
    grids = np.meshgrid(*([axis] * (2 * planes)), indexing="ij")
    return np.stack(grids, axis=-1).reshape(grids[0].shape + (planes, 2))


# ---------------------------------------------------------------- monotone
@pytest.mark.parametrize("planes", [1, 2])
@pytest.mark.parametrize("informed", ["regions", "robot", "split", "mixed"])
@pytest.mark.parametrize("shift", [1, 2, 2.5, 3])
@settings(max_examples=10, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
def test_the_step_is_monotone(planes, informed, shift, seed):
    """T <= T' at every node implies S[T] <= S[T'] at every node (the four information
    patterns, "mixed" with w = 0.7; Δt = h, 2 h, 2.5 h (a fractional translation,
    interpolated) and 3 h, with the target data beyond the box), including a region of speed
    0.8 V_r, whose move needs two (Δt = h) to four (3 h) sub-steps."""
    from ddr_escape.multi._grid_data import edge_data

    rng = np.random.default_rng(seed)
    n = 9 if planes == 2 else 31
    axis, h, _, _ = setup(n, planes)
    dt = shift * h
    speeds = (0.8, 0.3)[:planes]
    rhos = tuple(v * dt for v in speeds)
    rot = (sl.rotation_matrix(axis, dt), sl.rotation_matrix(axis, -dt))
    game = MultiGame(1.0, 1.0, [(0.8, 2.0), (0.3, 2.5)][:planes])

    def edges_of(pattern):
        moved = {"regions": rhos, "split": tuple(0.5 * r for r in rhos)}.get(pattern)
        return tuple(edge_data(game, axis, s, moved) for s in (-shift, shift))

    edges = ((edges_of("regions"), edges_of("robot")) if informed == "mixed"
             else edges_of(informed))
    assert all(e[0].size > 0 for e in (edges[0] + edges[1] if informed == "mixed" else edges))
    shape = (n,) * (2 * planes)
    T = rng.uniform(0, 5, shape)
    # rough data (jumps of several seconds) and a non-negative increase on a random set
    bump = rng.uniform(0, 3, shape) * (rng.random(shape) < 0.3)
    S1 = sl.scheme_step(T, dt, rhos, h, rot, informed, shift, edges, weight=0.7)
    S2 = sl.scheme_step(T + bump, dt, rhos, h, rot, informed, shift, edges, weight=0.7)
    assert np.all(S2 >= S1 - 1e-12)


def test_a_fractional_translation_interpolates_between_the_whole_ones():
    """_shift_y by s + f nodes is (1 - f) times the shift by s plus f times the shift by
    s + 1 (per plane; on two planes the product weights), and a whole step is exact."""
    rng = np.random.default_rng(1)
    W = rng.uniform(0, 5, (7, 7, 7, 7))
    a, b = sl._shift_y(W, 2), sl._shift_y(W, 3)
    np.testing.assert_array_equal(sl._shift_y(W, 2.0), a)
    mixed = sl._shift_y(sl._shift_y(W, 2), 0)  # sanity: shift 0 is the identity
    np.testing.assert_array_equal(mixed, a)
    half = sl._shift_y(W, 2.25)
    assert np.all(half >= np.minimum(a, b).min() - 1e-12)
    # on one plane: exactly the linear interpolation
    P = rng.uniform(0, 5, (9, 9))
    np.testing.assert_allclose(sl._shift_y(P, -1.25),
                               0.25 * sl._shift_y(P, -2) + 0.75 * sl._shift_y(P, -1), atol=1e-12)
    # an affine field in y moves exactly (away from the replicated edges)
    axis = np.arange(9.0)
    F = np.broadcast_to(0.5 * axis, (9, 9)).copy()  # F[i, j] = 0.5 j
    np.testing.assert_allclose(sl._shift_y(F, 1.5)[:, :6],
                               np.broadcast_to(0.5 * (axis[:6] + 1.5), (9, 6)), atol=1e-12)


def test_a_move_faster_than_the_substep_rule_would_not_be_monotone():
    """The sub-step rule is needed: one upwind step of ρ = h is not monotone (a check that the
    monotonicity test above can fail)."""
    n = 15
    axis = np.linspace(-1, 1, n)
    h = axis[1] - axis[0]
    T = np.zeros((n, n))
    T[7, 8] = T[8, 7] = 1.0
    T2 = T.copy()
    T2[7, 7] = 0.5  # larger at the node itself

    def one_step(A):  # ρ = h > h/√2 in a single upwind step
        return A + h * np.sqrt(sl._upwind_gain(A, 0, h) + sl._upwind_gain(A, 1, h))

    assert one_step(T2)[7, 7] < one_step(T)[7, 7]  # raising T lowered the step: not monotone
    assert sl.region_move(T2, 0, h, h)[7, 7] >= sl.region_move(T, 0, h, h)[7, 7]


def test_larger_data_give_a_larger_value():
    """The solve is monotone in its data: raising the Dirichlet data and the bounds raises
    the solution everywhere (and lowering lowers it)."""
    n = 13
    axis = np.linspace(-2.625, 2.625, n)
    lower, upper = grid_bounds(MG, axis)
    rng = np.random.default_rng(3)
    bump = rng.uniform(0, 0.5, lower.shape) * (upper > 0)
    base = numerical_value(MG, n, bounds=(lower, upper)).values
    up = numerical_value(MG, n, bounds=(lower + bump, upper + bump)).values
    down = numerical_value(MG, n, bounds=(lower, np.maximum(lower, upper - bump))).values
    assert np.all(up >= base - 1e-9) and np.any(up > base + 1e-3)
    assert np.all(down <= base + 1e-9) and np.any(down < base - 1e-3)


def test_the_fixed_point_does_not_depend_on_the_start():
    """From the upper bound the iterates decrease, from the lower they increase; both stop at
    the same fixed point (to the tolerance times the iterations)."""
    a = solved(17, start="upper")
    b = solved(17, start="lower")
    assert a.metadata["converged"] and b.metadata["converged"]
    np.testing.assert_allclose(a.values, b.values, atol=1e-6)


# ---------------------------------------------------------------- consistent
def _phi(P):
    x1, y1 = P[..., 0, 0], P[..., 0, 1]
    if P.shape[-2] == 1:
        return 0.3 * x1**2 + 0.1 * y1**2 - 0.4 * x1 + 0.2 * x1 * y1 + 0.7 * y1
    x2, y2 = P[..., 1, 0], P[..., 1, 1]
    return 0.3 * x1**2 + 0.2 * y1 * x2 + 0.5 * y2 + 0.1 * y1**2 - 0.4 * x1 + 0.2 * y2**2


def _hamiltonian(P, speeds, vr=1.0, b=1.0, eps=1e-6):
    """1 + min_u ∇φ·f(p, u) + Σ V_i |∇_i φ|, by central differences of φ (eq. 3)."""
    grad = np.zeros(P.shape)
    for i in range(P.shape[-2]):
        for k in range(2):
            d = np.zeros(P.shape[-2:])
            d[i, k] = eps
            grad[..., i, k] = (_phi(P + d) - _phi(P - d)) / (2 * eps)
    x, y = P[..., 0], P[..., 1]
    gx, gy = grad[..., 0], grad[..., 1]
    forward = (-vr * gy).sum(-1)
    spin = (gx * y - gy * x).sum(-1) * (vr / b)
    robot = np.minimum(np.minimum(forward, -forward), np.minimum(spin, -spin))
    regions = sum(v * np.hypot(gx[..., i], gy[..., i]) for i, v in enumerate(speeds))
    return 1.0 + robot + regions


@pytest.mark.parametrize("planes", [1, 2])
def test_the_scheme_is_consistent_to_first_order(planes):
    """(S[φ] - φ)/Δt tends to 1 + H(p, ∇φ) for a smooth φ with an error O(h), at nodes away
    from the faces. 2-D (41^2, 81^2): the largest error is below 1.3 h and halves with h.
    4-D (13^4, 25^4): the mean error is below 0.4 h and halves, the largest below 1.5 h."""
    stats = []
    for n in ((13, 25) if planes == 2 else (41, 81)):
        axis, h, rhos, rot = setup(n, planes)
        P = states(axis, planes)
        phi = _phi(P)
        S = sl.scheme_step(phi, h, rhos, h, rot)
        inner = (np.abs(P) <= 1.2).all(axis=(-1, -2))
        e = np.abs((S - phi) / h - _hamiltonian(P, (0.5, 0.3)[:planes]))[inner]
        stats.append((h, e.max(), e.mean()))
    for h, emax, emean in stats:
        if planes == 1:
            assert emax < 1.3 * h
        else:
            assert emean < 0.4 * h and emax < 1.5 * h
    k = 1 if planes == 1 else 2
    assert stats[1][k] < 0.6 * stats[0][k]


# ---------------------------------------------------------------- exact slices
@pytest.mark.parametrize(("informed", "step_cells"),
                         [("regions", 1), ("regions", 2), ("mixed", 3)])
def test_one_region_the_scheme_alone_converges_to_the_exact_value(informed, step_cells):
    """N = 1 (2-D), the scheme alone (no bounds): mean error below 0.15 h and decreasing with
    h, against ddr_escape.solution._value, at nodes more than 1.5 h inside the circle
    (regions informed: measured 0.08 h to 0.11 h with Δt = h, 0.05 h to 0.09 h with Δt = 2 h:
    the order is 0.8, docs/multi.md; the default scheme, mixed with Δt = 3 h: 0.11 h to
    0.12 h, 0.0120, 0.0064, 0.0030 s). At 41^2 the box reaches 0.1 m beyond the circle, less
    than 2 h: with
    Δt = 2 h the translations' departure points leave the box, and with the edge value there
    instead of the exact target data the mean error was 0.11 s (1.05 h)."""
    mg = MultiGame(1.0, 1.0, [(0.5, 2.0)])
    means = []
    for n in (41, 81, 161):
        nv = numerical_value(mg, n, use_bounds=False, step_cells=step_cells, informed=informed)
        h = nv.spacing
        X, Y = np.meshgrid(nv.axis, nv.axis, indexing="ij")
        m = np.hypot(X, Y) < 2.0 - 1.5 * h
        e = np.abs(nv.values - value(mg.games[0], X, Y))[m]
        assert e.mean() < 0.15 * h
        means.append(e.mean())
    assert means[2] < means[1] < means[0]


@pytest.mark.parametrize(
    ("informed", "step_cells", "err_ratio", "out_ratio"),
    [("regions", 1, 0.8, 0.85), ("regions", 2, 0.85, 0.95), ("mixed", 3, 0.8, 0.9)],
)
def test_two_regions_the_scheme_alone_is_exact_where_the_bounds_agree_within_its_error(
    informed, step_cells, err_ratio, out_ratio
):
    """4-D, the scheme alone (no bounds, only the target): at interior nodes where the bounds
    agree (the value is known exactly there) its mean error is below h and falls with h;
    its mean distance outside the bounds falls too. With Δt = 2 h the step is 0.9 s at
    13^4, and both fall more slowly on these coarse grids (regions informed: measured ratios
    0.77 and 0.91; the default scheme, mixed with Δt = 3 h: 0.68 and 0.81; at 17^4 to 65^4
    see docs/multi.md)."""
    errs, outs = [], []
    for n in (13, 17):
        nv = solved(n, use_bounds=False, step_cells=step_cells, informed=informed)
        h = nv.spacing
        P = states(nv.axis, 2)
        d = np.linalg.norm(P, axis=-1)
        inner = ((np.abs(d - MG.radii) > 1.5 * h).all(-1) & (d <= MG.radii).any(-1)
                 & (np.abs(P) < nv.axis[-1] - 1e-9).all(axis=(-1, -2)))
        exact = inner & (nv.upper - nv.lower <= 1e-12)
        e = np.abs(nv.values - nv.lower)[exact]
        assert e.mean() < h
        errs.append(e.mean())
        outs.append((np.maximum(nv.lower - nv.values, 0)
                     + np.maximum(nv.values - nv.upper, 0))[inner].mean())
    assert errs[1] < err_ratio * errs[0] and outs[1] < out_ratio * outs[0]


# ---------------------------------------------------------------- inside the bounds
def test_the_value_lies_inside_the_bounds_and_is_exact_where_they_agree():
    nv = solved(17)
    rng = np.random.default_rng(7)
    c = rng.uniform(-1.2, 1.2, (400, 2, 2)) * MG.radii[:, None]
    v = nv.value(c)
    lo, up = MG.bounds(c)
    assert v.shape == (400,)
    # the upper bound is not yet rounded outward: where the bounds agree they may cross by ulps
    assert np.all(v >= lo) and np.all(v <= np.maximum(up, lo))
    agree = up - lo <= 1e-12
    assert agree.any() and np.all(v[agree] == lo[agree])
    # any leading shape, like bounds
    assert nv.value(c.reshape(20, 20, 2, 2)).shape == (20, 20)
    # the nodes themselves lie inside the bounds, 0 outside both regions
    assert np.all(nv.values >= nv.lower - 1e-12) and np.all(nv.values <= nv.upper + 1e-12)
    outside = (np.linalg.norm(states(nv.axis, 2), axis=-1) > MG.radii).all(-1)
    assert np.all(nv.values[outside] == 0.0)


def test_the_value_is_between_the_two_information_patterns_scale():
    """The two discrete information patterns (regions answer / robot answers) differ by O(h):
    their mean difference at gap nodes falls from 9^4 to 17^4 (Δt = 2 h; with 3 h the step
    at 9^4 is 2 s, too coarse for the comparison)."""
    diffs = []
    for n in (9, 17):
        a = solved(n, informed="regions", step_cells=2)
        b = solved(n, informed="robot", step_cells=2)
        gap = a.upper - a.lower > 1e-12
        diffs.append(np.abs(a.values - b.values)[gap].mean())
    assert diffs[1] < diffs[0]


def test_both_is_the_mean_of_the_two_discrete_values_and_lies_between_them():
    """informed="both": the mean of the regions-informed and the robot-informed solutions
    (each a monotone fixed point inside the bounds, so the mean is too)."""
    a, b = solved(13, informed="regions"), solved(13, informed="robot")
    both = solved(13, informed="both")
    np.testing.assert_array_equal(both.values, 0.5 * (a.values + b.values))
    assert np.all(both.values >= np.minimum(a.values, b.values))
    assert np.all(both.values <= np.maximum(a.values, b.values))
    assert np.all(both.values >= both.lower - 1e-12) and np.all(both.values <= both.upper + 1e-12)
    assert both.metadata["iterations"] == a.metadata["iterations"] + b.metadata["iterations"]


def test_multigame_numerical_value_and_bad_arguments():
    mg = MultiGame(1.0, 1.0, [(0.5, 2.0), (0.3, 2.5)])
    nv = mg.numerical_value(9)
    assert isinstance(nv, NumericalValue) and nv.values.shape == (9,) * 4
    assert nv.error > 0 and np.isfinite(nv.error)
    assert nv.metadata["informed"] == "mixed" and nv.metadata["step_cells"] == 3
    assert nv.metadata["weight"] == 0.7
    # the stated error is measured for the default scheme only: NaN for the others
    for kw in ({"informed": "regions"}, {"step_cells": 2}, {"weight": 0.5},
               {"use_bounds": False}):
        assert np.isnan(numerical_value(mg, 9, **kw).error), kw
    assert numerical_value(mg, 9, start="lower").error == nv.error
    assert np.isnan(nv.value([[np.nan, 0.0], [0.0, 0.0]]))
    for kw, name in [({"grid_points": 8}, "grid_points"), ({"grid_points": 5}, "grid_points"),
                     ({"grid_points": 9.0}, "grid_points"), ({"margin": -1}, "margin"),
                     ({"start": "middle"}, "start"), ({"informed": "nobody"}, "informed"),
                     ({"tolerance": 0.0}, "tolerance"), ({"max_iterations": 0}, "max_iterations"),
                     ({"step_cells": 0}, "step_cells"), ({"step_cells": 0.5}, "step_cells"),
                     ({"step_cells": float("nan")}, "step_cells"),
                     ({"step_cells": 9}, "step_cells"), ({"step_cells": True}, "step_cells")]:
        with pytest.raises(ValueError, match=name):
            numerical_value(mg, **{"grid_points": 9, **kw})
    with pytest.raises(ValueError, match="1 or 2 regions"):
        numerical_value(MultiGame(1.0, 1.0, [(0.5, 2.0)] * 3), 9)
    with pytest.raises(ValueError, match="centres"):
        nv.value(np.zeros((3, 2)))


def test_save_load_round_trip_and_gradient(tmp_path):
    from ddr_escape.multi._numerical import load_numerical

    nv = solved(13)
    path = tmp_path / "nv.npz"
    nv.save(path)
    back = load_numerical(MG, path)
    np.testing.assert_array_equal(back.values, nv.values)
    assert back.error == nv.error and back.metadata == nv.metadata
    with pytest.raises(ValueError, match="another game"):
        load_numerical(MultiGame(1.0, 1.0, [(0.5, 2.0)] * 2), path)
    # on an affine field the interpolant is exact, and so is its gradient
    axis = nv.axis
    coef = np.array([[0.3, -0.2], [0.5, 0.1]])
    field = np.einsum("...ij,ij->...", states(axis, 2), coef) + 1.0
    affine = NumericalValue(MG, axis, field, nv.lower, nv.upper, nv.error)
    c = np.random.default_rng(2).uniform(-2.0, 2.0, (5, 2, 2))
    np.testing.assert_allclose(affine.interpolate(c), np.einsum("...ij,ij->...", c, coef) + 1.0,
                               atol=1e-12)
    np.testing.assert_allclose(affine.gradient(c), np.broadcast_to(coef, c.shape), atol=1e-9)


def test_the_grid_bounds_mirror_is_the_direct_computation():
    """grid_bounds computes half the grid and mirrors x -> -x; the mirrored half equals the
    bounds computed directly at those nodes."""
    axis = np.linspace(-2.625, 2.625, 9)
    lower, upper = grid_bounds(MG, axis)
    lo, up = MG.bounds(states(axis, 2))
    np.testing.assert_allclose(lower, lo, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(upper, up, rtol=1e-12, atol=1e-12)


def test_blend_is_the_weighted_combination_inside_the_bounds_and_monotone_in_the_data():
    """informed="blend": T_robot + w (T_regions - T_robot), w = ``weight``. Each solution is a
    monotone scheme's fixed point inside the bounds and increasing in the data, so a
    combination with weights in [0, 1] is inside the bounds and increasing in the data too
    (what is proved; docs/multi.md). It is exact at the Dirichlet nodes."""
    n = 13
    a, b = solved(n, informed="regions"), solved(n, informed="robot")
    for w in (0.0, 0.7, 1.0):
        nv = solved(n, informed="blend", weight=w)
        np.testing.assert_array_equal(nv.values, b.values + w * (a.values - b.values))
        assert nv.metadata["weight"] == w
    nv = solved(n, informed="blend", weight=0.7)
    assert np.all(nv.values >= nv.lower - 1e-12) and np.all(nv.values <= nv.upper + 1e-12)
    agree = (nv.upper - nv.lower <= 1e-12 * np.maximum(1.0, nv.upper)) & (nv.upper > 0)
    np.testing.assert_array_equal(nv.values[agree], nv.lower[agree])
    # larger data, larger blend (and smaller data, smaller)
    rng = np.random.default_rng(5)
    bump = rng.uniform(0, 0.5, nv.lower.shape) * (nv.upper > 0)
    up = numerical_value(MG, n, bounds=(nv.lower + bump, nv.upper + bump), informed="blend")
    assert np.all(up.values >= nv.values - 1e-9) and np.any(up.values > nv.values + 1e-3)
    for kw in ({"informed": "blend", "weight": 1.5}, {"informed": "blend", "weight": -0.1},
               {"informed": "regions", "weight": 0.7}, {"informed": "blend", "weight": "a"}):
        with pytest.raises(ValueError, match="weight"):
            numerical_value(MG, 9, **kw)


def test_mixed_is_one_monotone_solve_between_the_two_steps():
    """informed="mixed": the fixed point of w S_regions + (1 - w) S_robot (a combination of
    monotone steps with non-negative weights: monotone). w = 0 is the robot-informed solve,
    w = 1 the regions-informed one; the solution lies in the bounds and grows with the data."""
    n = 13
    a, b = solved(n, informed="regions"), solved(n, informed="robot")
    np.testing.assert_array_equal(solved(n, informed="mixed", weight=0.0).values, b.values)
    np.testing.assert_allclose(solved(n, informed="mixed", weight=1.0).values, a.values,
                               atol=1e-8)
    nv = solved(n, informed="mixed", weight=0.7)
    assert nv.metadata["converged"] and nv.metadata["weight"] == 0.7
    assert np.all(nv.values >= nv.lower - 1e-12) and np.all(nv.values <= nv.upper + 1e-12)
    blend = solved(n, informed="blend", weight=0.7)
    assert not np.allclose(nv.values, blend.values, atol=1e-6)  # another scheme, not the blend
    rng = np.random.default_rng(6)
    bump = rng.uniform(0, 0.5, nv.lower.shape) * (nv.upper > 0)
    up = numerical_value(MG, n, bounds=(nv.lower + bump, nv.upper + bump), informed="mixed",
                         weight=0.7)
    assert np.all(up.values >= nv.values - 1e-9) and np.any(up.values > nv.values + 1e-3)
