"""Cross-check of the exact value function against the HJI grid solver (ddr_escape.hji).

The solver tests are slow (about half a minute in all) and need the optional
packages of ``pip install 'ddr-escape[hji]'``; without them they are skipped.  The
checks of the argument validation run without JAX.
"""

from __future__ import annotations

import sys

import numpy as np
import pytest

from ddr_escape import Game
from ddr_escape.verify._hji import hji_time_to_escape, time_to_escape_upper_bound

# The paper's Section VII parameters.
PARAMS = {"evader_speed": 1.0, "pursuer_speed": 0.6, "half_axle": 1.0, "detection_radius": 2.0}
VR, VD, B, RD = PARAMS.values()


def primary_value(x, y):
    """Time to escape by driving straight away (the primary solution), in s.

    Positive root of (Vr^2 - Vd^2) tau^2 + 2 (|y| Vr - r_d Vd) tau + x^2 + y^2 - r_d^2 = 0;
    it is the exact value near the y axis and an upper bound everywhere.
    """
    ay = np.abs(y)
    a = VR**2 - VD**2
    bb = 2.0 * (ay * VR - RD * VD)
    c = x**2 + y**2 - RD**2
    return (-bb + np.sqrt(bb**2 - 4.0 * a * c)) / (2.0 * a)


_CACHE: dict[tuple[int, bool], tuple[np.ndarray, np.ndarray, np.ndarray]] = {}


def solve(n: int, symmetric: bool = False):
    """HJI solution on an n x n grid, computed once per session."""
    pytest.importorskip("jax")
    pytest.importorskip("hj_reachability")
    key = (n, symmetric)
    if key not in _CACHE:
        _CACHE[key] = hji_time_to_escape(grid_points=n, symmetric=symmetric, **PARAMS)
    return _CACHE[key]


def exact_value():
    """``Game(...).value`` of the exact core."""
    return Game(**PARAMS).value


def inside_disk(xs, ys):
    x, y = np.meshgrid(xs, ys, indexing="ij")
    return x, y, x**2 + y**2 < RD**2


# ---------------------------------------------------------------- solver (slow)


@pytest.mark.slow
def test_grid_layout_zero_outside_and_symmetries():
    xs, ys, v = solve(101)
    assert v.dtype == xs.dtype == ys.dtype == np.float64
    assert xs.shape == ys.shape == (101,)
    assert v.shape == (101, 101)
    np.testing.assert_allclose(xs, np.linspace(-2.1, 2.1, 101), atol=1e-12)
    x, y, inside = inside_disk(xs, ys)
    assert not np.isnan(v).any()
    assert np.all(v[~inside] == 0.0)
    assert np.all(v[inside] > 0.0)
    assert v.max() <= time_to_escape_upper_bound(**PARAMS)
    # V(x, y) = V(-x, y) = V(x, -y): the scheme preserves both mirror symmetries.
    np.testing.assert_allclose(v, v[::-1, :], atol=1e-9)
    np.testing.assert_allclose(v, v[:, ::-1], atol=1e-9)


@pytest.mark.slow
def test_jax_global_precision_untouched():
    jax = pytest.importorskip("jax")
    pytest.importorskip("hj_reachability")
    before = jax.config.read("jax_enable_x64")
    dtype_before = jax.numpy.zeros(1).dtype
    _, _, v = hji_time_to_escape(grid_points=21, **PARAMS)
    assert jax.config.read("jax_enable_x64") == before
    assert jax.numpy.zeros(1).dtype == dtype_before
    assert v.dtype == np.float64


@pytest.mark.slow
def test_matches_primary_solution_near_y_axis():
    # Away from the x axis (a dispersal surface) and near the y axis the evader just
    # drives straight, and the value is the primary solution's closed form.
    xs, ys, v = solve(101)
    x, y, inside = inside_disk(xs, ys)
    strip = inside & (np.abs(x) < 0.3) & (np.abs(y) > 0.3)
    err = np.abs(v[strip] - primary_value(x[strip], y[strip]))
    assert err.max() < 1e-5
    # The primary solution is an upper bound everywhere (the evader may just drive);
    # the scheme's own error is ~1e-5 at this resolution (largest near the boundary
    # of the usable part).
    assert np.all(v[inside] <= primary_value(x[inside], y[inside]) + 1e-4)


@pytest.mark.slow
def test_value_at_origin_symmetric_mode():
    # V(0, 0) = r_d / (Vr - Vd) = 5 s.  The full-square scheme smears the value's
    # ridge on the x axis (first-order error, about 1.2 grid spacings at the
    # origin); solving the upper half with an outflow boundary removes it.
    xs, ys, v_full = solve(101)
    _, _, v_sym = solve(101, symmetric=True)
    c = 50
    assert abs(xs[c]) < 1e-12 and abs(ys[c]) < 1e-12
    exact = RD / (VR - VD)
    assert abs(v_sym[c, c] - exact) < 1e-6
    assert 0.0 < exact - v_full[c, c] < 2.0 * (xs[1] - xs[0])


@pytest.mark.slow
def test_converges_to_exact_value():
    value = exact_value()
    errors = {}
    for n in (101, 201):
        xs, ys, v = solve(n)
        x, y, inside = inside_disk(xs, ys)
        errors[n] = np.abs(v[inside] - value(x[inside], y[inside])).mean()
    assert errors[201] < errors[101]
    assert errors[201] < 1e-3
    # The error left is mostly the x axis's ridge smeared by the full-square
    # scheme; the symmetric mode removes it.  Within a few cells of the circle the
    # exact value jumps on the non-usable part; away from there the symmetric
    # solution is within 4e-3 s everywhere at 101 x 101.
    xs, ys, v = solve(101, symmetric=True)
    x, y, inside = inside_disk(xs, ys)
    err = np.abs(v[inside] - value(x[inside], y[inside]))
    assert err.mean() < errors[101] / 3
    core = np.hypot(x[inside], y[inside]) < RD - 2.5 * (xs[1] - xs[0])
    assert err[core].max() < 4e-3


# ---------------------------------------------------------------- validation (fast)


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"grid_points": 10}, "grid_points"),
        ({"grid_points": 101.0}, "grid_points"),
        ({"margin": -0.1}, "margin"),
        ({"accuracy": "extreme"}, "accuracy"),
        ({"cfl_number": 0.0}, "cfl_number"),
        ({"time_step": -1.0}, "time_step"),
        ({"max_time": 0.0}, "max_time"),
        ({"symmetric": "yes"}, "symmetric"),
        ({"symmetric": True, "grid_points": 100}, "grid_points"),
    ],
)
def test_invalid_solver_arguments(kwargs, name):
    with pytest.raises(ValueError, match=name):
        hji_time_to_escape(**PARAMS, **kwargs)


@pytest.mark.parametrize(
    ("override", "name"),
    [
        ({"evader_speed": 0.0}, "evader_speed"),
        ({"pursuer_speed": -0.1}, "pursuer_speed"),
        ({"pursuer_speed": 1.0}, "pursuer_speed"),
        ({"half_axle": 0.0}, "half_axle"),
        ({"detection_radius": float("nan")}, "detection_radius"),
        ({"detection_radius": "2"}, "detection_radius"),
    ],
)
def test_invalid_game_parameters(override, name):
    with pytest.raises(ValueError, match=name):
        hji_time_to_escape(**{**PARAMS, **override})


def test_parameters_from_object_or_keywords():
    class G:
        evader_speed, pursuer_speed, half_axle, detection_radius = VR, VD, B, RD

    bound = np.pi * B / (2 * VR) + RD / (VR - VD)
    assert time_to_escape_upper_bound(G()) == pytest.approx(bound)
    assert time_to_escape_upper_bound(**PARAMS) == pytest.approx(bound)
    with pytest.raises(ValueError, match="not both"):
        hji_time_to_escape(G(), evader_speed=1.0)
    with pytest.raises(ValueError, match="half_axle"):
        hji_time_to_escape(evader_speed=1.0, pursuer_speed=0.5, detection_radius=2.0)
    with pytest.raises(ValueError, match="attributes"):
        hji_time_to_escape(object())


def test_missing_optional_dependency_message(monkeypatch):
    monkeypatch.setitem(sys.modules, "hj_reachability", None)
    with pytest.raises(ImportError, match=r"pip install 'ddr-escape\[hji\]'"):
        hji_time_to_escape(grid_points=11, **PARAMS)
