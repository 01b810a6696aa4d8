"""The numerical N = 2 solution (ddr_escape.multi._hji) on a coarse 4-D grid.

One solve (11^4 nodes, about 10-20 s on 2 cores) is shared by the slow tests. The grid
is coarse: the tolerances are tied to its spacing h (docs/multi.md, "The numerical N = 2
solution"). The checks of the arguments run without JAX.
"""

from __future__ import annotations

import numpy as np
import pytest

from ddr_escape.model._parameters import GameParameters
from ddr_escape.multi import MultiGame
from ddr_escape.solution._value import value

MG = MultiGame(1.0, 1.0, [(0.5, 2.0), (0.5, 2.0)])
N = 11
_CACHE: dict[str, dict] = {}
_PROGRESS: list[tuple[float, float, int, int]] = []


def solution():
    pytest.importorskip("jax")
    pytest.importorskip("hj_reachability")
    from ddr_escape.multi._hji import hji_two_regions

    if "sol" not in _CACHE:
        _CACHE["sol"] = hji_two_regions(MG, N, progress=lambda *a: _PROGRESS.append(a))
    return _CACHE["sol"]


def grid_states(axis):
    X1, Y1, X2, Y2 = np.meshgrid(axis, axis, axis, axis, indexing="ij")
    return np.stack([np.stack([X1, Y1], -1), np.stack([X2, Y2], -1)], axis=-2)


def interior(c, h):
    """Nodes more than 1.5 cells from both circles and off the faces of the box."""
    d = np.linalg.norm(c, axis=-1)
    near = (np.abs(d - MG.radii) < 1.5 * h).any(axis=-1)
    face = (np.abs(c) >= np.abs(c).max() - 1e-9).any(axis=(-1, -2))
    return ~near & ~face


@pytest.mark.slow
def test_the_solve_reports_its_progress_to_the_last_node():
    sol = solution()
    assert _PROGRESS, "no progress reported"
    times = [p[0] for p in _PROGRESS]
    assert times == sorted(times) and 0 < times[0]
    c = grid_states(sol["axis"])
    inside = int((np.linalg.norm(c, axis=-1) < MG.radii).any(axis=-1).sum())
    assert {p[1] for p in _PROGRESS} == {sol["metadata"]["horizon"]}
    assert {p[3] for p in _PROGRESS} == {inside}
    unreached = [p[2] for p in _PROGRESS]
    assert unreached == sorted(unreached, reverse=True) and unreached[-1] == 0


@pytest.mark.slow
def test_layout_zero_outside_both_and_every_node_reached():
    sol = solution()
    v, axis = sol["values"], sol["axis"]
    assert v.shape == (N,) * 4 and sol["gradient"].shape == (4,) + (N,) * 4
    assert not np.isnan(v).any()
    c = grid_states(axis)
    outside = (np.linalg.norm(c, axis=-1) >= MG.radii).all(axis=-1)
    assert np.all(v[outside] == 0.0) and np.all(v[~outside] > 0.0)
    assert sol["metadata"]["grid_points"] == N


@pytest.mark.slow
def test_symmetric_under_swapping_the_regions_and_under_y_to_minus_y():
    v = solution()["values"]
    h = solution()["metadata"]["spacing"]
    # identical regions: V(p1, p2) = V(p2, p1); the scheme keeps it exactly
    np.testing.assert_allclose(v, v.transpose(2, 3, 0, 1), atol=1e-12)
    # y -> -y for both centres (the robot drives the other way), and x -> -x (it turns the
    # other way): the WENO5 scheme on a grid symmetric about 0 keeps both to rounding
    assert np.max(np.abs(v - v[:, ::-1, :, ::-1])) <= 1e-9 * (1 + 0 * h)
    assert np.max(np.abs(v - v[::-1, :, ::-1, :])) <= 1e-9


@pytest.mark.slow
def test_coincident_slice_is_the_single_region_value_within_the_grid_tolerance():
    sol = solution()
    v, axis, h = sol["values"], sol["axis"], sol["metadata"]["spacing"]
    i = np.arange(N)
    diag = v[i[:, None], i[None, :], i[:, None], i[None, :]]  # p1 = p2
    X, Y = np.meshgrid(axis, axis, indexing="ij")
    exact = value(GameParameters(1.0, 0.5, 1.0, 2.0), X, Y)
    away = np.abs(np.hypot(X, Y) - 2.0) > 1.5 * h
    err = np.abs(diag - exact)[away]
    assert err.max() <= 2.0 * h  # s, with h in m and V_r = 1 m/s
    assert err.mean() <= 0.5 * h


@pytest.mark.slow
def test_between_the_bounds_within_the_grid_tolerance():
    sol = solution()
    v, axis, h = sol["values"], sol["axis"], sol["metadata"]["spacing"]
    c = grid_states(axis)
    lo, up = MG.bounds(c)
    m = interior(c, h)
    assert np.all(v[m] >= lo[m] - 2.0 * h)
    assert np.all(v[m] <= up[m] + 2.0 * h)
    # and on average much closer than the tolerance
    violation = np.maximum(lo[m] - v[m], 0) + np.maximum(v[m] - up[m], 0)
    print(f"h={h:.3f} max violation {violation.max():.3f} mean {violation.mean():.3f}")
    assert np.mean(violation) <= 0.4 * h  # measured 0.33 h at 11^4


@pytest.mark.slow
def test_saved_solution_round_trips_with_its_metadata(tmp_path):
    from ddr_escape.multi._hji import load_solution, save_solution

    sol = solution()
    path = tmp_path / "two.npz"
    save_solution(path, sol)
    back = load_solution(path)
    np.testing.assert_array_equal(back["values"], sol["values"])
    np.testing.assert_array_equal(back["axis"], sol["axis"])
    assert back["metadata"]["game"] == MG.as_dict()
    assert [p.name for p in tmp_path.iterdir()] == ["two.npz"]


@pytest.mark.parametrize(
    ("game", "kwargs", "match"),
    [
        (MultiGame(1.0, 1.0, [(0.5, 2.0)]), {}, "exactly 2 regions"),
        (MG, {"grid_points": 10}, "odd"),
        (MG, {"grid_points": 5}, ">= 7"),
        (MG, {"accuracy": "best"}, "accuracy"),
        (MG, {"margin": -1.0}, "margin"),
        (MG, {"cfl_number": 2.0}, "cfl_number"),
    ],
)
def test_bad_arguments(game, kwargs, match):
    from ddr_escape.multi._hji import hji_two_regions

    with pytest.raises(ValueError, match=match):
        hji_two_regions(game, **kwargs)


@pytest.mark.slow
def test_hji_strategies_play_and_keep_the_guarantees():
    """HJI-gradient regions and the HJI-greedy evader, with the certified bounds' statements."""
    from ddr_escape.multi._hji import HJIValue
    from ddr_escape.multi._simulator import play
    from ddr_escape.multi._strategies import HJIGradientPursuers, HJIGreedyEvader

    hji = HJIValue(solution())
    c = np.array([[0.3, 0.6], [-0.4, -0.2]])
    assert abs(float(hji.value(c)) - float(MG.bounds(c)[0])) <= 2.0 * solution()["metadata"][
        "spacing"
    ]
    upper = float(MG.upper_bound(c))
    lower = float(MG.lower_bound(c))
    # the replanned plan escapes by the upper bound, also against the HJI regions
    r = play(MG, c, evader="plan", pursuers=HJIGradientPursuers(MG, hji), control_period=0.05)
    assert r.escaped and r.escape_time <= upper + 1e-9
    # independent optimal regions hold the HJI-greedy evader until the lower bound
    r = play(MG, c, evader=HJIGreedyEvader(MG, hji), pursuers="independent",
             control_period=0.01, max_time=lower + 10)
    assert (r.escape_time if r.escaped else np.inf) >= lower - 0.02
