"""Built-in strategies for the closed-loop simulator (:mod:`ddr_escape.sim.simulator`).

A *strategy* is a callable of the time t (s) and the realistic state
``(x_p, y_p, x_e, y_e, θ_e)`` of eq. (1) (m, m, m, m, rad):

* an **evader** strategy returns the wheel speeds ``(u1, u2)`` in m/s;
* a **pursuer** strategy returns ``(speed, heading)``: v_p in m/s and the world
  heading ψ_p in rad, counter-clockwise from the world x-axis (eq. 1).

The simulator clips the wheel speeds to [-V_r^max, V_r^max] and the speed to
[0, V_d^max]. Strategies may carry two optional attributes that the simulator uses
to integrate them exactly:

``breakpoints``
    A sorted sequence of times (s) at which the controls jump in time; the ODE
    integration restarts there instead of stepping over the jump.
``name``
    A label used in error messages and in :class:`~ddr_escape.sim.simulator.SimulationResult`.

Built-in names (see :func:`evader_strategy` and :func:`pursuer_strategy`):

========== =====================================================================
evader
========== =====================================================================
optimal    The optimal feedback of :func:`ddr_escape.solution.feedback.realistic_feedback`.
flee       Turn in place at full rate, the shorter way, until the heading points
           from the centre to the robot ("away"); then drive forward at full
           speed (with a proportional steering band, see :class:`FleeEvader`).
straight   Drive along the current heading at full speed: backward if the centre
           is ahead (reduced y > 0), forward otherwise.
========== =====================================================================

========== =====================================================================
pursuer
========== =====================================================================
optimal    The optimal feedback (straight line at V_d^max, eq. 13).
chase      Full speed straight at the robot.
stationary Speed 0.
========== =====================================================================
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Protocol, runtime_checkable

import numpy as np

from ..model.frames import realistic_to_reduced
from ..model.validation import check_real_scalar
from ..solution.feedback import realistic_feedback

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

    from ..model.parameters import GameParameters as Game

__all__ = [
    "EVADER_STRATEGIES",
    "PURSUER_STRATEGIES",
    "EvaderStrategy",
    "PursuerStrategy",
    "ChasePursuer",
    "ConstantPursuer",
    "FleeEvader",
    "OptimalEvader",
    "OptimalPursuer",
    "PiecewiseConstantEvader",
    "PiecewiseConstantPursuer",
    "StationaryPursuer",
    "StraightEvader",
    "evader_strategy",
    "pursuer_strategy",
    "resolve_strategy",
]

@runtime_checkable
class EvaderStrategy(Protocol):
    """What an evader strategy is: a callable of the time and the realistic state.

    ``strategy(t, state) -> (u1, u2)``: t in s, ``state`` the realistic state
    ``(x_p, y_p, x_e, y_e, θ_e)`` (m, m, m, m, rad, read-only), the wheel speeds
    in m/s. Optional attributes: ``breakpoints`` and ``name`` (module docstring).
    """

    def __call__(self, t: float, state: np.ndarray) -> tuple[float, float]: ...


@runtime_checkable
class PursuerStrategy(Protocol):
    """What a pursuer strategy is: a callable of the time and the realistic state.

    ``strategy(t, state) -> (speed, heading)``: v_p in m/s and the world heading
    ψ_p in rad, counter-clockwise from the world x-axis (eq. 1).
    """

    def __call__(self, t: float, state: np.ndarray) -> tuple[float, float]: ...


EVADER_STRATEGIES: tuple[str, ...] = ("optimal", "flee", "straight")
"""Names accepted by :func:`evader_strategy`."""
PURSUER_STRATEGIES: tuple[str, ...] = ("optimal", "chase", "stationary")
"""Names accepted by :func:`pursuer_strategy`."""

TWO_PI = 2.0 * np.pi


def _wrap(angle: float) -> float:
    """Angle in (-π, π], rad."""
    return float(np.pi - np.mod(np.pi - angle, TWO_PI))


class _OptimalFeedback:
    """Both players' optimal feedback at a realistic state, for one of the two roles."""

    name = "optimal"

    def __init__(self, game: Game, dispersal: str = "upper") -> None:
        self.game = game
        self.dispersal = dispersal

    def _controls(self, state: ArrayLike) -> tuple[float, float, float, float]:
        xp, yp, xe, ye, th = np.asarray(state, dtype=float)
        out = realistic_feedback(self.game, xp, yp, xe, ye, th, dispersal=self.dispersal)
        return tuple(float(v) for v in out)  # type: ignore[return-value]


class OptimalEvader(_OptimalFeedback):
    """The evader's optimal feedback (u1, u2) in m/s (Secs. IV-V).

    Full-speed translation in the primary region, rotation in place in the
    rotation region; see :func:`ddr_escape.solution.feedback.realistic_feedback`.

    Parameters
    ----------
    game : Game
    dispersal : {"upper", "lower"}
        The choice on the dispersal surface y = 0 (see :func:`ddr_escape.solution.value.solve`).
    """

    def __call__(self, t: float, state: ArrayLike) -> tuple[float, float]:
        return self._controls(state)[:2]


class OptimalPursuer(_OptimalFeedback):
    """The pursuer's optimal feedback: speed V_d^max, world heading ψ_p = θ_e - v2 (eqs. 2, 13).

    Parameters
    ----------
    game : Game
    dispersal : {"upper", "lower"}
        The choice on the dispersal surface y = 0.
    """

    def __call__(self, t: float, state: ArrayLike) -> tuple[float, float]:
        return self._controls(state)[2:]


class FleeEvader:
    """Turn to face away from the centre, then drive forward at full speed.

    "Away" is the world direction from the detection region's centre (the
    pursuer) to the robot, θ* = atan2(y_e - y_p, x_e - x_p). With the heading
    error e = θ* - θ_e wrapped to (-π, π]:

    * |e| >= ``band``: rotation in place at the full rate V_r/b toward θ*, the
      shorter way (u2 = -u1 = sgn(e) V_r);
    * |e| < ``band``: forward motion with proportional steering,
      ω = (V_r/b) e / band and forward speed V_r - b|ω| (u2 = V_r - b|ω| + bω,
      u1 = V_r - b|ω| - bω, both within [-V_r, V_r]).

    The feedback is continuous in the state; once aligned with a centre that
    moves along the robot's axis (stationary or chasing pursuer) it drives
    straight away at full speed V_r. When the centre and the robot coincide
    it drives forward.

    Parameters
    ----------
    game : Game
    band : float, optional
        Half-width of the steering band, rad (default 0.01). Must be in (0, π].
    """

    name = "flee"

    def __init__(self, game: Game, band: float = 0.01) -> None:
        band = check_real_scalar("band", band)
        if not 0 < band <= np.pi:
            raise ValueError(f"band must be in (0, π], got {band!r}")
        self.game = game
        self.band = band

    def __call__(self, t: float, state: ArrayLike) -> tuple[float, float]:
        xp, yp, xe, ye, th = (float(v) for v in np.asarray(state, dtype=float))
        vr, b = self.game.evader_speed, self.game.half_axle
        dx, dy = xe - xp, ye - yp
        if dx == 0.0 and dy == 0.0:
            return vr, vr
        e = _wrap(np.arctan2(dy, dx) - th)
        w = (vr / b) * min(max(e / self.band, -1.0), 1.0)
        v = vr - b * abs(w)
        return v - b * w, v + b * w


class StraightEvader:
    """Full speed along the robot's axis, away from the centre's side.

    Backward (u1 = u2 = -V_r) if the centre is ahead of the robot (reduced
    y > 0, eq. 2), forward (u1 = u2 = V_r) otherwise. The robot never turns.
    """

    name = "straight"

    def __init__(self, game: Game) -> None:
        self.game = game

    def __call__(self, t: float, state: ArrayLike) -> tuple[float, float]:
        xp, yp, xe, ye, th = np.asarray(state, dtype=float)
        _, y = realistic_to_reduced(xp, yp, xe, ye, th)
        u = -self.game.evader_speed if y > 0 else self.game.evader_speed
        return u, u


class ChasePursuer:
    """Full speed V_d^max straight at the robot (pure pursuit); speed 0 on top of it."""

    name = "chase"

    def __init__(self, game: Game) -> None:
        self.game = game

    def __call__(self, t: float, state: ArrayLike) -> tuple[float, float]:
        xp, yp, xe, ye, _ = (float(v) for v in np.asarray(state, dtype=float))
        dx, dy = xe - xp, ye - yp
        if dx == 0.0 and dy == 0.0:
            return 0.0, 0.0
        return self.game.pursuer_speed, float(np.mod(np.arctan2(dy, dx), TWO_PI))


class StationaryPursuer:
    """The detection region stays where it is (speed 0)."""

    name = "stationary"

    def __call__(self, t: float, state: ArrayLike) -> tuple[float, float]:
        return 0.0, 0.0


class ConstantPursuer:
    """Constant speed (m/s) and world heading (rad): a straight line.

    Parameters
    ----------
    speed : float
        v_p, m/s (clipped to [0, V_d^max] by the simulator).
    heading : float
        ψ_p, rad, counter-clockwise from the world x-axis.
    """

    def __init__(self, speed: float, heading: float) -> None:
        self.speed = check_real_scalar("speed", speed)
        self.heading = check_real_scalar("heading", heading)
        self.name = f"constant(speed={self.speed:.6g}, heading={self.heading:.6g})"

    def __call__(self, t: float, state: ArrayLike) -> tuple[float, float]:
        return self.speed, self.heading


def _check_schedule(times: Sequence[float], n: int, what: str) -> np.ndarray:
    ts = np.asarray(times, dtype=float).ravel()
    if ts.size != n - 1:
        raise ValueError(
            f"times must have one entry fewer than {what} ({n - 1}), got {ts.size}"
        )
    if not np.all(np.isfinite(ts)) or np.any(np.diff(ts) <= 0) or (ts.size and ts[0] <= 0):
        raise ValueError("times must be finite, > 0 and strictly increasing")
    return ts


class PiecewiseConstantEvader:
    """Open-loop wheel speeds, constant between switch times.

    Parameters
    ----------
    times : sequence of float
        Switch times t_1 < t_2 < ... (s, > 0); one fewer than ``wheels``.
    wheels : sequence of (u1, u2)
        Wheel speeds (m/s) on [0, t_1), [t_1, t_2), ..., [t_last, ∞).
    """

    def __init__(self, times: Sequence[float], wheels: Sequence[tuple[float, float]]) -> None:
        self.wheels = np.asarray(wheels, dtype=float).reshape(-1, 2)
        self.breakpoints = _check_schedule(times, len(self.wheels), "wheels")
        self.name = f"piecewise-evader({len(self.wheels)} pieces)"

    def __call__(self, t: float, state: ArrayLike) -> tuple[float, float]:
        k = int(np.searchsorted(self.breakpoints, t, side="right"))
        return float(self.wheels[k, 0]), float(self.wheels[k, 1])


class PiecewiseConstantPursuer:
    """Open-loop pursuer controls, constant between switch times.

    Parameters
    ----------
    times : sequence of float
        Switch times (s, > 0, increasing); one fewer than ``controls``.
    controls : sequence of (speed, heading)
        Speed (m/s) and world heading (rad) on each interval.
    """

    def __init__(self, times: Sequence[float], controls: Sequence[tuple[float, float]]) -> None:
        self.controls = np.asarray(controls, dtype=float).reshape(-1, 2)
        self.breakpoints = _check_schedule(times, len(self.controls), "controls")
        self.name = f"piecewise-pursuer({len(self.controls)} pieces)"

    def __call__(self, t: float, state: ArrayLike) -> tuple[float, float]:
        k = int(np.searchsorted(self.breakpoints, t, side="right"))
        return float(self.controls[k, 0]), float(self.controls[k, 1])


def _lookup(role: str, name: str, makers: dict) -> Callable:
    """The maker of the built-in ``role`` strategy ``name``, or a ValueError listing them."""
    if name not in makers:
        raise ValueError(f"unknown {role} strategy {name!r}; valid names: {', '.join(makers)}")
    return makers[name]


def evader_strategy(game: Game, name: str, *, dispersal: str = "upper") -> EvaderStrategy:
    """The built-in evader strategy called ``name``.

    Parameters
    ----------
    game : Game
    name : {"optimal", "flee", "straight"}
    dispersal : {"upper", "lower"}
        Used by ``"optimal"`` on the dispersal surface.

    Raises
    ------
    ValueError
        If ``name`` is unknown (the message lists the valid names).
    """
    makers = {
        "optimal": lambda: OptimalEvader(game, dispersal),
        "flee": lambda: FleeEvader(game),
        "straight": lambda: StraightEvader(game),
    }
    return _lookup("evader", name, makers)()


def pursuer_strategy(game: Game, name: str, *, dispersal: str = "upper") -> PursuerStrategy:
    """The built-in pursuer strategy called ``name``: "optimal", "chase" or "stationary".

    As :func:`evader_strategy`, for the pursuer: ``dispersal`` is used by "optimal"
    on the dispersal surface, and an unknown ``name`` raises ``ValueError`` listing
    the valid names.
    """
    makers = {
        "optimal": lambda: OptimalPursuer(game, dispersal),
        "chase": lambda: ChasePursuer(game),
        "stationary": StationaryPursuer,
    }
    return _lookup("pursuer", name, makers)()


def resolve_strategy(
    game: Game, spec: object, role: str, dispersal: str = "upper", *, what: str | None = None
) -> EvaderStrategy | PursuerStrategy:
    """A strategy from a built-in name or a callable, for ``role`` "evader" or "pursuer".

    ``what`` names the argument in the error message (default: ``role``).

    Raises
    ------
    ValueError
        If ``spec`` is an unknown name (the message lists the valid names) or neither a
        name nor a callable.
    """
    if isinstance(spec, str):
        if role == "evader":
            return evader_strategy(game, spec, dispersal=dispersal)
        return pursuer_strategy(game, spec, dispersal=dispersal)
    if callable(spec):
        return spec
    raise ValueError(f"{what or role} must be a strategy name or a callable, got {spec!r}")
