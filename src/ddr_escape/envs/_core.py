"""The engine under every environment: one play, stepped exactly, with the optimum at hand.

:class:`Play` holds one realistic state ``(x_p, y_p, x_e, y_e, θ_e)`` (m, m, m, m,
rad, eq. 1) as Python floats, steps it with the scalar exact step of
:mod:`ddr_escape.sim._arcs` (controls held for the period, closed-form arcs, the
escape located inside the step) and keeps the optimal play at the current state
(:func:`optimal_at`: value, region, both players' optimal controls), which the
``info`` dict reads. Against the optimal opponent a step is the opponent's reply to the
learner's held control (:meth:`Play.reply`: the certified one-period reply of
:mod:`._period_reply` to held wheels, the continuous-time reply of :mod:`._reply` to a held
pursuer velocity), so that the regret is never negative. The rest is plain ``math``:
the hot path of :class:`ddr_escape.envs.EscapeEnv` and :func:`ddr_escape.envs.parallel_env`.

**Actions** (both in [-1, 1]²):

* evader: (a_1, a_2) -> wheel speeds (u1, u2) = V_r^max (a_1, a_2), m/s;
* pursuer: (a_x, a_y) -> the region's velocity V_d^max (a_x, a_y) in the robot's
  body frame at the sampling instant (reduced axes of eq. 2: x to the robot's
  right, y along its heading), its norm clipped to V_d^max. The world heading
  ψ_p = θ_e - atan2(a_x, a_y) is then held for the period (v1 = speed,
  v2 = atan2(a_x, a_y) in the paper's notation).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np

from ..model._constants import TWO_PI
from ..model._policy import EPS
from ..sim._arcs import step_one
from ..sim._strategies import resolve_strategy
from ..solution import _scalar as scalar
from . import _period_reply as period_reply
from ._reply import reply_many

if TYPE_CHECKING:
    from ..model._parameters import GameParameters as Game

__all__ = [
    "HELD_OPTIMAL",
    "REGIONS",
    "Play",
    "evader_action",
    "optimal_at",
    "pursuer_action",
    "reduced_of",
    "resolve_opponent",
    "world_of_reduced",
]

HELD_OPTIMAL = "held-optimal"
"""The opponent that samples its optimal feedback at each step and holds it for the period
(the 0.2 opponent): the learner can gain from the hold, so its regret is not bounded."""
REGIONS: tuple[str, ...] = ("escaped", "primary", "rotation", "transition", "dispersal")
"""Region names of ``info["region"]``, indexed as :class:`ddr_escape.solution.Region`."""


def reduced_of(state: tuple[float, ...]) -> tuple[float, float]:
    """Reduced (x, y), m, of a realistic state (eq. 2)."""
    dx, dy = state[0] - state[2], state[1] - state[3]
    s, c = math.sin(state[4]), math.cos(state[4])
    return dx * s - dy * c, dx * c + dy * s


def world_of_reduced(x: float, y: float, theta: float) -> tuple[float, float, float, float, float]:
    """The realistic state: robot at the origin heading ``theta`` (rad), reduced state (x, y)."""
    s, c = math.sin(theta), math.cos(theta)
    return (x * s + y * c, -x * c + y * s, 0.0, 0.0, theta)


def optimal_at(
    game: Game, x: float, y: float, dispersal: str = "upper"
) -> tuple[float, int, float, float, float, float]:
    """Value, region and both players' optimal controls at one reduced state, in one solve.

    Returns
    -------
    value : float
        V(x, y), s (0 where the game is over).
    region : int
        Index into :data:`REGIONS` (as :class:`ddr_escape.solution.Region`);
        the measure-zero primary side of the transition surface counts as primary.
    u1, u2, v1, v2 : float
        As :func:`ddr_escape.feedback` (m/s, m/s, m/s, rad), which
        the tests check this against.
    """
    return scalar.play_at(game, x, y, dispersal)


def check_actions(actions: object, shape: tuple[int, ...], what: str) -> np.ndarray:
    """``actions`` as a float array of exactly ``shape``: real and finite, or a ValueError.

    No reshape (a (2, 1) action for shape (2,) is refused), no complex, no bool, no
    string; integers are accepted as reals.
    """
    rule = f"{what} must be a real, finite array of shape {shape}"
    if type(actions) is np.ndarray and actions.dtype.kind == "f":
        arr = actions  # the common case, without a copy
    else:
        try:
            arr = np.asarray(actions)
        except (TypeError, ValueError) as exc:  # ragged sequences
            raise ValueError(f"{rule}, got {actions!r}") from exc
        if arr.dtype.kind not in "iuf":
            raise ValueError(f"{rule}, got dtype {arr.dtype} ({actions!r})")
    if arr.shape != shape:
        raise ValueError(f"{rule}, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{rule}, got non-finite values {actions!r}")
    return arr.astype(float, copy=False)


def _finite_pair(action: object, what: str) -> tuple[float, float]:
    a, b = check_actions(action, (2,), what).tolist()
    return a, b


def evader_action(game: Game, action: object) -> tuple[float, float]:
    """Wheel speeds (u1, u2), m/s, of an evader action in [-1, 1]² (clipped)."""
    a, b = _finite_pair(action, "the evader's action")
    vr = game.evader_speed
    return vr * min(max(a, -1.0), 1.0), vr * min(max(b, -1.0), 1.0)


def pursuer_action(game: Game, action: object, theta_e: float) -> tuple[float, float]:
    """Speed v_p (m/s) and world heading ψ_p (rad) of a pursuer action (module docstring)."""
    ax, ay = _finite_pair(action, "the pursuer's action")
    ax, ay = min(max(ax, -1.0), 1.0), min(max(ay, -1.0), 1.0)
    norm = math.hypot(ax, ay)
    if norm == 0.0:
        return 0.0, 0.0
    return game.pursuer_speed * min(norm, 1.0), (theta_e - math.atan2(ax, ay)) % TWO_PI


def resolve_opponent(game: Game, role: str, spec: object, dispersal: str) -> Callable | None:
    """None for the optimal opponent (read from the cached solve), else a strategy callable.

    ``role`` is the opponent's role ("evader" or "pursuer"); ``spec`` "optimal" (the
    reply of :meth:`Play.reply`), :data:`HELD_OPTIMAL` (the optimal feedback
    sampled and held), a name of :mod:`ddr_escape.sim._strategies` or a callable
    ``(t, state) -> pair``.
    """
    if spec == "optimal":
        return None
    if spec == HELD_OPTIMAL:
        return resolve_strategy(game, "optimal", role, dispersal, what="opponent")
    return resolve_strategy(game, spec, role, dispersal, what="opponent")


class Play:
    """One play: the state, the clock, and the optimal play at the current state.

    Parameters
    ----------
    game : Game
    control_period : float
        T, s: each step holds the controls for T (or less, at the horizon).
    max_time : float
        The horizon, s.
    dispersal : {"upper", "lower"}
        The optimal players' choice on the dispersal surface.
    """

    def __init__(self, game: Game, control_period: float, max_time: float,
                 dispersal: str = "upper") -> None:
        self.game = game
        self.period = control_period
        self.max_time = max_time
        self.dispersal = dispersal
        self.state: tuple[float, ...] = (0.0, 0.0, 0.0, 0.0, 0.0)
        self.time = 0.0
        self.optimal_time = math.nan
        self.escaped = False
        self.opt: tuple = (math.nan, 0, 0.0, 0.0, 0.0, 0.0)
        self.held: tuple[float, float] | None = None  # the optimal pursuer's world direction
        # the reduced state in the frame of the one-period reply that made it (its end
        # frame's sin and cos are a few ulps from libm's: _period_kernel.arc_frame), so that
        # the observation and the info are the vector environment's; None: from the state
        self._xy: tuple[float, float] | None = None

    def start(self, state: tuple[float, ...]) -> None:
        """Begin a play at a realistic state, which must have V > 0."""
        self.state = tuple(float(v) for v in state)
        self.time = 0.0
        self.escaped = False
        self.held = None
        self._xy = None
        self._solve()
        if not self.opt[0] > 0.0:
            raise ValueError(
                "the initial state must be inside the detection region and not on the usable "
                f"part of its circle (V > 0), got {state!r}"
            )
        self.optimal_time = self.opt[0]

    def _solve(self) -> None:
        x, y = self.reduced
        self.opt = optimal_at(self.game, x, y, self.dispersal)

    @property
    def reduced(self) -> tuple[float, float]:
        """The reduced state (x, y), m (after a one-period reply, in its end frame)."""
        return reduced_of(self.state) if self._xy is None else self._xy

    @property
    def optimal_controls(self) -> tuple[float, float, float, float]:
        """Optimal (u1, u2, v_p, ψ_p) now: m/s, m/s, m/s, world heading in rad."""
        _, _, u1, u2, v1, v2 = self.opt
        return u1, u2, v1, (self.state[4] - v2) % TWO_PI

    def optimal_action(self, role: str) -> tuple[float, float]:
        """The optimal action of ``role`` now, in the action space's units."""
        _, _, u1, u2, _, v2 = self.opt
        if role == "evader":
            vr = self.game.evader_speed
            return u1 / vr, u2 / vr
        if self.game.pursuer_speed == 0.0:
            return 0.0, 0.0
        return math.sin(v2), math.cos(v2)

    def info(self, role: str, done: bool) -> dict[str, Any]:
        """The ``info`` of ``role``'s agent now (:class:`~ddr_escape.envs.EscapeEnv`'s Notes):
        V at the start and now (s), the region's name, the optimal action, the clock (s) and,
        when the episode is ``done``, the escape time and the regret (s, NaN if truncated)."""
        info = {
            "optimal_time": self.optimal_time,
            "value": self.opt[0],
            "region": REGIONS[self.opt[1]],
            "optimal_action": np.array(self.optimal_action(role)),
            "time": self.time,
        }
        if done:
            escape = self.time if self.escaped else math.nan
            info["escape_time"] = escape
            info["regret"] = escape - self.optimal_time
        return info

    def advance(self, u1: float, u2: float, vp: float, psi: float) -> tuple[float, bool, bool]:
        """Hold the controls for one period: returns (elapsed s, terminated, truncated)."""
        duration = min(self.period, self.max_time - self.time)
        self.state, elapsed, hit = step_one(self.game, self.state, (u1, u2, vp, psi), duration)
        self.held = None
        self._xy = None
        return self._moved(elapsed, hit)

    def reply(self, role: str, held: tuple[float, float]) -> tuple[float, bool, bool]:
        """One period of ``role``'s held control against the optimal opponent: returns
        (elapsed s, terminated, truncated).

        Held wheels meet the optimal pursuer's certified one-period reply
        (:func:`._period_reply.reply_single`, the vector environment's rule); a held pursuer
        velocity meets the optimal evader's continuous feedback (:func:`._reply.reply_many`
        on one row, whose local error, 1e-12 r_d, is ten times below the play engine's).
        """
        duration = min(self.period, self.max_time - self.time)
        if role == "evader":
            if self.held is None:  # the optimal pursuer's world direction now
                psi = self.state[4] - self.opt[5]
                self.held = (math.cos(psi), math.sin(psi))
            self.state, elapsed, hit, direction, self._xy = period_reply.reply_single(
                self.game, self.state, held, duration, self.held, self.opt[0], self.time,
                self.optimal_time, self.dispersal)
            out = self._moved(elapsed, hit)
            self.held = direction  # the reply's, at the new state (None: from the solve)
            return out
        new, elapsed, hit = reply_many(self.game, np.array([self.state]), np.array([held]),
                                       role, np.array([duration]), self.dispersal)
        self.state = tuple(new[0].tolist())
        self._xy = None
        return self._moved(float(elapsed[0]), bool(hit[0]))

    def _moved(self, elapsed: float, hit: bool) -> tuple[float, bool, bool]:
        self.time += elapsed
        self.escaped = hit
        self._solve()
        if hit:  # the game is over, whatever the rounding of the state on the circle
            self.opt = (0.0, 0, *self.opt[2:])
        truncated = not hit and self.time >= self.max_time * (1.0 - 4 * EPS)
        return elapsed, hit, truncated
