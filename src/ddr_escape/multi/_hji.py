"""The numerical N = 2 solution: the 4-D Hamilton-Jacobi-Isaacs equation with hj_reachability.

State: the two centres in the robot's frame, (x1, y1, x2, y2) in m (eq. 2 for each).
Dynamics (eq. 3 for each centre, one robot): with ω = (u2 - u1)/(2b) and
v = (u1 + u2)/2,

    ẋ_i = ω y_i + d_ix,   ẏ_i = -ω x_i - v + d_iy,   |d_i| <= V_i,

the control (u1, u2) in the box [-V_r, V_r]² (the robot minimises), the
disturbance (d_1, d_2) in the product of two discs (the regions maximise,
jointly: the solution is the cooperative value). Target "outside both":
l = max_i (r_i - |p_i|) <= 0. The backward reachable tube is stepped exactly as
in :mod:`ddr_escape.verify._hji` (its crossing-time loop is reused), and each
node's time to escape is the retro-time at which the tube reaches it.

Domain and boundary: the box [-L, L]^4, L = max_i r_i (1 + margin), with
hj_reachability's extrapolation away from zero on every face. A state with a
centre outside the box has that region's centre beyond its radius; the value
there is that of the other region alone. Nodes near the faces feel the
extrapolated ghost cells; the tests compare in the interior only.

JAX and hj_reachability (extra ``hji``) are imported only when a solve runs;
float64 on the CPU, inside context managers (JAX's global settings untouched).
"""

from __future__ import annotations

import contextlib
import json
import math
import time
from collections.abc import Callable
from typing import Any

import numpy as np

from ..model._atomic import atomic_path
from ..model._validation import check_grid, check_real_scalar
from ..verify._hji import _crossing_time_solver, _import_jax_and_hj, _reporting, _x64_context
from ._bounds import open_loop_plan

__all__ = ["HJIValue", "hji_two_regions", "load_solution", "save_solution"]

_CLASSES: dict[str, Any] = {}


def _classes(hj, jnp):
    """The product-of-discs set and the 4-D dynamics as hj_reachability classes (built once)."""
    if _CLASSES:
        return _CLASSES["set"], _CLASSES["dyn"]

    class TwoDiscs(hj.sets.BoundedSet):
        """{(d1, d2) : |d1| <= V_1, |d2| <= V_2} in R^4."""

        def __init__(self, v1: float, v2: float):
            self.v = (float(v1), float(v2))

        def extreme_point(self, direction):
            d1, d2 = direction[..., :2], direction[..., 2:]
            return jnp.concatenate(
                [self.v[0] * hj.utils.unit_vector(d1), self.v[1] * hj.utils.unit_vector(d2)],
                axis=-1,
            )

        @property
        def bounding_box(self):
            m = jnp.array([self.v[0], self.v[0], self.v[1], self.v[1]])
            return hj.sets.Box(-m, m)

    class TwoRegionDynamics(hj.ControlAndDisturbanceAffineDynamics):
        """Eq. (3) for two centres, one robot; equality by parameters (jit cache)."""

        def __init__(self, vr: float, b: float, v1: float, v2: float):
            self.params = (float(vr), float(b), float(v1), float(v2))
            super().__init__(
                control_mode="min",
                disturbance_mode="max",
                control_space=hj.sets.Box(jnp.array([-vr, -vr]), jnp.array([vr, vr])),
                disturbance_space=TwoDiscs(v1, v2),
            )

        def __eq__(self, other: object) -> bool:
            return type(other) is type(self) and other.params == self.params

        def __hash__(self) -> int:
            return hash((type(self).__name__, self.params))

        def open_loop_dynamics(self, state, time):
            return jnp.zeros(4)

        def control_jacobian(self, state, time):
            b = self.params[1]
            x1, y1, x2, y2 = state[0], state[1], state[2], state[3]
            return jnp.array(
                [
                    [-y1 / (2 * b), y1 / (2 * b)],
                    [x1 / (2 * b) - 0.5, -x1 / (2 * b) - 0.5],
                    [-y2 / (2 * b), y2 / (2 * b)],
                    [x2 / (2 * b) - 0.5, -x2 / (2 * b) - 0.5],
                ]
            )

        def disturbance_jacobian(self, state, time):
            return jnp.eye(4)

    _CLASSES["set"], _CLASSES["dyn"] = TwoDiscs, TwoRegionDynamics
    return TwoDiscs, TwoRegionDynamics


def hji_two_regions(
    game: Any,
    grid_points: int = 21,
    *,
    margin: float = 0.05,
    accuracy: str = "very_high",
    cfl_number: float = 0.75,
    progress: Callable[[float, float, int, int], object] | None = None,
) -> dict[str, Any]:
    """Time to escape of the two-region game on a 4-D grid (numerical HJI solution).

    Parameters
    ----------
    game : MultiGame
        Exactly two regions.
    grid_points : int
        Nodes per axis, odd, >= 7 (a node on each axis).
    margin : float
        Relative padding of the box beyond the largest radius (>= 0).
    accuracy : {"low", "medium", "high", "very_high"}
        hj_reachability's preset (spatial order 1 / 2 / 3 / 5).
    cfl_number : float
        In (0, 1].
    progress : callable(time, horizon, unreached, nodes), optional
        Called during the solve, at most every 2 s of wall time and at its end, with
        the retro-time stepped so far and the horizon (s), the nodes inside a region
        not reached yet and all of them (``benchmarks/bench_multi_hji.py`` prints it).
        The solution is the same with or without it.

    Returns
    -------
    dict
        ``axis`` (grid_points,) m, the node coordinates of every axis; ``values``
        (n, n, n, n) s, ``values[i, j, k, l]`` at (x1, y1, x2, y2) =
        (axis[i], axis[j], axis[k], axis[l]), 0 outside both regions, NaN where
        not reached; ``gradient`` (4, n, n, n, n) s/m by central differences
        (for feedback); ``metadata`` (game, grid, accuracy, solve time).

    Raises
    ------
    ValueError
        If the game does not have two regions or an argument is invalid.
    """
    if game.n_regions != 2:
        raise ValueError(f"game must have exactly 2 regions, got {game.n_regions}")
    n, margin = check_grid(grid_points, margin)
    if accuracy not in ("low", "medium", "high", "very_high"):
        raise ValueError(f"accuracy must be low, medium, high or very_high, got {accuracy!r}")
    cfl_number = check_real_scalar("cfl_number", cfl_number)
    if not 0 < cfl_number <= 1:
        raise ValueError(f"cfl_number must be in (0, 1], got {cfl_number!r}")
    vr, b = game.evader_speed, game.half_axle
    (v1, r1), (v2, r2) = game.regions
    L = max(r1, r2) * (1.0 + margin)
    axis = np.linspace(-L, L, n)
    spacing = axis[1] - axis[0]
    # hj's step bound: CFL / sum over axes of (max |f_k|) / dx
    alpha = 2 * (vr * L / b) + 2 * (vr * max(L / b, 1.0)) + 2 * (v1 + v2)
    dt = cfl_number * spacing / alpha
    # horizon: the largest upper bound on the grid (every node is reached by then)
    X1, Y1, X2, Y2 = np.meshgrid(axis, axis, axis, axis, indexing="ij")
    centres = np.stack([np.stack([X1, Y1], -1), np.stack([X2, Y2], -1)], axis=-2)
    t_max = float(np.nanmax(open_loop_plan(game, centres.reshape(-1, 2, 2)).time)) * 1.1 + dt

    jax, jnp, hj = _import_jax_and_hj()
    _, Dyn = _classes(hj, jnp)
    start = time.perf_counter()
    with jax.default_device(jax.devices("cpu")[0]), _x64_context(jax):
        grid = hj.Grid.from_lattice_parameters_and_boundary_conditions(
            hj.sets.Box(jnp.full(4, -L), jnp.full(4, L)), (n, n, n, n)
        )
        s = grid.states
        values0 = jnp.maximum(
            r1 - jnp.hypot(s[..., 0], s[..., 1]), r2 - jnp.hypot(s[..., 2], s[..., 3])
        )
        settings = hj.SolverSettings.with_accuracy(
            accuracy,
            CFL_number=cfl_number,
            hamiltonian_postprocessor=hj.solver.backwards_reachable_tube,
        )
        solver = _crossing_time_solver(jax, jnp, hj, report=progress is not None)
        need = values0 > 0.0
        with contextlib.ExitStack() as stack:
            if progress is not None:
                stack.enter_context(_reporting(progress, t_max, int(np.sum(np.asarray(need)))))
            crossing, _ = solver(
                settings, Dyn(vr, b, v1, v2), grid, values0, jnp.asarray(dt),
                jnp.asarray(t_max), need,
            )
            values = np.asarray(crossing, dtype=np.float64)
    elapsed = time.perf_counter() - start
    gradient = np.stack(np.gradient(values, spacing, edge_order=1), axis=0)
    return {
        "axis": axis,
        "values": values,
        "gradient": gradient,
        "metadata": {
            "game": game.as_dict(),
            "grid_points": n,
            "half_width": L,
            "spacing": spacing,
            "accuracy": accuracy,
            "cfl_number": cfl_number,
            "time_step": dt,
            "horizon": t_max,
            "solve_seconds": elapsed,
            "layout": "values[i, j, k, l] at (x1, y1, x2, y2) = axis[i], axis[j], axis[k], axis[l]",
        },
    }


def save_solution(path: Any, solution: dict[str, Any]) -> None:
    """Write a solution of :func:`hji_two_regions` as .npz (metadata as JSON), atomically."""
    with atomic_path(path) as tmp, open(tmp, "wb") as fh:
        np.savez_compressed(
            fh,
            axis=solution["axis"],
            values=solution["values"],
            gradient=solution["gradient"],
            metadata=np.array(json.dumps(solution["metadata"])),
        )


def load_solution(path: Any) -> dict[str, Any]:
    """Read a solution written by :func:`save_solution`."""
    with np.load(path, allow_pickle=False) as data:
        meta = json.loads(str(data["metadata"]))
        if not math.isfinite(meta.get("spacing", math.nan)):
            raise ValueError(f"{path}: not a two-region HJI solution (bad metadata)")
        return {
            "axis": data["axis"],
            "values": data["values"],
            "gradient": data["gradient"],
            "metadata": meta,
        }


class HJIValue:
    """Multilinear interpolation of a stored solution: value and gradient at reduced states.

    Parameters
    ----------
    solution : dict
        From :func:`hji_two_regions` or :func:`load_solution`. States outside the
        box are clipped onto it.
    """

    def __init__(self, solution: dict[str, Any]) -> None:
        from scipy.interpolate import RegularGridInterpolator  # deferred: scipy

        axis = solution["axis"]
        grid = (axis,) * 4
        values = np.nan_to_num(solution["values"])
        self.lo, self.hi = float(axis[0]), float(axis[-1])
        self._value = RegularGridInterpolator(grid, values)
        self._grad = [
            RegularGridInterpolator(grid, np.nan_to_num(g)) for g in solution["gradient"]
        ]

    def _points(self, centres: np.ndarray) -> np.ndarray:
        c = np.asarray(centres, dtype=float).reshape(-1, 4)
        return np.clip(c, self.lo, self.hi)

    def value(self, centres: Any) -> np.ndarray:
        """V at reduced centres (..., 2, 2), s."""
        c = np.asarray(centres, dtype=float)
        return self._value(self._points(c)).reshape(c.shape[:-2])

    def gradient(self, centres: Any) -> np.ndarray:
        """∇V at reduced centres (..., 2, 2) -> (..., 2, 2), s/m."""
        c = np.asarray(centres, dtype=float)
        pts = self._points(c)
        return np.stack([g(pts) for g in self._grad], axis=-1).reshape(c.shape)
