"""The numerical value of the several-regions game (N = 1 or 2), inside the certified bounds.

:func:`numerical_value` solves the minimum escape time on a uniform grid of the
reduced state (the centres in the robot's frame of eq. 2) with the monotone
semi-Lagrangian scheme of :mod:`._semi_lagrangian`, using what is known exactly:

* **Dirichlet data** where the certified bounds agree (lower = upper, about half
  of the states: there the value is one region's single-region value, exact);
* **projection** of every other node into [lower, upper] after each step (the
  value lies there, proved in docs/multi.md; the projection is monotone);
* outside every region (the target), the signed extension
  T = -min_i (|p_i| - r_i) / (V_r - V_i), the time since the last exit at the
  fastest relative speed, which removes the O(Δt) bias of the last step; it is
  also used at the translations' departure points beyond the box (when they are
  outside every region), instead of the edge value (:mod:`._grid_data`).

The time step is Δt = k h / V_r (``step_cells`` k, default 3) and the default step is
the monotone combination 0.7 S_regions + 0.3 S_robot of the two information patterns
(``informed="mixed"``): docs/multi.md, "Convergence", measures k = 1 to 4 and the
patterns, and why this one (order 1.03, within the accuracy target). Only the nodes with
a positive gap are updated. The result
(:class:`NumericalValue`) interpolates the grid multilinearly and clips the
result into the bounds computed exactly at the query (so it is exact where the
bounds agree and never outside them). Its ``error`` is the stated error of the
default grid, measured by the convergence study of docs/multi.md
(``benchmarks/bench_multi_value.py``). numpy and scipy on the CPU; ``backend="jax"``
iterates the same step in jax (:mod:`._semi_lagrangian_jax`, on a GPU if jax sees one).

The module is a little over 400 lines because each of the scheme's measured constants
(the default grid, step, pattern and weight, the stated error and its orders) keeps its
measurement beside it (about 50 lines), next to the solve that uses them.
"""

from __future__ import annotations

import json
import math
import time
from dataclasses import dataclass, field
from numbers import Integral, Real
from typing import Any

import numpy as np

from ..model._atomic import atomic_path
from ..model._validation import check_grid, check_real_scalar
from . import _semi_lagrangian_jax
from ._grid_data import edge_data, exit_extension, grid_bounds
from ._semi_lagrangian import iterate, rotation_matrix, rotation_weights, scheme_step

__all__ = [
    "DEFAULT_GRID_POINTS",
    "DEFAULT_INFORMED",
    "DEFAULT_STEP_CELLS",
    "DEFAULT_WEIGHT",
    "ERROR_ORDER",
    "SELF_CONVERGENCE_ORDER",
    "STATED_ERROR",
    "NumericalValue",
    "grid_bounds",
    "load_numerical",
    "numerical_value",
]

DEFAULT_GRID_POINTS = 65
"""Nodes per axis of the default 4-D grid (docs/multi.md, "The numerical value"), for the game
(0.5, 2), (0.3, 2.5): 59 CPU s for the bounds and 76 CPU s for the default solve, peak 2.4 GB
(one fresh process at a load of 9; docs/multi.md, "Convergence")."""

STATED_ERROR = 0.045
"""The stated error of the default grid and scheme, s: 95 % of the interior nodes where the
bounds differ lie within it of the Richardson reference (the extrapolation 2 T_65 - T_33 of
the robot-informed solves, which converge at order 1 from one side; 95.0 % and 95.7 % with
the references of Δt = 2 h and h; mean errors 0.011 s and 0.013 s; docs/multi.md,
"Convergence"). Measured on the game (0.5, 2), (0.3, 2.5): for two identical regions (0.5, 2)
the 95th percentile is 0.057 s. An estimate, not a certificate: the certified pointwise bound
is the gap."""

ERROR_ORDER = 0.89
"""The order of the stated error: the 95th percentile at 33^4 (0.083 s) against 65^4
(0.045 s), default scheme, reference of Δt = 2 h; it scales the stated error to other grids,
error = STATED_ERROR (h / h_default)^order."""

SELF_CONVERGENCE_ORDER = 1.03
"""The measured order of the default scheme's mean self-convergence |T_h - T_2h| at the fixed
interior gap nodes of 17^4, from 17^4, 33^4 and 65^4 (docs/multi.md; 1.07 away from the
value's jumps, 0.88 near them). Not used to scale."""

DEFAULT_STEP_CELLS = 3
"""Δt = 3 h / V_r: the time step of the default scheme (docs/multi.md, "Convergence": the
information pattern's error grows with Δt and the interpolation's error of the turns falls
with it; of k = 1 to 4, k = 3 is where the default pattern converges at order >= 1 within
the accuracy target)."""

DEFAULT_INFORMED = "mixed"
"""The information pattern of the default scheme: one monotone solve of
w S_regions + (1 - w) S_robot, w = :data:`DEFAULT_WEIGHT`."""

DEFAULT_WEIGHT = 0.7
"""The weight w of the regions-informed step in ``informed="mixed"`` (and of the
regions-informed solution in ``informed="blend"``). Measured for the mixed step at Δt = 3 h:
w = 0.6, 0.7, 0.8 give orders 1.06, 1.03, 1.01 and 95th percentiles 0.050, 0.045, 0.041 s;
both targets hold on that window and 0.7 is its middle (docs/multi.md, "Order 1: the mixed
step")."""

MAX_STEP_CELLS = 8
"""The largest time step accepted, in nodes (a rule on the input; docs/multi.md measures 1 to 4)."""

INFORMED = ("regions", "robot", "split", "both", "blend", "mixed")
"""The information patterns of a step (:func:`._semi_lagrangian.scheme_step`); "both" and
"blend" combine two solves (the regions- and the robot-informed one), "mixed" the two steps
within one solve."""

_AGREE = 1e-12  # relative: bounds this close agree (the value is known exactly there)


@dataclass(frozen=True)
class NumericalValue:
    """A grid solution of the several-regions game and its interpolation.

    Attributes
    ----------
    game : MultiGame
    axis : ndarray (n,)
        Node coordinates of every axis, m.
    values : ndarray (n,)*(2N)
        The solution at the nodes, s (``values[i1, j1, i2, j2]`` at
        (x1, y1, x2, y2) = axis[i1], axis[j1], axis[i2], axis[j2]); 0 outside
        every region.
    lower, upper : ndarray (n,)*(2N)
        The certified bounds at the nodes, s.
    error : float
        The stated error, s (docs/multi.md): :data:`STATED_ERROR` for the default
        grid and scheme, scaled by (h / h_default)^:data:`ERROR_ORDER` for other
        grids; an estimate of the 95th percentile of the error where the bounds differ.
        NaN for N = 1 and for a scheme other than the default (another ``informed``,
        ``step_cells`` or ``weight``, or without the bounds): not measured there.
    metadata : dict
        Grid, time step, iterations, last change, solve time (CPU and wall).
    """

    game: Any
    axis: np.ndarray
    values: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    error: float
    metadata: dict = field(default_factory=dict)

    @property
    def spacing(self) -> float:
        """h, the grid spacing, m."""
        return float(self.axis[1] - self.axis[0])

    def interpolate(self, centres: Any) -> np.ndarray:
        """Multilinear interpolation of the nodes at reduced centres (..., N, 2), s.

        Centres outside the box are moved onto it; no projection into the bounds.
        """
        arr = self.game.check_centres(centres)
        shape = arr.shape[:-2]
        n = self.axis.size
        pts = arr.reshape(-1, 2 * self.game.n_regions)
        f = (np.clip(pts, self.axis[0], self.axis[-1]) - self.axis[0]) / self.spacing
        base = np.clip(np.floor(f).astype(np.int64), 0, n - 2)
        frac = np.clip(f - base, 0.0, 1.0)
        dims = pts.shape[1]
        out = np.zeros(pts.shape[0])
        for corner in range(1 << dims):
            w = np.ones(pts.shape[0])
            idx = []
            for d in range(dims):
                up = (corner >> d) & 1
                w *= frac[:, d] if up else 1.0 - frac[:, d]
                idx.append(base[:, d] + up)
            out += w * self.values[tuple(idx)]
        return out.reshape(shape)

    def gradient(self, centres: Any) -> np.ndarray:
        """∇ of the grid interpolant at reduced centres (..., N, 2) -> (..., N, 2), s/m.

        Central differences of :meth:`interpolate` over ±h/2 along each axis (for the
        feedback strategies of :mod:`ddr_escape.multi._strategies`, which take any object with
        ``gradient``).
        """
        arr = self.game.check_centres(centres)
        d = 0.5 * self.spacing
        out = np.empty(arr.shape)
        for i in range(arr.shape[-2]):
            for k in range(2):
                step = np.zeros(arr.shape[-2:])
                step[i, k] = d
                out[..., i, k] = (self.interpolate(arr + step) - self.interpolate(arr - step)) / (
                    2 * d
                )
        return out

    def save(self, path: Any) -> None:
        """Write the nodes, bounds, error and metadata as .npz (atomically)."""
        with atomic_path(path) as tmp, open(tmp, "wb") as fh:
            np.savez_compressed(
                fh, axis=self.axis, values=self.values, lower=self.lower, upper=self.upper,
                error=np.array(self.error), metadata=np.array(json.dumps(self.metadata)),
            )

    def value(self, centres: Any) -> np.ndarray:
        """The numerical value at reduced centres of shape (..., N, 2), s, shape (...).

        The interpolated grid solution clipped into the certified bounds computed
        exactly at ``centres``: exact where the bounds agree, never outside them.
        NaN for non-finite input.
        """
        arr = self.game.check_centres(centres)
        lower, upper = self.game.bounds(arr)
        with np.errstate(invalid="ignore"):
            interp = self.interpolate(np.nan_to_num(arr))
            # where the bounds agree (to rounding: they may cross by a few ulp) the value
            # is the lower bound, one region's exact single-region value
            agree = upper - lower <= _AGREE * np.maximum(1.0, upper)
            out = np.where(agree, lower, np.minimum(np.maximum(interp, lower), upper))
        return np.where(np.isfinite(lower) & np.isfinite(upper), out, np.nan)


def load_numerical(game: Any, path: Any) -> NumericalValue:
    """Read a :meth:`NumericalValue.save` file; ``ValueError`` if it is of another game."""
    with np.load(path, allow_pickle=False) as data:
        meta = json.loads(str(data["metadata"]))
        if meta.get("game") != game.as_dict():
            raise ValueError(f"path: {path} holds a solution of another game ({meta.get('game')})")
        return NumericalValue(
            game=game, axis=data["axis"], values=data["values"], lower=data["lower"],
            upper=data["upper"], error=float(data["error"]), metadata=meta,
        )


def numerical_value(
    game: Any,
    grid_points: int | None = None,
    *,
    margin: float = 0.05,
    use_bounds: bool = True,
    start: str = "upper",
    informed: str = DEFAULT_INFORMED,
    tolerance: float = 1e-9,
    max_iterations: int = 5000,
    bounds: tuple[np.ndarray, np.ndarray] | None = None,
    step_cells: float = DEFAULT_STEP_CELLS,
    weight: float | None = None,
    backend: str = "numpy",
) -> NumericalValue:
    """Solve the game's minimum escape time on a grid (N = 1: 2-D, N = 2: 4-D).

    Parameters
    ----------
    game : MultiGame
        One or two regions.
    grid_points : int, optional
        Nodes per axis, odd, >= 7; default :data:`DEFAULT_GRID_POINTS` for N = 2
        and 201 for N = 1.
    margin : float
        Relative padding of the box [-L, L] beyond the largest radius, L = (1 + margin) max r_i.
    use_bounds : bool
        True (default): Dirichlet data where the bounds agree and projection into
        them elsewhere. False: the scheme alone (only the target data), for the
        independent checks of docs/multi.md.
    start : {"upper", "lower"}
        The iteration's start with ``use_bounds`` (the certified bound; from the
        upper the iterates decrease, from the lower they increase: both tend to
        a fixed point). Without bounds the start is 0.
    informed : {"mixed", "regions", "robot", "split", "both", "blend"}
        Who answers the other's move within a step: the regions (the discrete
        upper value) or the robot (the discrete lower value). Both tend to the
        value; their difference is an O(h) error estimate. "mixed" (default,
        :data:`DEFAULT_INFORMED`): one solve of the monotone step
        w S_regions + (1 - w) S_robot, w = ``weight``. "split": the regions move
        by half before and half after the robot. "both": the mean of the
        "regions" and "robot" solutions (two solves; their information-pattern
        errors cancel to first order). "blend": w T_regions + (1 - w) T_robot
        (two solves). docs/multi.md, "Convergence", measures them all.
    tolerance : float
        Stop when the largest change of an iteration is at most this, s.
    max_iterations : int
        A limit on work.
    bounds : (lower, upper), optional
        Precomputed :func:`grid_bounds` for the same grid (they take most of
        the set-up time).
    step_cells : float
        The time step in nodes of the robot's translation, Δt = ``step_cells`` h / V_r,
        in [1, ``MAX_STEP_CELLS``] (a whole number makes the translation an exact
        shift; a fractional one interpolates it linearly in y); default
        :data:`DEFAULT_STEP_CELLS` (docs/multi.md, "Convergence": the time step).
    weight : float, optional
        With ``informed="mixed"`` or ``"blend"`` only: the weight w in [0, 1] of the
        regions-informed step (or solution); default :data:`DEFAULT_WEIGHT`.
    backend : {"numpy", "jax"}
        "numpy" (default): numpy and scipy on the CPU. "jax": the same step and
        iteration in jax (:mod:`._semi_lagrangian_jax`, float64), on the device jax
        picks (a GPU if the installed jax sees one); needs jax (the hji extra).

    Returns
    -------
    NumericalValue

    Raises
    ------
    ValueError
        Naming the parameter and the rule.
    ImportError
        With ``backend="jax"`` if jax is not installed.
    """
    if backend not in ("numpy", "jax"):
        raise ValueError(f"backend must be 'numpy' or 'jax', got {backend!r}")
    if backend == "jax":
        _semi_lagrangian_jax.import_jax()
    planes = game.n_regions
    if planes not in (1, 2):
        raise ValueError(f"game must have 1 or 2 regions, got {planes}")
    if grid_points is None:
        grid_points = DEFAULT_GRID_POINTS if planes == 2 else 201
    n, margin = check_grid(grid_points, margin)
    if start not in ("upper", "lower"):
        raise ValueError(f"start must be 'upper' or 'lower', got {start!r}")
    if informed not in INFORMED:
        raise ValueError(f"informed must be one of {INFORMED}, got {informed!r}")
    tolerance = check_real_scalar("tolerance", tolerance)
    if not tolerance > 0:
        raise ValueError(f"tolerance must be > 0, got {tolerance!r}")
    if isinstance(max_iterations, bool) or not isinstance(max_iterations, Integral) or (
        max_iterations < 1
    ):
        raise ValueError(f"max_iterations must be an integer >= 1, got {max_iterations!r}")
    if isinstance(step_cells, bool) or not isinstance(step_cells, Real) or not (
        1 <= step_cells <= MAX_STEP_CELLS
    ):
        raise ValueError(
            f"step_cells must be a number in [1, {MAX_STEP_CELLS}], got {step_cells!r}"
        )
    step_cells = int(step_cells) if float(step_cells).is_integer() else float(step_cells)
    if weight is not None and informed not in ("blend", "mixed"):
        raise ValueError(
            f"weight applies to informed='blend' or 'mixed' only, got informed={informed!r}")
    if informed in ("blend", "mixed"):
        weight = DEFAULT_WEIGHT if weight is None else check_real_scalar("weight", weight)
        if not 0.0 <= weight <= 1.0:
            raise ValueError(f"weight must be in [0, 1], got {weight!r}")

    wall0, cpu0 = time.perf_counter(), time.process_time()
    vr, b = game.evader_speed, game.half_axle
    half_width = float(np.max(game.radii)) * (1.0 + margin)
    axis = np.linspace(-half_width, half_width, n)
    h = float(axis[1] - axis[0])
    dt = step_cells * h / vr
    rotate = rotation_weights if backend == "jax" else rotation_matrix
    rotations = (rotate(axis, dt * vr / b), rotate(axis, -dt * vr / b))
    rhos = tuple(float(v) * dt for v in game.speeds)
    if bounds is None:
        lower, upper = grid_bounds(game, axis)
    else:
        lower, upper = bounds
        if lower.shape != (n,) * (2 * planes) or upper.shape != lower.shape:
            raise ValueError(f"bounds must have shape {(n,) * (2 * planes)}, got {lower.shape}")
    setup = time.process_time() - cpu0
    extension = exit_extension(game, axis)
    target = extension < 0
    if use_bounds:
        fixed = upper - lower <= _AGREE * np.maximum(1.0, upper)
        lo = np.where(target, extension, lower)
        hi = np.where(fixed | target, lo, upper)
        del fixed

        def project(T: np.ndarray) -> np.ndarray:
            np.maximum(T, lo, out=T)
            np.minimum(T, hi, out=T)
            return T

        first = hi if start == "upper" else lo
    else:
        data = np.where(target, extension, 0.0)

        def project(T: np.ndarray) -> np.ndarray:
            T[target] = data[target]
            return T

        first = data

    def edges_of(pattern: str) -> tuple:
        moved = {"regions": rhos, "split": tuple(0.5 * r for r in rhos)}.get(pattern)
        return tuple(edge_data(game, axis, s, moved) for s in (-step_cells, step_cells))

    def solve_pattern(pattern: str) -> tuple[np.ndarray, int, float]:
        # "mixed": one scheme, w S_regions + (1 - w) S_robot (monotone), with both edges
        edges = ((edges_of("regions"), edges_of("robot")) if pattern == "mixed"
                 else edges_of(pattern))

        w_step = weight if pattern == "mixed" else 0.5
        if backend == "jax":  # the projection as a clip: ±inf at the free nodes
            low, high = (lo, hi) if use_bounds else (
                np.where(target, data, -np.inf), np.where(target, data, np.inf))
            return _semi_lagrangian_jax.solve(
                first, low, high, dt=dt, rhos=rhos, h=h, rotations=rotations,
                informed=pattern, shift=step_cells, edges=edges, weight=w_step,
                tolerance=tolerance, max_iterations=max_iterations)

        def step(T: np.ndarray) -> np.ndarray:
            return scheme_step(T, dt, rhos, h, rotations, pattern, step_cells, edges,
                               weight=w_step)

        return iterate(first.copy(), step, project, tolerance=tolerance,
                       max_iterations=max_iterations)

    if informed in ("both", "blend"):  # two discrete values, solved one after the other
        w = 0.5 if informed == "both" else weight
        T, iterations, change = solve_pattern("regions")
        T2, iterations2, change2 = solve_pattern("robot")
        if informed == "both":  # the mean, exactly as before
            T += T2
            T *= 0.5
        else:  # T_robot + w (T_regions - T_robot): exact where the two agree (the data)
            T -= T2
            T *= w
            T += T2
        del T2
        iterations, change = iterations + iterations2, max(change, change2)
    else:
        w = weight
        T, iterations, change = solve_pattern(informed)
    values = np.where(target, 0.0, T)
    cpu, wall = time.process_time() - cpu0, time.perf_counter() - wall0
    h_default = 2 * half_width / (DEFAULT_GRID_POINTS - 1)
    default_scheme = (use_bounds and informed == DEFAULT_INFORMED
                      and step_cells == DEFAULT_STEP_CELLS and w == DEFAULT_WEIGHT)
    # the stated error is measured for the default scheme only (others: NaN, not measured)
    error = (STATED_ERROR * (h / h_default) ** ERROR_ORDER if planes == 2 and default_scheme
             else math.nan)
    return NumericalValue(
        game=game,
        axis=axis,
        values=values,
        lower=lower,
        upper=upper,
        error=float(error),
        metadata={
            "game": game.as_dict(),
            "grid_points": n,
            "half_width": half_width,
            "spacing": h,
            "time_step": dt,
            "step_cells": step_cells,
            "use_bounds": bool(use_bounds),
            "start": start,
            "informed": informed,
            "weight": None if informed not in ("both", "blend", "mixed") else float(w),
            "iterations": iterations,
            "last_change": change,
            "converged": bool(change <= tolerance),
            "cpu_seconds": cpu,
            "bounds_cpu_seconds": setup,
            "wall_seconds": wall,
            "backend": backend,
        },
    )
