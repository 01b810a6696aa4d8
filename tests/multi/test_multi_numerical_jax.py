"""The jax backend of the numerical value (ddr_escape.multi._semi_lagrangian_jax) on the CPU.

The claim (docs/multi.md, "The numerical value", GPU): ``numerical_value(..., backend="jax")``
iterates the same monotone step as the numpy solve, so on the same grid it gives the same
nodes (to 1e-10 s, rounding only) after the same number of iterations; the default mixed
scheme with its edge data and the projection into the bounds included. Only the CPU path
runs here. Every solve is of 9^4 to 11^4 nodes or a 2-D grid (seconds).
"""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from ddr_escape.multi import MultiGame
from ddr_escape.multi import _semi_lagrangian as sl
from ddr_escape.multi._numerical import grid_bounds, numerical_value

jax = pytest.importorskip("jax")

MG = MultiGame(1.0, 1.0, [(0.5, 2.0), (0.3, 2.5)])
ONE = MultiGame(1.0, 1.0, [(0.5, 2.0)])
_BOUNDS: dict[int, tuple] = {}


def both(game: MultiGame, n: int, **kw):
    """The numpy and the jax solve of the same grid and scheme."""
    if game is MG and n not in _BOUNDS:
        _BOUNDS[n] = grid_bounds(MG, np.linspace(-2.625, 2.625, n))
    if game is MG:
        kw["bounds"] = _BOUNDS[n]
    return numerical_value(game, n, **kw), numerical_value(game, n, backend="jax", **kw)


def assert_same(a, b, tol: float = 1e-10) -> None:
    assert a.values.shape == b.values.shape
    assert np.max(np.abs(a.values - b.values)) <= tol
    assert abs(a.metadata["iterations"] - b.metadata["iterations"]) <= 1
    assert a.metadata["converged"] and b.metadata["converged"]
    assert b.metadata["backend"] == "jax" and a.metadata["backend"] == "numpy"


@pytest.mark.parametrize("n", [9, 11])
def test_default_mixed_scheme_equals_numpy(n):
    """N = 2, the default scheme (mixed, Δt = 3 h, edges, Dirichlet data, projection)."""
    a, b = both(MG, n)
    assert_same(a, b)
    # the solve does something: it moves the nodes off the start (the upper bound)
    free = a.upper - a.lower > 1e-9
    assert free.any() and np.max(np.abs(a.values - a.upper)[free]) > 1e-3
    assert a.error == b.error


@pytest.mark.parametrize(
    "kw",
    [
        {"informed": "regions"},
        {"informed": "robot", "step_cells": 2.5},  # fractional shift: the interpolation in y
        {"informed": "split", "start": "lower"},
        {"informed": "blend", "weight": 0.4},  # two solves
    ],
)
def test_other_patterns_equal_numpy(kw):
    assert_same(*both(MG, 9, **kw))


def test_without_bounds_equals_numpy():
    """The scheme alone: only the target data is fixed (the projection as a clip at ±inf)."""
    a, b = both(MG, 9, use_bounds=False, informed="mixed")
    assert a.metadata["iterations"] > 5
    assert_same(a, b)


@pytest.mark.parametrize("kw", [{}, {"use_bounds": False, "informed": "regions"}])
def test_one_region_equals_numpy(kw):
    a, b = both(ONE, 41, **kw)
    assert_same(a, b)


def test_rotation_weights_are_the_matrix():
    """rotation_matrix is built of rotation_weights: the gather gives the same products."""
    axis = np.linspace(-2.0, 2.0, 13)
    index, weights = sl.rotation_weights(axis, 0.3)
    R = sl.rotation_matrix(axis, 0.3)
    v = np.random.default_rng(0).random(axis.size**2)
    assert np.allclose(R @ v, np.sum(weights * v[index], axis=1), atol=1e-14)
    assert np.all(weights >= 0) and np.allclose(weights.sum(axis=1), 1.0)
    assert np.all(np.diff(index, axis=1) > 0)


def test_bad_backend_raises():
    with pytest.raises(ValueError, match="backend"):
        numerical_value(MG, 9, backend="cuda")
    with pytest.raises(ValueError, match="backend"):
        numerical_value(MG, 9, backend=None)


def test_missing_jax_says_install_the_hji_extra(monkeypatch):
    import builtins

    real = builtins.__import__

    def no_jax(name, *args, **kwargs):
        if name == "jax" or name.startswith("jax."):
            raise ImportError("no jax")
        return real(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_jax)
    with pytest.raises(ImportError, match="hji extra"):
        numerical_value(ONE, 9, backend="jax")


def test_the_module_does_not_import_jax():
    """jax is imported only when a jax solve runs (the core must not need the extra)."""
    code = ("import sys, ddr_escape.multi._numerical, ddr_escape.multi._semi_lagrangian_jax; "
            "assert 'jax' not in sys.modules, 'jax imported'")
    subprocess.run([sys.executable, "-c", code], check=True)


def test_the_game_method_takes_the_backend():
    """MultiGame.numerical_value(grid_points, backend=...) is the function's solve (N = 1)."""
    a = ONE.numerical_value(41)
    b = ONE.numerical_value(41, backend="jax")
    assert_same(a, b)
    with pytest.raises(ValueError, match="backend"):
        ONE.numerical_value(41, backend="torch")
