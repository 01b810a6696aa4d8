"""Strategies: one class each, with the one-play and the many-play call side by side.

A *strategy* maps the time t (s) and the realistic state ``(x_p, y_p, x_e, y_e, θ_e)``
of eq. (1) (m, m, m, m, rad) to controls:

* an **evader** strategy returns the wheel speeds ``(u1, u2)`` in m/s;
* a **pursuer** strategy returns ``(speed, heading)``: v_p in m/s and the world
  heading ψ_p in rad, counter-clockwise from the world x-axis (eq. 1).

Every play of the package (:func:`~ddr_escape.sim.simulate`,
:func:`~ddr_escape.sim.simulate_many`, the environments, the explorer) clips the
controls to the admissible sets (:mod:`ddr_escape.model._controls`).

**The class.** A strategy is a subclass of :class:`Strategy` with two methods side by
side: :meth:`Strategy.one` for one play (plain floats, ``math``: what a control loop
calls) and :meth:`Strategy.many` for M plays at once (arrays of shape (M, 5) in,
(M, 2) out, numpy). A subclass with a ``key`` is a built-in: its name is accepted
wherever a strategy is (``simulate(..., evader="flee")``, the command line's
``--evader``, the environments' opponents), and its ``summary`` is its line in the
command line's help. Adding a strategy is adding one class (docs/game.md shows one).

**Compiled twins.** A built-in may also give :meth:`Strategy.kernel_form`: the code of a
plain-float function of this module (its :meth:`~Strategy.one`'s own formula, which
``one`` calls) and its parameters. With numba (the ``fast`` extra) the continuous-time
engine then runs a pair of such strategies in a compiled loop
(:mod:`ddr_escape.sim._flow_kernels`); any other strategy (a class without one, a
subclass that overrides ``one`` or ``many``, a callable) is played through
:meth:`~Strategy.many`, as without numba.

The module is over 400 lines because each built-in strategy keeps its three forms (one play,
many plays, the plain-float function of its compiled twin) side by side in one place.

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
optimal    The optimal feedback of :func:`ddr_escape.solution.realistic_feedback`.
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

import functools
import math
from collections.abc import Callable
from typing import TYPE_CHECKING, ClassVar

import numpy as np

from ..model._constants import TWO_PI, wrap_pi, wrap_two_pi
from ..model._controls import check_dispersal, dispersal_surface
from ..model._frames import reduced_one, reduced_rows, wrap_angle
from ..model._validation import check_real_scalar
from ..solution import _scalar as _scalar
from ..solution._feedback import solution_controls
from ..solution._guess import game_constants
from ..solution._kernel import play_one as _play_one
from ..solution._kernel_outside import outside_heading_one
from ..solution._value import solve
from ._open_loop import ConstantPursuer, PiecewiseConstantEvader, PiecewiseConstantPursuer
from ._strategy import (
    CallableStrategy,
    EvaderStrategy,
    PursuerStrategy,
    Strategy,
    _Joint,
    as_strategy,
    builtin_names,
    evader_strategy,
    pursuer_strategy,
    resolve_strategy,
    summaries,
)

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

    from ..model._parameters import GameParameters as Game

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
    "chase_controls",
    "chase_reduced",
    "flee_controls",
    "builtin_names",
    "evader_strategy",
    "on_top_surface",
    "optimal_controls",
    "optimal_many",
    "pursuer_strategy",
    "resolve_strategy",
    "straight_controls",
    "straight_reduced",
    "summaries",
]

_ON_TOP = 1e-6  # of b: the centre this close to the robot is on top of it (flee, chase)

# The codes of the compiled twins (Strategy.kernel_form), one per plain-float function
# below; ddr_escape.sim._flow_kernels dispatches on them.
KERNEL_OPTIMAL, KERNEL_FLEE, KERNEL_STRAIGHT, KERNEL_CHASE, KERNEL_STATIONARY = range(5)


def _form(strategy: Strategy, cls: type, code: int, params: tuple[float, ...]):
    """``(code, params)`` if ``strategy``'s calls are ``cls``'s own, else None (a subclass
    that changes them is played through its ``many``)."""
    kind = type(strategy)
    if kind.one is not cls.one or kind.many is not cls.many:  # type: ignore[attr-defined]
        return None
    return code, tuple(float(v) for v in params)


@functools.lru_cache(maxsize=64)
def on_top_surface(radius: float) -> Callable:
    """The circle x² + y² = radius² (m) around the robot as a switching function.

    Inside it ``flee`` drives forward and ``chase`` runs along the robot's heading; the
    play can slide along it (the engine follows it by Filippov's rule). One function
    object per radius, so that a pair of strategies declares it once.
    """

    def surface(x: np.ndarray, y: np.ndarray):
        return x * x + y * y - radius * radius, 2.0 * x, 2.0 * y

    surface.kernel_form = (1, float(radius))  # type: ignore[attr-defined]
    return surface


# ---------------------------------------------------------------------------- optimal
def optimal_many(game: Game, states: np.ndarray, dispersal: str = "upper"):
    """Both players' optimal feedback at M realistic states, from one vectorised solve.

    Returns (controls (M, 4): u1, u2 in m/s, v_p = V_d^max in m/s, ψ_p = θ_e - v2 in
    [0, 2π) rad (eqs. 2, 13); the :class:`~ddr_escape.solution.Solution`;
    the reduced x, y in m).
    """
    x, y = reduced_rows(states)
    sol = solve(game, x, y, dispersal=dispersal)
    u1, u2, v1, v2 = solution_controls(game, sol, x, y)
    out = np.empty((states.shape[0], 4))
    out[:, 0], out[:, 1], out[:, 2] = u1, u2, v1
    out[:, 3] = wrap_angle(states[:, 4] - v2)
    rd = game.detection_radius
    with np.errstate(invalid="ignore", over="ignore"):
        beyond = np.flatnonzero(x * x + y * y > rd * rd)
    if beyond.size:  # (the stages of a step that leaves the disk: a few rows)
        _, rho, _, _ = game_constants(game)
        for i in beyond.tolist():
            psi = _outside_psi(game.half_axle, rd, rho, dispersal == "upper", float(x[i]),
                               float(y[i]), float(states[i, 4]))
            if psi == psi:
                out[i, 3] = psi
    return out, sol, x, y


def _outside_psi(b: float, rd: float, rho: float, upper: bool, x: float, y: float,
                 th: float) -> float:
    """The optimal pursuer's world heading ψ_p (rad, [0, 2π)) continued outside the disk
    at reduced (x, y), m, and θ_e, rad, or NaN
    (:func:`~ddr_escape.solution._kernel_outside.outside_heading_one`: where the game is over,
    the primary closed form continued past the circle, so that the stages of a step
    that leaves the disk read one smooth field; the strategies' only change to
    :func:`~ddr_escape.solution.realistic_feedback`, which is the feedback of the game).
    """
    px, py = outside_heading_one(x, y, b, rd, rho, upper)
    if math.isnan(px):
        return math.nan
    return wrap_two_pi(th - math.atan2(px, py))


def _continued_psi(psi: float, b: float, rd: float, rho: float, upper: bool, x: float,
                   y: float, th: float) -> float:
    """``psi``, the feedback's world heading at reduced (x, y), m, or outside the disk
    where it is defined its continuation :func:`_outside_psi` (rad)."""
    if x * x + y * y > rd * rd:
        out = _outside_psi(b, rd, rho, upper, x, y, th)
        if not math.isnan(out):
            return out
    return psi


def optimal_controls(vr: float, vd: float, b: float, rd: float, rho: float, s_c: float,
                     s_d: float, upper: float, table, xp: float, yp: float, xe: float,
                     ye: float, th: float) -> tuple[float, float, float, float]:
    """Both players' optimal (u1, u2, v_p, ψ_p) at one realistic state, in plain floats.

    ``_optimal_one``'s operations with the game given by its constants
    (:func:`~ddr_escape.solution._guess.game_constants`) and ``upper`` (1.0 for the
    "upper" dispersal choice, 0.0 for "lower"), for compiled loops; ``table`` the game's
    guess table or None.
    """
    x, y = reduced_one((xp, yp, xe, ye, th))
    play = _play_one(x, y, vr, vd, b, rd, rho, s_c, s_d, upper != 0.0, table)
    psi = _continued_psi(wrap_two_pi(th - play[5]), b, rd, rho, upper != 0.0, x, y, th)
    return play[2], play[3], play[4], psi


def _optimal_one(game: Game, state: ArrayLike, dispersal: str) -> tuple[float, ...]:
    """Both players' optimal (u1, u2, v_p, ψ_p) at one realistic state."""
    st = tuple(float(v) for v in state)
    x, y = reduced_one(st)
    play = _scalar.play_full(game, x, y, dispersal)
    rd = game.detection_radius
    psi = wrap_two_pi(st[4] - play.v2)
    if x * x + y * y > rd * rd:  # (game_constants only outside)
        psi = _continued_psi(psi, game.half_axle, rd, game_constants(game)[1],
                             dispersal == "upper", x, y, st[4])
    return play.u1, play.u2, play.v1, psi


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

    def kernel_form(self) -> tuple[int, tuple[float, ...]] | None:
        _, rho, s_c, s_d = game_constants(self.game)
        g = self.game
        return _form(self, _OptimalFeedback, KERNEL_OPTIMAL,
                     (g.evader_speed, g.pursuer_speed, g.half_axle, g.detection_radius,
                      rho, s_c, s_d, self.dispersal == "upper"))

    def joint(self, other: Strategy) -> _Joint | None:
        if (isinstance(other, _OptimalFeedback) and other.role != self.role
                and other.game == self.game and other.dispersal == self.dispersal):
            return _OptimalJoint(self.game, self.dispersal)
        return None


class OptimalEvader(_OptimalFeedback):
    """The evader's optimal feedback (u1, u2) in m/s (Secs. IV-V).

    Full-speed translation in the primary region, rotation in place in the
    rotation region; see :func:`ddr_escape.solution.realistic_feedback`.

    Parameters
    ----------
    game : Game
    dispersal : {"upper", "lower"}
        The choice on the dispersal surface y = 0 (see :func:`ddr_escape.solution.solve`).
    """

    role = "evader"
    key = "optimal"
    summary = "the paper's optimal feedback: rotate in place, then translate at full speed"
    _part = slice(0, 2)


class OptimalPursuer(_OptimalFeedback):
    """The pursuer's optimal feedback: speed V_d^max, world heading ψ_p = θ_e - v2 (eqs. 2, 13).

    Inside the disk it is :func:`ddr_escape.solution.realistic_feedback`'s. Outside (the
    game over), next to the usable part of the circle, it continues the primary region's
    closed form past the circle
    (:func:`~ddr_escape.solution._kernel_outside.outside_heading_one`) instead of heading at the
    robot, so that an integrator's trial step that leaves the disk reads one smooth field
    (its escape is found on the step's extension, inside); elsewhere outside it is the
    feedback's.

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


# ---------------------------------------------------------------------------- one play, floats
def flee_controls(vr: float, b: float, band: float, xp: float, yp: float, xe: float,
                  ye: float, th: float) -> tuple[float, float]:
    """:class:`FleeEvader`'s wheel speeds (m/s) at one realistic state, in plain floats."""
    dx, dy = xe - xp, ye - yp
    if dx * dx + dy * dy <= (_ON_TOP * b) ** 2:
        return vr, vr
    e = wrap_pi(math.atan2(dy, dx) - th)
    w = (vr / b) * min(max(e / band, -1.0), 1.0)
    v = vr - b * abs(w)
    return v - b * w, v + b * w


def straight_controls(vr: float, xp: float, yp: float, xe: float, ye: float,
                      th: float) -> tuple[float, float]:
    """:class:`StraightEvader`'s wheel speeds (m/s) at one realistic state, in plain floats."""
    _, y = reduced_one((xp, yp, xe, ye, th))
    return straight_reduced(vr, y)


def straight_reduced(vr: float, y: float) -> tuple[float, float]:
    """:func:`straight_controls` at the reduced ordinate y (m) of the state (eq. 2)."""
    u = -vr if y > 0 else vr
    return u, u


def chase_controls(vd: float, b: float, xp: float, yp: float, xe: float, ye: float,
                   th: float) -> tuple[float, float]:
    """:class:`ChasePursuer`'s (speed m/s, heading rad) at one realistic state, in floats."""
    dx, dy = xe - xp, ye - yp
    if dx * dx + dy * dy <= (_ON_TOP * b) ** 2:
        return vd, wrap_two_pi(th)
    return vd, wrap_two_pi(math.atan2(dy, dx))


def chase_reduced(vd: float, b: float, x: float, y: float,
                  th: float) -> tuple[float, float, float, float]:
    """:func:`chase_controls` at the reduced state (x, y) (m) and heading θ_e (rad), with the
    pursuer's heading also as the unit vector (p_x, p_y) of the reduced frame.

    The centre runs toward the robot, along -(x, y)/|(x, y)| in the reduced frame; on top
    of it (|(x, y)| <= 1e-6 b, inside the declared circle of ``ChasePursuer.surfaces``)
    along the robot's heading, (0, 1). Returns (speed m/s, world heading ψ_p rad, p_x,
    p_y), ψ_p = θ_e - atan2(p_x, p_y) (the reduced frame's angles are clockwise from the
    heading): the same rule as :func:`chase_controls`, to rounding.
    """
    r2 = x * x + y * y
    if r2 <= (_ON_TOP * b) ** 2:
        return vd, wrap_two_pi(th), 0.0, 1.0
    r = math.sqrt(r2)
    return vd, wrap_two_pi(th - math.atan2(-x, -y)), -x / r, -y / r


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
    1e-6 b: where "away" is all but rounding) it drives forward. This is a feedback: it
    re-aims at the centre all the time, unlike the open-loop path of
    :func:`ddr_escape.analysis.flee_time` (docs/paper-notes.md).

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

    def surfaces(self) -> tuple[Callable, ...]:
        return (on_top_surface(_ON_TOP * self.game.half_axle),)

    def one(self, t: float, state: ArrayLike) -> tuple[float, float]:
        xp, yp, xe, ye, th = (float(v) for v in state)
        return flee_controls(self.game.evader_speed, self.game.half_axle, self.band,
                             xp, yp, xe, ye, th)

    def kernel_form(self) -> tuple[int, tuple[float, ...]] | None:
        return _form(self, FleeEvader, KERNEL_FLEE,
                     (self.game.evader_speed, self.game.half_axle, self.band))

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
        xp, yp, xe, ye, th = (float(v) for v in state)
        return straight_controls(self.game.evader_speed, xp, yp, xe, ye, th)

    def kernel_form(self) -> tuple[int, tuple[float, ...]] | None:
        return _form(self, StraightEvader, KERNEL_STRAIGHT, (self.game.evader_speed,))

    def many(self, t: float, states: np.ndarray) -> np.ndarray:
        u = np.where(reduced_rows(states)[1] > 0, -self.game.evader_speed,
                     self.game.evader_speed)
        return np.column_stack([u, u])


# ---------------------------------------------------------------------------- pursuers
class ChasePursuer(Strategy):
    """Full speed V_d^max straight at the robot (pure pursuit).

    On top of the robot (within 1e-6 b, as :class:`FleeEvader` counts it), where the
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

    def surfaces(self) -> tuple[Callable, ...]:
        return (on_top_surface(_ON_TOP * self.game.half_axle),)

    def one(self, t: float, state: ArrayLike) -> tuple[float, float]:
        xp, yp, xe, ye, th = (float(v) for v in state)
        return chase_controls(self.game.pursuer_speed, self.game.half_axle,
                              xp, yp, xe, ye, th)

    def kernel_form(self) -> tuple[int, tuple[float, ...]] | None:
        return _form(self, ChasePursuer, KERNEL_CHASE,
                     (self.game.pursuer_speed, self.game.half_axle))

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

    def kernel_form(self) -> tuple[int, tuple[float, ...]] | None:
        return _form(self, StationaryPursuer, KERNEL_STATIONARY, ())

    def many(self, t: float, states: np.ndarray) -> np.ndarray:
        return np.zeros((states.shape[0], 2))


EVADER_STRATEGIES: tuple[str, ...] = builtin_names("evader")
"""Names of the package's built-in evader strategies (:func:`evader_strategy`)."""
PURSUER_STRATEGIES: tuple[str, ...] = builtin_names("pursuer")
"""Names of the package's built-in pursuer strategies (:func:`pursuer_strategy`)."""
