"""Independent numerical cross-check of the value function with an HJI grid solver.

The exact solution of the escape game (``ddr_escape.Game.value``) is built from the
paper's retro-time construction.  This module computes the same quantity, the
time to escape under optimal play, in a completely different way: it solves the
Hamilton-Jacobi-Isaacs (HJI) equation of the minimum-time reach problem on a
Cartesian grid with the level-set solver `hj_reachability
<https://github.com/StanfordASL/hj_reachability>`_ (WENO upwinding, TVD Runge-Kutta
time stepping, Lax-Friedrichs dissipation), built on JAX.

Formulation (reduced space of the paper, eq. 3).  The state ``(x, y)`` is the
position of the detection region's centre (the pursuer) relative to the robot (the
evader), in the robot's body frame with the robot heading along +y.  With wheel
speeds ``u1, u2 in [-V_r, V_r]`` (the control, a box) and the pursuer's velocity
``d`` with ``|d| <= V_d`` (the disturbance, a disc)::

    xdot =  (u2 - u1) / (2 b) * y                + d_x
    ydot = -(u2 - u1) / (2 b) * x - (u1 + u2) / 2 + d_y

The target is the complement of the open disc, ``x**2 + y**2 >= r_d**2``.  Starting
from ``l(x, y) = r_d - sqrt(x**2 + y**2)`` (negative exactly in the target), the
backward reachable *tube* ``phi(., tau)`` is computed with the evader minimising and
the pursuer maximising, i.e. with the Hamiltonian ::

    H(p) = min over (u1, u2) of p . G_u (u1, u2)  +  V_d |p|

(the minimum is attained at a vertex of the wheel-speed box, i.e. at a bang-bang
wheel combination).  The set ``{phi(., tau) <= 0}`` is the set of states from which
the robot escapes within ``tau`` seconds whatever the region does, so the time to
escape of a node is the retro-time at which ``phi`` at that node first becomes
non-positive; it is located to sub-step accuracy by linear interpolation of
``phi`` between two consecutive solver steps.

JAX and hj_reachability are optional: they are imported only when
:func:`hji_time_to_escape` is called (``pip install 'ddr-escape[hji]'``).  The
computation always runs on the CPU in float64, inside context managers, so that
JAX's global configuration seen by other code is left unchanged.

The module is longer than 400 lines because it is one concept, the wrapper of one
solver: the dynamics class, the Hamiltonian's bounds, the crossing-time solver and
the parameter checks all serve :func:`hji_time_to_escape`.
"""

from __future__ import annotations

import contextlib
import math
import time
from numbers import Integral
from typing import Any

import numpy as np

from ..model._parameters import GameParameters
from ..model._validation import check_real_scalar

__all__ = ["hji_time_to_escape", "time_to_escape_upper_bound"]

_ACCURACIES = ("low", "medium", "high", "very_high")
_PARAM_NAMES = ("evader_speed", "pursuer_speed", "half_axle", "detection_radius")


def _game_parameters(game: Any, *values: float | None) -> tuple[float, ...]:
    """Return validated ``(V_r, V_d, b, r_d)`` from a game-like object or the four keywords."""
    given = {k: v for k, v in zip(_PARAM_NAMES, values, strict=True) if v is not None}
    if game is not None:
        if given:
            raise ValueError(
                "give the game parameters either as `game` or as keywords, not both "
                f"(got game and {', '.join(sorted(given))})"
            )
        try:
            values = {name: getattr(game, name) for name in _PARAM_NAMES}
        except AttributeError as exc:
            raise ValueError("game must have the attributes " + ", ".join(_PARAM_NAMES)) from exc
    else:
        missing = [name for name in _PARAM_NAMES if name not in given]
        if missing:
            raise ValueError(
                "missing game parameter(s): "
                + ", ".join(missing)
                + " (pass a Game or all four keywords)"
            )
        values = given
    # the same rules, and messages, as everywhere else
    checked = GameParameters(*(values[name] for name in _PARAM_NAMES))
    return tuple(getattr(checked, name) for name in _PARAM_NAMES)


def time_to_escape_upper_bound(
    game: Any = None,
    *,
    evader_speed: float | None = None,
    pursuer_speed: float | None = None,
    half_axle: float | None = None,
    detection_radius: float | None = None,
) -> float:
    """Upper bound on the time to escape from any state, in s.

    The robot can always rotate in place until its axis points at the region's
    centre (at most a quarter turn, ``pi b / (2 V_r)`` seconds, since it may drive
    forward or backward) and then drive straight away from where the centre was;
    the distance to the centre then grows at least at ``V_r - V_d`` and must grow by
    at most ``r_d``.  Hence ``V(x, y) <= pi b / (2 V_r) + r_d / (V_r - V_d)``.

    Parameters
    ----------
    game : object, optional
        Anything with attributes ``evader_speed``, ``pursuer_speed``, ``half_axle``
        and ``detection_radius`` (e.g. :class:`ddr_escape.Game`).
    evader_speed, pursuer_speed, half_axle, detection_radius : float, optional
        V_r (m/s), V_d (m/s), b (m) and r_d (m), when ``game`` is not given.

    Returns
    -------
    float
        The bound, in s.

    Raises
    ------
    ValueError
        If the parameters are missing, given twice or invalid.
    """
    vr, vd, b, rd = _game_parameters(game, evader_speed, pursuer_speed, half_axle, detection_radius)
    return math.pi * b / (2.0 * vr) + rd / (vr - vd)


def _import_jax_and_hj():
    try:  # deferred: jax and hj_reachability are the optional hji extra
        import hj_reachability as hj  # deferred
        import jax  # deferred
        import jax.numpy as jnp  # deferred
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise ImportError(
            "ddr_escape.verify._hji needs the optional packages jax and hj-reachability: "
            "pip install 'ddr-escape[hji]'"
        ) from exc
    return jax, jnp, hj


def _x64_context(jax):
    """A context manager enabling float64 in JAX and restoring the previous setting.

    Recent JAX has the thread-local ``jax.enable_x64`` context manager and older JAX
    ``jax.experimental.enable_x64``; as a last resort the global flag is set and
    put back afterwards.
    """
    enable = getattr(jax, "enable_x64", None)
    if callable(enable):
        try:
            return enable(True)
        except TypeError:  # pragma: no cover - a JAX whose enable_x64 is no context manager
            pass
    try:  # pragma: no cover - older JAX
        from jax.experimental import enable_x64  # deferred: the hji extra

        return enable_x64(True)
    except ImportError:  # pragma: no cover
        return _global_x64(jax)


@contextlib.contextmanager
def _global_x64(jax):  # pragma: no cover - fallback for JAX versions without a context manager
    previous = bool(jax.config.read("jax_enable_x64"))
    jax.config.update("jax_enable_x64", True)
    try:
        yield
    finally:
        jax.config.update("jax_enable_x64", previous)


_DYNAMICS_CLASS: dict[str, type] = {}


def _dynamics_class(hj, jnp) -> type:
    """The reduced-space dynamics as an hj_reachability class (built once, lazily)."""
    cls = _DYNAMICS_CLASS.get("cls")
    if cls is not None:
        return cls

    class ReducedEscapeDynamics(hj.ControlAndDisturbanceAffineDynamics):
        """Paper eq. 3: control (u1, u2) in a box, disturbance d in a disc of radius V_d.

        Equality and hashing follow the parameters so that JAX's compilation cache
        is reused between calls with the same game (the object is a static argument
        of the jitted solver).
        """

        def __init__(self, vr: float, vd: float, b: float):
            self.params = (float(vr), float(vd), float(b))
            super().__init__(
                control_mode="min",  # the evader wants to enter the target (phi <= 0)
                disturbance_mode="max",  # the pursuer wants to delay it
                control_space=hj.sets.Box(jnp.array([-vr, -vr]), jnp.array([vr, vr])),
                disturbance_space=hj.sets.Ball(jnp.zeros(2), jnp.array(vd)),
            )

        def __eq__(self, other: object) -> bool:
            return type(other) is type(self) and other.params == self.params

        def __hash__(self) -> int:
            return hash((type(self).__name__, self.params))

        def open_loop_dynamics(self, state, time):
            return jnp.zeros(2)

        def control_jacobian(self, state, time):
            x, y = state[0], state[1]
            b = self.params[2]
            return jnp.array(
                [
                    [-y / (2.0 * b), y / (2.0 * b)],
                    [x / (2.0 * b) - 0.5, -x / (2.0 * b) - 0.5],
                ]
            )

        def disturbance_jacobian(self, state, time):
            return jnp.eye(2)

    _DYNAMICS_CLASS["cls"] = ReducedEscapeDynamics
    return ReducedEscapeDynamics


_BOUNDARY: dict[str, Any] = {}


def _outflow_below_away_above(hj, jnp):
    """Ghost values for y: linear extrapolation at y = 0, hj's default at y = L.

    At the x axis (a dispersal surface) the front of the upper half leaves the
    half square; continuing the upper branch linearly below the axis lets the
    upwind stencils see a smooth field instead of the mirrored ridge.
    """
    bc = _BOUNDARY.get("bc")
    if bc is None:
        extrapolate = hj.boundary_conditions.extrapolate
        away = hj.boundary_conditions.extrapolate_away_from_zero

        def bc(x, pad_width):
            low = extrapolate(x, pad_width)[:pad_width]
            high = away(x, pad_width)[-pad_width:]
            return jnp.concatenate([low, x, high])

        _BOUNDARY["bc"] = bc
    return bc


_SOLVERS: dict[str, Any] = {}
_REPORTER: list[Any] = []  # the progress callback of the solve under way (at most one)


def _report(tau: Any, unreached: Any) -> None:
    """Host side of the reporting loop: hand (time stepped, s; nodes not reached) on."""
    if _REPORTER:
        _REPORTER[-1](float(tau), int(unreached))


def _crossing_time_solver(jax, jnp, hj, report: bool = False):
    """Jitted loop: step the HJI tube backward and record each node's crossing time.

    With ``report``, each step also calls back to the host (``jax.debug.callback``) with
    the time stepped and the number of needed nodes not reached yet, for
    :func:`_reporting`; compiled once, apart from the silent loop.
    """
    key = "reporting" if report else "solver"
    solver = _SOLVERS.get(key)
    if solver is not None:
        return solver

    def run(settings, dynamics, grid, values0, dt, t_max, need):
        # hj_reachability integrates backward: time runs from 0 down to -t_max.
        crossing0 = jnp.where(values0 <= 0.0, 0.0, jnp.nan)

        def pending(crossing):
            return jnp.any(need & jnp.isnan(crossing))

        def cond(carry):
            tau, _, crossing = carry
            return pending(crossing) & (tau < t_max)

        def body(carry):
            tau, values, crossing = carry
            h = jnp.minimum(dt, t_max - tau)
            new = hj.step(settings, dynamics, grid, -tau, values, -(tau + h), progress_bar=False)
            hit = jnp.isnan(crossing) & (new <= 0.0) & (values > 0.0)
            frac = values / jnp.where(hit, values - new, 1.0)
            crossing = jnp.where(hit, tau + h * frac, crossing)
            if report:
                jax.debug.callback(_report, tau + h, jnp.sum(need & jnp.isnan(crossing)))
            return tau + h, new, crossing

        tau, _, crossing = jax.lax.while_loop(
            cond, body, (jnp.asarray(0.0, values0.dtype), values0, crossing0)
        )
        return crossing, tau

    solver = jax.jit(run, static_argnames=("dynamics",))
    _SOLVERS[key] = solver
    return solver


class _reporting:
    """Route the reporting loop's callbacks to ``progress(time, horizon, unreached, nodes)``.

    ``progress`` is called at most every ``every`` seconds of wall time (and at the last
    step), with the time stepped and the horizon (s), the needed nodes not reached yet and
    all needed nodes.
    """

    def __init__(self, progress: Any, horizon: float, nodes: int, every: float = 2.0) -> None:
        self.progress, self.horizon, self.nodes, self.every = progress, horizon, nodes, every
        self.last = -math.inf

    def __call__(self, tau: float, unreached: int) -> None:
        now = time.perf_counter()
        if now - self.last >= self.every or unreached == 0 or tau >= self.horizon:
            self.last = now
            self.progress(tau, self.horizon, unreached, self.nodes)

    def __enter__(self) -> _reporting:
        _REPORTER.append(self)
        return self

    def __exit__(self, *exc: object) -> None:
        _REPORTER.remove(self)


def hji_time_to_escape(
    game: Any = None,
    grid_points: int = 201,
    *,
    evader_speed: float | None = None,
    pursuer_speed: float | None = None,
    half_axle: float | None = None,
    detection_radius: float | None = None,
    margin: float = 0.05,
    accuracy: str = "very_high",
    cfl_number: float = 0.75,
    time_step: float | None = None,
    max_time: float | None = None,
    symmetric: bool = False,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Time to escape on a grid, computed by solving the HJI equation numerically.

    Parameters
    ----------
    game : object, optional
        Anything with attributes ``evader_speed``, ``pursuer_speed``, ``half_axle``
        and ``detection_radius`` (e.g. :class:`ddr_escape.Game`).  Alternatively
        give the four keyword parameters below.
    grid_points : int, default 201
        Number of nodes per axis (>= 11).  The grid is uniform over the square
        ``[-L, L]**2`` with ``L = detection_radius * (1 + margin)``; an odd number
        puts a node on each axis and at the origin.
    evader_speed : float, optional
        V_r, the robot's largest wheel speed, in m/s (> 0).
    pursuer_speed : float, optional
        V_d, the detection region's largest speed, in m/s (0 <= V_d < V_r).
    half_axle : float, optional
        b, the robot's half axle length, in m (> 0).
    detection_radius : float, optional
        r_d, the detection radius, in m (> 0).
    margin : float, default 0.05
        Relative padding of the square beyond the disc (>= 0).  A little padding
        keeps the solver's extrapolated boundary off the four points where the
        circle would touch the square (``margin=0``, the disc's bounding box, works
        too in practice).
    accuracy : {"low", "medium", "high", "very_high"}, default "very_high"
        hj_reachability's preset: first order / ENO2 / WENO3 / WENO5 upwinding with
        TVD Runge-Kutta of order 1 / 2 / 3 / 3.
    cfl_number : float, default 0.75
        CFL number of the solver's adaptive time step, in (0, 1].
    time_step : float, optional
        Retro-time between two samples of the level-set function, in s (> 0).  The
        crossing time of a node is interpolated linearly between samples.  The
        default is the solver's CFL step bound, so that every solver step is
        sampled.
    max_time : float, optional
        Retro-time horizon in s (> 0).  Defaults to
        :func:`time_to_escape_upper_bound` plus one sample; the loop stops as soon as
        every node in the disc has been reached.
    symmetric : bool, default False
        If False, solve on the whole square, assuming nothing about the solution.
        If True, use the game's mirror symmetry ``V(x, y) = V(x, -y)``: solve on the
        half square ``y >= 0`` only, with linear extrapolation as the boundary
        condition on the x axis, and mirror the result.  This treats the x axis as
        what the paper shows it is, a dispersal surface that optimal trajectories
        leave but never cross, so the upper half is determined by the upper half
        alone; the first-order smearing of the value's ridge on that axis by the
        full-square scheme then disappears, at half the cost.  Needs an odd
        ``grid_points``.

    Returns
    -------
    xs : numpy.ndarray, shape (grid_points,)
        Node abscissae x, in m.
    ys : numpy.ndarray, shape (grid_points,)
        Node ordinates y, in m (the same as ``xs``).
    values : numpy.ndarray, shape (grid_points, grid_points)
        Time to escape in s, ``values[i, j]`` at ``(xs[i], ys[j])`` (the layout of
        ``numpy.meshgrid(xs, ys, indexing="ij")``).  It is 0 on and outside the
        circle and NaN at nodes not reached within ``max_time``.

    Raises
    ------
    ValueError
        If a parameter is missing, given twice or invalid; the message names it.
    ImportError
        If jax or hj-reachability is not installed
        (``pip install 'ddr-escape[hji]'``).

    Notes
    -----
    Where the value is smooth the error is tiny (~1e-6 s at 101 x 101 near the y
    axis).  It is first order on the value's ridge along the x axis (the
    dispersal surface, smeared by the scheme's dissipation unless
    ``symmetric=True``): 0.026 s at the origin on the default 201 x 201 grid with
    the paper's parameters, halving with the spacing.  It is of the order of the grid
    spacing where the transition surface meets the x axis, and up to ~1e-2 s at
    nodes within a cell of the circle on its non-usable part, where the exact
    value jumps from 0 to a positive time.  The mean error over the disc
    therefore falls about fourfold per halving of the spacing.  A smaller CFL
    number or time step changes nothing: the error is spatial.  The computation
    runs on the CPU in float64 whatever JAX's global settings are.

    Examples
    --------
    >>> xs, ys, v = hji_time_to_escape(evader_speed=1.0, pursuer_speed=0.6,
    ...                                half_axle=1.0, detection_radius=2.0,
    ...                                grid_points=41)  # doctest: +SKIP
    >>> round(float(v[20, 20]), 2)  # the origin; exactly 2 / (1 - 0.6) = 5 s  # doctest: +SKIP
    4.87
    >>> xs, ys, v = hji_time_to_escape(evader_speed=1.0, pursuer_speed=0.6,
    ...                                half_axle=1.0, detection_radius=2.0,
    ...                                grid_points=41, symmetric=True)  # doctest: +SKIP
    >>> round(float(v[20, 20]), 4)  # doctest: +SKIP
    5.0
    """
    vr, vd, b, rd = _game_parameters(game, evader_speed, pursuer_speed, half_axle, detection_radius)
    if isinstance(grid_points, bool) or not isinstance(grid_points, Integral):
        raise ValueError(f"grid_points must be an integer, got {grid_points!r}")
    n = int(grid_points)
    if n < 11:
        raise ValueError(f"grid_points must be >= 11, got {n}")
    margin = check_real_scalar("margin", margin)
    if margin < 0:
        raise ValueError(f"margin must be >= 0, got {margin!r}")
    if accuracy not in _ACCURACIES:
        raise ValueError(f"accuracy must be one of {_ACCURACIES}, got {accuracy!r}")
    cfl_number = check_real_scalar("cfl_number", cfl_number)
    if not 0 < cfl_number <= 1:
        raise ValueError(f"cfl_number must be in (0, 1], got {cfl_number!r}")
    if time_step is not None:
        time_step = check_real_scalar("time_step", time_step)
        if time_step <= 0:
            raise ValueError(f"time_step must be > 0, got {time_step!r}")
    if max_time is not None:
        max_time = check_real_scalar("max_time", max_time)
        if max_time <= 0:
            raise ValueError(f"max_time must be > 0, got {max_time!r}")

    if not isinstance(symmetric, bool | np.bool_):
        raise ValueError(f"symmetric must be a bool, got {symmetric!r}")
    if symmetric and n % 2 == 0:
        raise ValueError(f"grid_points must be odd when symmetric=True, got {n}")

    half_width = rd * (1.0 + margin)
    spacing = 2.0 * half_width / (n - 1)
    # hj_reachability's step bound: CFL / max over nodes of sum_i alpha_i / dx_i, where
    # alpha_x = V_r |y| / b + V_d and alpha_y = V_r max(|x| / b, 1) + V_d.
    alpha_sum = vr * half_width / b + vr * max(half_width / b, 1.0) + 2.0 * vd
    cfl_step = cfl_number * spacing / alpha_sum
    dt = cfl_step if time_step is None else time_step
    if max_time is None:
        max_time = (
            time_to_escape_upper_bound(
                evader_speed=vr, pursuer_speed=vd, half_axle=b, detection_radius=rd
            )
            + dt
        )

    jax, jnp, hj = _import_jax_and_hj()
    cpu = jax.devices("cpu")[0]
    with jax.default_device(cpu), _x64_context(jax):
        if symmetric:
            grid = hj.Grid.from_lattice_parameters_and_boundary_conditions(
                hj.sets.Box(jnp.array([-half_width, 0.0]), jnp.array([half_width, half_width])),
                (n, (n + 1) // 2),
                boundary_conditions=(
                    hj.boundary_conditions.extrapolate_away_from_zero,
                    _outflow_below_away_above(hj, jnp),
                ),
            )
        else:
            grid = hj.Grid.from_lattice_parameters_and_boundary_conditions(
                hj.sets.Box(
                    jnp.array([-half_width, -half_width]), jnp.array([half_width, half_width])
                ),
                (n, n),
            )
        values0 = rd - jnp.linalg.norm(grid.states, axis=-1)
        settings = hj.SolverSettings.with_accuracy(
            accuracy,
            CFL_number=cfl_number,
            hamiltonian_postprocessor=hj.solver.backwards_reachable_tube,
        )
        dynamics = _dynamics_class(hj, jnp)(vr, vd, b)
        solver = _crossing_time_solver(jax, jnp, hj)
        crossing, _ = solver(
            settings,
            dynamics,
            grid,
            values0,
            jnp.asarray(dt),
            jnp.asarray(max_time),
            values0 > 0.0,
        )
        xs = np.asarray(grid.coordinate_vectors[0], dtype=np.float64)
        ys = np.asarray(grid.coordinate_vectors[1], dtype=np.float64)
        values = np.asarray(crossing, dtype=np.float64)
    if symmetric:
        ys = np.concatenate([-ys[:0:-1], ys])
        values = np.concatenate([values[:, :0:-1], values], axis=1)
    return xs, ys, values
