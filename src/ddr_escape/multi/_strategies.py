"""Strategies for the several-regions play (:mod:`ddr_escape.multi._simulator`).

The world state is the robot's pose ``robot = (x_e, y_e, θ_e)`` (m, m, rad,
θ_e counter-clockwise from world x, eq. 1) and the centres ``centres`` of shape
(N, 2), m.

* An **evader** strategy is ``evader(t, robot, centres) -> (u1, u2)`` (wheel
  speeds, m/s) or ``(u1, u2, hold)``: hold these controls at most ``hold`` s.
* A **region** strategy, one per region, is the single-region signature of
  :mod:`ddr_escape.sim._strategies`: ``region(t, (x_p, y_p, x_e, y_e, θ_e)) ->
  (speed, heading)`` (m/s, rad counter-clockwise from world x), so the library's
  single-region strategies work as they are.
* A **joint** region strategy is ``joint(t, robot, centres) -> (N, 2)`` array of
  (speed, heading) rows.

Built-in names: evaders :data:`EVADERS`, regions :data:`PURSUERS` (docs/multi.md).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from ..model._frames import realistic_to_reduced
from ..sim._strategies import ChasePursuer, OptimalPursuer, StationaryPursuer
from ..solution._value import solve
from ._bounds import open_loop_plan

__all__ = [
    "EVADERS",
    "PURSUERS",
    "GuardExitPursuers",
    "HJIGradientPursuers",
    "HJIGreedyEvader",
    "IndependentPursuers",
    "ReplannedPlanEvader",
    "StraightEvader",
    "evader_strategy",
    "pursuer_strategy",
    "reduced_centres",
]

EVADERS: tuple[str, ...] = ("plan", "straight")
"""Built-in evader names: the upper bound's plan replanned every period; drive straight."""
PURSUERS: tuple[str, ...] = ("independent", "guard", "chase", "stationary")
"""Built-in region names: each its single-region optimum; the cooperative "guard the
exit" heuristic; full speed at the robot; still."""


def reduced_centres(robot: np.ndarray, centres: np.ndarray) -> np.ndarray:
    """The centres in the robot's frame of eq. (2), shape (N, 2), m."""
    x, y = realistic_to_reduced(centres[:, 0], centres[:, 1], robot[0], robot[1], robot[2])
    return np.stack([x, y], axis=-1)


class ReplannedPlanEvader:
    """The upper bound's open-loop plan, replanned at every control period.

    At every call it computes the best plan "turn in place by α, then drive
    straight" from the current state
    (:meth:`~ddr_escape.multi.MultiGame.plan`) and keeps the rest
    of its previous plan if that is better, so its guaranteed escape time never
    grows: the play ends by the upper bound of the start state whatever the regions
    do (docs/multi.md). While turning it returns the time left of the turn as the
    hold, so that the turn ends exactly.
    """

    name = "plan"

    def __init__(self, game: Any) -> None:
        self.game = game
        self._previous: tuple[float, ...] | None = None  # t0, T, turn, direction, θ0

    def _continuation(self, t: float, robot: np.ndarray) -> tuple[float, float, float] | None:
        """The previous plan's time left, turn left and direction, in the current frame."""
        if self._previous is None:
            return None
        t0, T, turn, direction, theta0 = self._previous
        # heading turned so far (clockwise): θ0 - θ
        done = theta0 - robot[2]
        left = turn - done if abs(turn) > 0 else 0.0
        if abs(turn) > 0 and (left * turn < 0 or abs(left) < 1e-15):
            left = 0.0
        return T - (t - t0), left, direction

    def __call__(self, t: float, robot: np.ndarray, centres: np.ndarray):
        vr, b = self.game.evader_speed, self.game.half_axle
        plan = open_loop_plan(self.game, reduced_centres(robot, centres)[None])
        T, turn, direction = float(plan.time[0]), float(plan.turn[0]), int(plan.direction[0])
        old = self._continuation(t, robot)
        if old is not None and old[0] < T and old[2] != 0:
            T, turn, direction = old
        self._previous = (t, T, turn, direction, float(robot[2]))
        if direction == 0:  # already outside every region: drive on
            return vr, vr
        if abs(turn) * b / vr > 1e-12:
            w = -math.copysign(vr, turn)  # clockwise turn: u1 = +V_r, u2 = -V_r
            return -w, w, abs(turn) * b / vr
        return direction * vr, direction * vr


class StraightEvader:
    """Drive along the initial heading at full speed, away from the nearest centre at t = 0.

    Backward if the nearest centre is ahead of the robot at the first call
    (reduced y > 0), forward otherwise; it never turns.
    """

    name = "straight"

    def __init__(self, game: Any) -> None:
        self.game = game
        self._speed: float | None = None

    def __call__(self, t: float, robot: np.ndarray, centres: np.ndarray):
        if self._speed is None:
            p = reduced_centres(robot, centres)
            nearest = int(np.argmin(np.hypot(p[:, 0], p[:, 1])))
            self._speed = -self.game.evader_speed if p[nearest, 1] > 0 else self.game.evader_speed
        return self._speed, self._speed


class IndependentPursuers:
    """Every region plays its single-region optimal feedback, ignoring the others."""

    name = "independent"

    def __init__(self, game: Any) -> None:
        self.members = [OptimalPursuer(g) for g in game.games]

    def __call__(self, t: float, robot: np.ndarray, centres: np.ndarray) -> np.ndarray:
        return np.array(
            [m(t, (c[0], c[1], *robot)) for m, c in zip(self.members, centres, strict=True)]
        )


class GuardExitPursuers:
    """A cooperative heuristic: the leader holds, the others guard where it loses the robot.

    The *leader* is the region with the largest single-region value V_i(p_i); it
    plays its single-region optimum, which keeps the robot until V_i whatever the
    robot does. Its optimal play predicts where the robot leaves it: after the
    rotation in place, a straight run of V_r times the translation time along the
    final heading. Every other region heads at full speed for that exit point, so
    that the robot, once out of the leader, is still inside a helper. A helper
    that reaches the point waits there.
    """

    name = "guard"

    def __init__(self, game: Any) -> None:
        self.game = game
        self.members = [OptimalPursuer(g) for g in game.games]

    def exit_point(self, leader: int, robot: np.ndarray, centre: np.ndarray) -> np.ndarray:
        """Where the robot leaves the leader under its optimal play, world m."""
        g = self.game.games[leader]
        x, y = realistic_to_reduced(centre[0], centre[1], robot[0], robot[1], robot[2])
        sol = solve(g, x, y)
        theta = robot[2] + float(sol.rotation_rate) * float(sol.rotation_time)
        s = float(sol.terminal_angle)
        sign = -1.0 if math.cos(s) > 0 else 1.0  # backward when cos s > 0 (eq. 18)
        run = sign * g.evader_speed * float(sol.translation_time)
        return robot[:2] + run * np.array([math.cos(theta), math.sin(theta)])

    def __call__(self, t: float, robot: np.ndarray, centres: np.ndarray) -> np.ndarray:
        p = reduced_centres(robot, centres)
        values = [float(solve(g, p[i, 0], p[i, 1]).value) for i, g in enumerate(self.game.games)]
        leader = int(np.argmax(values))
        out = np.zeros((len(centres), 2))
        out[leader] = self.members[leader](t, (centres[leader, 0], centres[leader, 1], *robot))
        if values[leader] <= 0:
            return np.array(
                [m(t, (c[0], c[1], *robot)) for m, c in zip(self.members, centres, strict=True)]
            )
        target = self.exit_point(leader, robot, centres[leader])
        for i, c in enumerate(centres):
            if i == leader:
                continue
            d = target - c
            dist = math.hypot(d[0], d[1])
            speed = self.game.speeds[i] if dist > 1e-12 else 0.0
            out[i] = (speed, math.atan2(d[1], d[0]) if dist > 1e-12 else 0.0)
        return out


def _world_heading(robot: np.ndarray, a: float, b: float) -> float:
    """World heading (rad, ccw from x) of a reduced-frame direction (a right, b ahead)."""
    s, c = math.sin(robot[2]), math.cos(robot[2])
    return math.atan2(-a * c + b * s, a * s + b * c)


class HJIGradientPursuers:
    """Both regions (N = 2) move along ∇_{p_i} V of the numerical solution at full speed.

    The disturbance that maximises ∇V·f (:mod:`ddr_escape.multi._hji`): region i's
    velocity in the robot's frame is V_i ∇_{p_i}V / |∇_{p_i}V|, jointly optimal for
    the interpolated cooperative value ``hji`` (:class:`~ddr_escape.multi._hji.HJIValue`).
    """

    name = "hji"

    def __init__(self, game: Any, hji: Any) -> None:
        self.game, self.hji = game, hji

    def __call__(self, t: float, robot: np.ndarray, centres: np.ndarray) -> np.ndarray:
        grad = self.hji.gradient(reduced_centres(robot, centres)[None])[0]
        out = np.zeros((2, 2))
        for i in range(2):
            gx, gy = grad[i]
            if math.hypot(gx, gy) > 0:
                out[i] = (self.game.speeds[i], _world_heading(robot, gx, gy))
        return out


class HJIGreedyEvader:
    """The robot picks the wheel-speed vertex that minimises ∇V·f (N = 2, numerical value).

    f is eq. (3) for both centres; the minimum over the box [-V_r, V_r]² is at a
    vertex (the dynamics are affine in the controls).
    """

    name = "hji"

    def __init__(self, game: Any, hji: Any) -> None:
        self.game, self.hji = game, hji

    def __call__(self, t: float, robot: np.ndarray, centres: np.ndarray):
        p = reduced_centres(robot, centres)
        grad = self.hji.gradient(p[None])[0]
        vr, b = self.game.evader_speed, self.game.half_axle
        best, choice = math.inf, (vr, vr)
        for u1, u2 in ((vr, vr), (-vr, -vr), (vr, -vr), (-vr, vr)):
            w, v = (u2 - u1) / (2 * b), (u1 + u2) / 2
            rate = sum(
                gx * w * y + gy * (-w * x - v) for (gx, gy), (x, y) in zip(grad, p, strict=True)
            )
            if rate < best:
                best, choice = rate, (u1, u2)
        return choice


class _PerRegion:
    """Joint strategy from one single-region strategy per region."""

    def __init__(self, members: list[Callable]) -> None:
        self.members = members
        self.name = "+".join(getattr(m, "name", type(m).__name__) for m in members)

    def __call__(self, t: float, robot: np.ndarray, centres: np.ndarray) -> np.ndarray:
        return np.array(
            [m(t, (c[0], c[1], *robot)) for m, c in zip(self.members, centres, strict=True)],
            dtype=float,
        )


def evader_strategy(game: Any, name: str) -> Callable:
    """The built-in evader ``name`` (:data:`EVADERS`)."""
    makers = {"plan": ReplannedPlanEvader, "straight": StraightEvader}
    if name not in makers:
        raise ValueError(f"evader must be one of {', '.join(EVADERS)} or a callable, got {name!r}")
    return makers[name](game)


def _single(game: Any, i: int, name: str) -> Callable:
    makers = {"independent": OptimalPursuer, "optimal": OptimalPursuer, "chase": ChasePursuer}
    if name == "stationary":
        return StationaryPursuer()
    if name not in makers:
        raise ValueError(
            f"pursuers[{i}] must be one of independent, chase, stationary or a callable, "
            f"got {name!r}"
        )
    return makers[name](game.games[i])


def pursuer_strategy(game: Any, spec: object) -> Callable:
    """A joint region strategy from a name, a callable or one name/callable per region.

    Parameters
    ----------
    game : MultiGame
    spec : str, callable, or sequence of N (str or callable)
        A name of :data:`PURSUERS` (every region, or the joint "guard"); a joint
        callable ``(t, robot, centres) -> (N, 2)``; or one single-region strategy
        per region (names "independent", "chase", "stationary" or callables
        ``(t, (x_p, y_p, x_e, y_e, θ_e)) -> (speed, heading)``).
    """
    n = game.n_regions
    if isinstance(spec, str):
        if spec == "independent":
            return IndependentPursuers(game)
        if spec == "guard":
            return GuardExitPursuers(game)
        if spec in ("chase", "stationary"):
            return _PerRegion([_single(game, i, spec) for i in range(n)])
        raise ValueError(
            f"pursuers must be one of {', '.join(PURSUERS)}, a callable or a sequence of "
            f"{n}, got {spec!r}"
        )
    if callable(spec):
        return spec
    try:
        items = list(spec)  # type: ignore[call-overload]
    except TypeError:
        raise ValueError(
            f"pursuers must be a name, a callable or a sequence, got {spec!r}"
        ) from None
    if len(items) != n:
        raise ValueError(f"pursuers must hold one strategy per region ({n}), got {len(items)}")
    members = [m if callable(m) else _single(game, i, m) for i, m in enumerate(items)]
    return _PerRegion(members)
