"""Strategies: one class each, with the one-play and the many-play call side by side.

A *strategy* maps the time t (s) and the realistic state ``(x_p, y_p, x_e, y_e, θ_e)``
of eq. (1) (m, m, m, m, rad) to controls:

* an **evader** strategy returns the wheel speeds ``(u1, u2)`` in m/s;
* a **pursuer** strategy returns ``(speed, heading)``: v_p in m/s and the world
  heading ψ_p in rad, counter-clockwise from the world x-axis (eq. 1).

Every play of the package (:func:`~ddr_escape.sim.simulator.simulate`,
:func:`~ddr_escape.sim.many.simulate_many`, the environments, the explorer) clips the
controls to the admissible sets (:mod:`ddr_escape.model.controls`).

**The class.** A strategy is a subclass of :class:`Strategy` with two methods side by
side: :meth:`Strategy.one` for one play (plain floats, ``math``: what a control loop
calls) and :meth:`Strategy.many` for M plays at once (arrays of shape (M, 5) in,
(M, 2) out, numpy). A subclass with a ``key`` is a built-in: its name is accepted
wherever a strategy is (``simulate(..., evader="flee")``, the command line's
``--evader``, the environments' opponents), and its ``summary`` is its line in the
command line's help. Adding a strategy is adding one class (docs/game.md shows one).

Any other callable ``(t, state) -> pair`` is a strategy too: :func:`as_strategy`
wraps it (:class:`CallableStrategy`), checks what it returns and calls it once per
play, or once per step on all plays if it has a true attribute ``vectorized``.
Optional attributes of any strategy: ``breakpoints`` (a sorted sequence of times, s,
at which the controls jump in time: the continuous-time engine stops there) and
``name`` (a label in messages and results).

Built-in names:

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

import math
from collections.abc import Callable, Sequence
from numbers import Real
from typing import TYPE_CHECKING, ClassVar, Protocol, runtime_checkable

import numpy as np

from ..model.constants import TWO_PI, wrap_pi, wrap_two_pi
from ..model.controls import check_dispersal, dispersal_surface
from ..model.frames import reduced_one, reduced_rows, wrap_angle
from ..model.validation import check_real_scalar
from ..solution import scalar as _scalar
from ..solution.feedback import solution_controls
from ..solution.value import solve

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

    from ..model.parameters import GameParameters as Game

__all__ = [
    "EVADER_STRATEGIES",
    "PURSUER_STRATEGIES",
    "CallableStrategy",
    "ChasePursuer",
    "ConstantPursuer",
    "EvaderStrategy",
    "FleeEvader",
    "OptimalEvader",
    "OptimalPursuer",
    "PiecewiseConstantEvader",
    "PiecewiseConstantPursuer",
    "PursuerStrategy",
    "StationaryPursuer",
    "Strategy",
    "StraightEvader",
    "as_strategy",
    "builtin_names",
    "evader_strategy",
    "optimal_many",
    "pursuer_strategy",
    "resolve_strategy",
    "summaries",
]

_ON_TOP = 1e-9  # of b: the centre this close to the robot is on top of it (flee)
_REGISTRY: dict[str, dict[str, type[Strategy]]] = {"evader": {}, "pursuer": {}}


@runtime_checkable
class EvaderStrategy(Protocol):
    """What an evader strategy is to a play: ``strategy(t, state) -> (u1, u2)``, m/s."""

    def __call__(self, t: float, state: np.ndarray) -> tuple[float, float]: ...


@runtime_checkable
class PursuerStrategy(Protocol):
    """What a pursuer strategy is to a play: ``strategy(t, state) -> (speed, heading)``."""

    def __call__(self, t: float, state: np.ndarray) -> tuple[float, float]: ...


class Strategy:
    """The base of every strategy: :meth:`one` and :meth:`many` side by side.

    Subclasses set ``role`` ("evader" or "pursuer") and implement :meth:`one`;
    :meth:`many` defaults to :meth:`one` row by row, and built-ins override it with
    numpy. A subclass that sets ``key`` (a name) and ``summary`` (one line) is
    registered as a built-in; its constructor is then called as
    ``cls.build(game, dispersal)``.
    """

    role: ClassVar[str] = "evader"
    key: ClassVar[str | None] = None
    summary: ClassVar[str] = ""
    name: str = "strategy"
    breakpoints: Sequence[float] | None = None
    timeless: bool = True
    """The controls depend on the state only, not on t (the engine may then ask for the
    controls of plays at different times in one call)."""

    def __init_subclass__(cls, **kwargs: object) -> None:
        super().__init_subclass__(**kwargs)
        if cls.__dict__.get("key"):
            _REGISTRY[cls.role][cls.key] = cls  # type: ignore[index]

    @classmethod
    def build(cls, game: Game, dispersal: str = "upper") -> Strategy:
        """The built-in instance for ``game`` (``dispersal`` is for the optimal ones)."""
        return cls(game)  # type: ignore[call-arg]

    def one(self, t: float, state: ArrayLike) -> tuple[float, float]:
        """The controls of one play at time t (s) and realistic state ``state``."""
        raise NotImplementedError

    def many(self, t: float, states: np.ndarray) -> np.ndarray:
        """The controls of M plays at time t (s): states (M, 5) -> controls (M, 2)."""
        out = np.empty((states.shape[0], 2))
        for i in range(states.shape[0]):
            out[i] = self.one(t, states[i])
        return out

    def joint(self, other: Strategy) -> _Joint | None:
        """Both players' controls computed together with ``other``, or None (the default)."""
        return None

    def surfaces(self) -> tuple[Callable, ...]:
        """The surfaces across which the controls jump, as switching functions of the
        reduced state: each ``(x, y) -> (σ, ∂σ/∂x, ∂σ/∂y)`` on arrays (m), σ changing
        sign across the surface. The engine follows sliding modes on them by
        Filippov's rule (:mod:`ddr_escape.sim.events`). Default: none declared."""
        return ()

    def __call__(self, t: float, state: ArrayLike) -> tuple[float, float]:
        return self.one(t, state)

    def __repr__(self) -> str:
        return f"<{self.role} strategy {self.name!r}>"


class _Joint(Protocol):
    """Both players' controls of one play (4-tuple) and of many ((M, 4) array)."""

    def one(self, t: float, state: ArrayLike) -> tuple[float, float, float, float]: ...

    def many(self, t: float, states: np.ndarray) -> np.ndarray: ...


# ---------------------------------------------------------------------------- optimal
def optimal_many(game: Game, states: np.ndarray, dispersal: str = "upper"):
    """Both players' optimal feedback at M realistic states, from one vectorised solve.

    Returns (controls (M, 4): u1, u2 in m/s, v_p = V_d^max in m/s, ψ_p = θ_e - v2 in
    [0, 2π) rad (eqs. 2, 13); the :class:`~ddr_escape.solution.value.Solution`;
    the reduced x, y in m).
    """
    x, y = reduced_rows(states)
    sol = solve(game, x, y, dispersal=dispersal)
    u1, u2, v1, v2 = solution_controls(game, sol, x, y)
    out = np.empty((states.shape[0], 4))
    out[:, 0], out[:, 1], out[:, 2] = u1, u2, v1
    out[:, 3] = wrap_angle(states[:, 4] - v2)
    return out, sol, x, y


def _optimal_one(game: Game, state: ArrayLike, dispersal: str) -> tuple[float, ...]:
    """Both players' optimal (u1, u2, v_p, ψ_p) at one realistic state."""
    st = tuple(float(v) for v in state)
    x, y = reduced_one(st)
    play = _scalar.play_full(game, x, y, dispersal)
    return play.u1, play.u2, play.v1, wrap_two_pi(st[4] - play.v2)


class _OptimalJoint:
    """The optimal pair's controls from one solve per state (shared by both players)."""

    def __init__(self, game: Game, dispersal: str) -> None:
        self.game, self.dispersal = game, dispersal

    def one(self, t: float, state: ArrayLike) -> tuple[float, float, float, float]:
        return _optimal_one(self.game, state, self.dispersal)  # type: ignore[return-value]

    def many(self, t: float, states: np.ndarray) -> np.ndarray:
        return optimal_many(self.game, states, self.dispersal)[0]


class _OptimalFeedback(Strategy):
    """Both players' optimal feedback at a realistic state, for one of the two roles."""

    name = "optimal"
    _part: ClassVar[slice] = slice(0, 2)

    def __init__(self, game: Game, dispersal: str = "upper") -> None:
        self.game = game
        self.dispersal = check_dispersal(dispersal)

    @classmethod
    def build(cls, game: Game, dispersal: str = "upper") -> Strategy:
        return cls(game, dispersal)

    def one(self, t: float, state: ArrayLike) -> tuple[float, float]:
        return _optimal_one(self.game, state, self.dispersal)[self._part]  # type: ignore

    def many(self, t: float, states: np.ndarray) -> np.ndarray:
        return optimal_many(self.game, states, self.dispersal)[0][:, self._part]

    def surfaces(self) -> tuple[Callable, ...]:
        return (dispersal_surface,)

    def joint(self, other: Strategy) -> _Joint | None:
        if (isinstance(other, _OptimalFeedback) and other.role != self.role
                and other.game == self.game and other.dispersal == self.dispersal):
            return _OptimalJoint(self.game, self.dispersal)
        return None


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

    role = "evader"
    key = "optimal"
    summary = "the paper's optimal feedback: rotate in place, then translate at full speed"
    _part = slice(0, 2)


class OptimalPursuer(_OptimalFeedback):
    """The pursuer's optimal feedback: speed V_d^max, world heading ψ_p = θ_e - v2 (eqs. 2, 13).

    Parameters
    ----------
    game : Game
    dispersal : {"upper", "lower"}
        The choice on the dispersal surface y = 0.
    """

    role = "pursuer"
    key = "optimal"
    summary = "the paper's optimal feedback: a straight line at full speed (eq. 13)"
    _part = slice(2, 4)


# ---------------------------------------------------------------------------- evaders
class FleeEvader(Strategy):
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
    straight away at full speed V_r. When the centre and the robot coincide (to
    1e-9 b: where "away" is rounding) it drives forward. This is a feedback: it
    re-aims at the centre all the time, unlike the open-loop path of
    :func:`ddr_escape.analysis.baselines.flee_time` (docs/paper-notes.md).

    Parameters
    ----------
    game : Game
    band : float, optional
        Half-width of the steering band, rad (default 0.01). Must be in (0, π].
    """

    role = "evader"
    key = "flee"
    summary = "turn in place to face away from the region's centre, then drive forward"
    name = "flee"

    def __init__(self, game: Game, band: float = 0.01) -> None:
        band = check_real_scalar("band", band)
        if not 0 < band <= np.pi:
            raise ValueError(f"band must be in (0, π], got {band!r}")
        self.game = game
        self.band = band

    def one(self, t: float, state: ArrayLike) -> tuple[float, float]:
        xp, yp, xe, ye, th = (float(v) for v in state)
        vr, b = self.game.evader_speed, self.game.half_axle
        dx, dy = xe - xp, ye - yp
        if dx * dx + dy * dy <= (_ON_TOP * b) ** 2:
            return vr, vr
        e = wrap_pi(math.atan2(dy, dx) - th)
        w = (vr / b) * min(max(e / self.band, -1.0), 1.0)
        v = vr - b * abs(w)
        return v - b * w, v + b * w

    def many(self, t: float, states: np.ndarray) -> np.ndarray:
        vr, b = self.game.evader_speed, self.game.half_axle
        dx, dy = states[:, 2] - states[:, 0], states[:, 3] - states[:, 1]
        e = np.pi - np.mod(np.pi - (np.arctan2(dy, dx) - states[:, 4]), TWO_PI)
        w = (vr / b) * np.clip(e / self.band, -1.0, 1.0)
        v = vr - b * np.abs(w)
        on_top = dx * dx + dy * dy <= (_ON_TOP * b) ** 2
        return np.column_stack([np.where(on_top, vr, v - b * w),
                                np.where(on_top, vr, v + b * w)])


class StraightEvader(Strategy):
    """Full speed along the robot's axis, away from the centre's side.

    Backward (u1 = u2 = -V_r) if the centre is ahead of the robot (reduced
    y > 0, eq. 2), forward (u1 = u2 = V_r) otherwise. The robot never turns.
    """

    role = "evader"
    key = "straight"
    summary = "drive along the current heading at full speed (backward if the centre is ahead)"
    name = "straight"

    def __init__(self, game: Game) -> None:
        self.game = game

    def surfaces(self) -> tuple[Callable, ...]:
        return (dispersal_surface,)

    def one(self, t: float, state: ArrayLike) -> tuple[float, float]:
        _, y = reduced_one(tuple(float(v) for v in state))
        u = -self.game.evader_speed if y > 0 else self.game.evader_speed
        return u, u

    def many(self, t: float, states: np.ndarray) -> np.ndarray:
        u = np.where(reduced_rows(states)[1] > 0, -self.game.evader_speed,
                     self.game.evader_speed)
        return np.column_stack([u, u])


# ---------------------------------------------------------------------------- pursuers
class ChasePursuer(Strategy):
    """Full speed V_d^max straight at the robot (pure pursuit).

    On top of the robot (within 1e-9 b, as :class:`FleeEvader` counts it), where the
    direction "at the robot" is rounding, it runs along the robot's heading: the limit of
    pure pursuit of a robot that drives forward (the centre falls in straight behind it),
    and the play's Filippov solution at the coincidence (docs/game.md, "The play engine").
    """

    role = "pursuer"
    key = "chase"
    summary = "full speed straight at the robot"
    name = "chase"

    def __init__(self, game: Game) -> None:
        self.game = game

    def one(self, t: float, state: ArrayLike) -> tuple[float, float]:
        xp, yp, xe, ye, _ = (float(v) for v in state)
        dx, dy = xe - xp, ye - yp
        if dx * dx + dy * dy <= (_ON_TOP * self.game.half_axle) ** 2:
            return self.game.pursuer_speed, wrap_two_pi(float(state[4]))
        return self.game.pursuer_speed, wrap_two_pi(math.atan2(dy, dx))

    def many(self, t: float, states: np.ndarray) -> np.ndarray:
        dx, dy = states[:, 2] - states[:, 0], states[:, 3] - states[:, 1]
        on_top = dx * dx + dy * dy <= (_ON_TOP * self.game.half_axle) ** 2
        return np.column_stack([np.full(states.shape[0], self.game.pursuer_speed),
                                wrap_angle(np.where(on_top, states[:, 4], np.arctan2(dy, dx)))])


class StationaryPursuer(Strategy):
    """The detection region stays where it is (speed 0)."""

    role = "pursuer"
    key = "stationary"
    summary = "stay put (speed 0)"
    name = "stationary"

    def __init__(self, game: Game | None = None) -> None:
        self.game = game

    def one(self, t: float, state: ArrayLike) -> tuple[float, float]:
        return 0.0, 0.0

    def many(self, t: float, states: np.ndarray) -> np.ndarray:
        return np.zeros((states.shape[0], 2))


class ConstantPursuer(Strategy):
    """Constant speed (m/s) and world heading (rad): a straight line.

    Parameters
    ----------
    speed : float
        v_p, m/s (clipped to [0, V_d^max] by the play).
    heading : float
        ψ_p, rad, counter-clockwise from the world x-axis.
    """

    role = "pursuer"

    def __init__(self, speed: float, heading: float) -> None:
        self.speed = check_real_scalar("speed", speed)
        self.heading = check_real_scalar("heading", heading)
        self.name = f"constant(speed={self.speed:.6g}, heading={self.heading:.6g})"

    def one(self, t: float, state: ArrayLike) -> tuple[float, float]:
        return self.speed, self.heading

    def many(self, t: float, states: np.ndarray) -> np.ndarray:
        return np.tile([self.speed, self.heading], (states.shape[0], 1))


def _check_schedule(times: Sequence[float], n: int, what: str) -> np.ndarray:
    ts = np.asarray(times, dtype=float).ravel()
    if ts.size != n - 1:
        raise ValueError(
            f"times must have one entry fewer than {what} ({n - 1}), got {ts.size}"
        )
    if not np.all(np.isfinite(ts)) or np.any(np.diff(ts) <= 0) or (ts.size and ts[0] <= 0):
        raise ValueError("times must be finite, > 0 and strictly increasing")
    return ts


class _PiecewiseConstant(Strategy):
    """Open-loop controls, constant between switch times (the ``breakpoints``)."""

    _what: ClassVar[str] = "controls"
    timeless = False

    def __init__(self, times: Sequence[float], values: Sequence[tuple[float, float]]) -> None:
        self.values = np.asarray(values, dtype=float).reshape(-1, 2)
        self.breakpoints = _check_schedule(times, len(self.values), self._what)
        self.name = f"piecewise-{self.role}({len(self.values)} pieces)"

    def one(self, t: float, state: ArrayLike) -> tuple[float, float]:
        k = int(np.searchsorted(self.breakpoints, t, side="right"))
        return float(self.values[k, 0]), float(self.values[k, 1])

    def many(self, t: float, states: np.ndarray) -> np.ndarray:
        return np.tile(self.one(t, states[0]) if len(states) else (0.0, 0.0),
                       (states.shape[0], 1))


class PiecewiseConstantEvader(_PiecewiseConstant):
    """Open-loop wheel speeds, constant between switch times.

    Parameters
    ----------
    times : sequence of float
        Switch times t_1 < t_2 < ... (s, > 0); one fewer than ``wheels``.
    wheels : sequence of (u1, u2)
        Wheel speeds (m/s) on [0, t_1), [t_1, t_2), ..., [t_last, ∞).
    """

    role = "evader"
    _what = "wheels"

    def __init__(self, times: Sequence[float], wheels: Sequence[tuple[float, float]]) -> None:
        super().__init__(times, wheels)
        self.wheels = self.values


class PiecewiseConstantPursuer(_PiecewiseConstant):
    """Open-loop pursuer controls, constant between switch times.

    Parameters
    ----------
    times : sequence of float
        Switch times (s, > 0, increasing); one fewer than ``controls``.
    controls : sequence of (speed, heading)
        Speed (m/s) and world heading (rad) on each interval.
    """

    role = "pursuer"
    _what = "controls"

    def __init__(self, times: Sequence[float], controls: Sequence[tuple[float, float]]) -> None:
        super().__init__(times, controls)
        self.controls = self.values


# ---------------------------------------------------------------------------- callables
def _name_of(fn: object) -> str:
    name = getattr(fn, "name", None)
    if isinstance(name, str):
        return name
    return getattr(fn, "__name__", type(fn).__name__)


class CallableStrategy(Strategy):
    """Any callable ``(t, state) -> pair`` as a strategy, its outputs checked.

    The state passed is a read-only copy (a strategy cannot change the play). A
    callable with a true attribute ``vectorized`` is called once per step on all the
    plays, as ``(t, states (M, 5)) -> (M, 2)``; otherwise once per play.

    Raises
    ------
    ValueError
        (when called) If the callable returns anything but two real numbers (or an
        (M, 2) real array), a NaN, or a non-finite pursuer heading; the message names
        the strategy and the time.
    """

    def __init__(self, fn: Callable, role: str) -> None:
        self.fn = fn
        self.role = role  # type: ignore[misc]
        self.name = _name_of(fn)
        self.breakpoints = getattr(fn, "breakpoints", None)
        self.vectorized = bool(getattr(fn, "vectorized", False))
        self.timeless = False

    def _check(self, a: float, b: float, t: float) -> tuple[float, float]:
        if math.isnan(a) or math.isnan(b):
            raise ValueError(f"{self.role} strategy {self.name!r} returned a NaN control "
                             f"at t = {t!r} s")
        if self.role == "pursuer" and not math.isfinite(b):
            raise ValueError(f"pursuer strategy {self.name!r} returned a non-finite heading "
                             f"at t = {t!r} s")
        return a, b

    def _pair(self, out: object, t: float) -> tuple[float, float]:
        rule = (f"{self.role} strategy {self.name!r} must return two real numbers, "
                f"got {out!r} at t = {t!r} s")
        if not isinstance(out, tuple | list | np.ndarray) or len(out) != 2:
            raise ValueError(rule)  # not a string ("12"), a dict or a set read as a pair
        items = out.tolist() if isinstance(out, np.ndarray) else out
        if not all(isinstance(v, Real | np.integer | np.floating) and not isinstance(v, bool)
                   for v in items):
            raise ValueError(rule)
        return self._check(float(items[0]), float(items[1]), t)

    def one(self, t: float, state: ArrayLike) -> tuple[float, float]:
        seen = np.array(state, dtype=float)  # a read-only copy: it cannot change the play
        seen.flags.writeable = False
        if self.vectorized:
            return tuple(self.many(t, seen[None, :])[0])  # type: ignore[return-value]
        return self._pair(self.fn(t, seen), t)

    def many(self, t: float, states: np.ndarray) -> np.ndarray:
        if not self.vectorized:
            return super().many(t, states)
        seen = np.array(states, dtype=float)
        seen.flags.writeable = False
        out = self.fn(t, seen)
        rule = (f"{self.role} strategy {self.name!r} (vectorized) must return an array of "
                f"shape ({states.shape[0]}, 2) of real numbers")
        try:
            arr = np.asarray(out)
        except Exception as exc:
            raise ValueError(f"{rule}, got {type(out).__name__} at t = {t!r} s") from exc
        if arr.shape != (states.shape[0], 2) or arr.dtype.kind not in "iuf":
            raise ValueError(f"{rule}, got {arr.dtype} of shape {arr.shape} at t = {t!r} s")
        arr = arr.astype(float)
        if np.isnan(arr).any():
            self._check(math.nan, math.nan, t)
        if self.role == "pursuer" and not np.isfinite(arr[:, 1]).all():
            self._check(0.0, math.inf, t)
        return arr


# ---------------------------------------------------------------------------- names
def builtin_names(role: str) -> tuple[str, ...]:
    """The names of the built-in strategies of ``role`` ("evader" or "pursuer")."""
    return tuple(_REGISTRY[role])


def summaries(role: str) -> dict[str, str]:
    """Each built-in name of ``role`` and its one-line summary (the command line's help)."""
    return {name: cls.summary for name, cls in _REGISTRY[role].items()}


EVADER_STRATEGIES: tuple[str, ...] = builtin_names("evader")
"""Names of the package's built-in evader strategies (:func:`evader_strategy`)."""
PURSUER_STRATEGIES: tuple[str, ...] = builtin_names("pursuer")
"""Names of the package's built-in pursuer strategies (:func:`pursuer_strategy`)."""


def _named(game: Game, role: str, name: str, dispersal: str) -> Strategy:
    makers = _REGISTRY[role]
    if name not in makers:
        raise ValueError(f"unknown {role} strategy {name!r}; valid names: {', '.join(makers)}")
    return makers[name].build(game, dispersal)


def evader_strategy(game: Game, name: str, *, dispersal: str = "upper") -> Strategy:
    """The built-in evader strategy called ``name``.

    Parameters
    ----------
    game : Game
    name : str
        A name of :func:`builtin_names` ("optimal", "flee", "straight", and any
        registered subclass of :class:`Strategy`).
    dispersal : {"upper", "lower"}
        Used by ``"optimal"`` on the dispersal surface.

    Raises
    ------
    ValueError
        If ``name`` is unknown (the message lists the valid names).
    """
    return _named(game, "evader", name, dispersal)


def pursuer_strategy(game: Game, name: str, *, dispersal: str = "upper") -> Strategy:
    """The built-in pursuer strategy called ``name``: "optimal", "chase" or "stationary".

    As :func:`evader_strategy`, for the pursuer: ``dispersal`` is used by "optimal"
    on the dispersal surface, and an unknown ``name`` raises ``ValueError`` listing
    the valid names.
    """
    return _named(game, "pursuer", name, dispersal)


def as_strategy(
    game: Game, spec: object, role: str, dispersal: str = "upper", *, what: str | None = None
) -> Strategy:
    """A :class:`Strategy` from a built-in name, a strategy object or any callable.

    ``what`` names the argument in the error message (default: ``role``).

    Raises
    ------
    ValueError
        If ``spec`` is an unknown name (the message lists the valid names), a strategy
        of the other role, or neither a name nor a callable.
    """
    if isinstance(spec, str):
        return _named(game, role, spec, dispersal)
    if isinstance(spec, Strategy):
        if spec.role != role and not isinstance(spec, CallableStrategy):
            raise ValueError(f"{what or role} must be an {role} strategy, got the "
                             f"{spec.role} strategy {spec.name!r}")
        return spec
    if callable(spec):
        return CallableStrategy(spec, role)
    raise ValueError(f"{what or role} must be a strategy name or a callable, got {spec!r}")


def resolve_strategy(
    game: Game, spec: object, role: str, dispersal: str = "upper", *, what: str | None = None
) -> Strategy:
    """:func:`as_strategy` (its name until 0.3)."""
    return as_strategy(game, spec, role, dispersal, what=what)
