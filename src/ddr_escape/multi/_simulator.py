"""Closed-loop plays of one robot against N regions, on the play engine's rules.

Every control period (or earlier, when the evader asks for a shorter hold) the
strategies are asked for their controls, which are clipped by the one rule
(:func:`ddr_escape.model._controls.clip_one`) and held. In between, the motion is the
engine's exact arc (:mod:`ddr_escape.sim._arcs`): the robot on one circular arc shared
by every region, each centre on its own straight line at its own speed. The robot
escapes at the first time from which it is outside every region at once, found exactly
from each disk's own exit by the engine's rule (:mod:`ddr_escape.multi._union`): regions
may let the robot go and take it back, and a window between two regions, however
short, is an escape. With one region a play is the engine's sampled play
(:func:`ddr_escape.sim.simulate` with the same strategies and period).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..model._frames import reduced_to_realistic
from ..model._policy import MAX_PLAY_STEPS
from ..model._validation import as_real_array, check_real_scalar
from ..sim._arcs import propagate_one
from ._strategies import evader_strategy, pursuer_strategy, reduced_centres
from ._union import held_controls, inside, region_states, union_exit

__all__ = ["MultiPlay", "initial_world_state", "play"]

_INNER = 8  # samples recorded inside each segment, its end included


@dataclass(frozen=True)
class MultiPlay:
    """What happened in a play.

    Attributes
    ----------
    escape_time : float
        First time the robot is outside every region, s; NaN if it was not by
        ``max_time``.
    times : ndarray, shape (M,)
        Sample times, s (every segment end plus 8 points inside each).
    robot : ndarray, shape (M, 3)
        (x_e, y_e, θ_e), m, m, rad.
    centres : ndarray, shape (M, N, 2)
        World positions of the centres, m.
    evader, pursuers : str
        Strategy names.
    extra : dict
        ``segments``: the number of control segments.
    """

    escape_time: float
    times: np.ndarray
    robot: np.ndarray
    centres: np.ndarray
    evader: str
    pursuers: str
    extra: dict = field(default_factory=dict)

    @property
    def escaped(self) -> bool:
        """Whether the robot escaped within the horizon."""
        return not math.isnan(self.escape_time)

    def __repr__(self) -> str:
        """One line, as :class:`~ddr_escape.sim.SimulationResult`'s: no arrays."""
        end = "no escape" if not self.escaped else f"escape_time={self.escape_time:.6g} s"
        regions = self.centres.shape[1] if self.centres.ndim == 3 else 0
        segments = self.extra.get("segments")
        seg = "" if segments is None else f", {segments} segments"
        return (f"MultiPlay({self.evader} vs {self.pursuers}, {end}, {self.times.size} samples, "
                f"{regions} regions{seg})")


def initial_world_state(centres: Any) -> tuple[np.ndarray, np.ndarray]:
    """Robot pose (0, 0, π/2) and the world centres of reduced ``centres`` (N, 2), m."""
    c = as_real_array("centres", centres)
    if c.ndim != 2 or c.shape[1] != 2:
        raise ValueError(f"centres must have shape (N, 2), got {c.shape}")
    robot = np.array([0.0, 0.0, 0.5 * math.pi])
    xp, yp = reduced_to_realistic(c[:, 0], c[:, 1], 0.0, 0.0, 0.5 * math.pi)
    return robot, np.stack([xp, yp], axis=-1)


def _samples(games, states, controls, dt: float) -> list[list[tuple[float, ...]]]:
    """The regions' realistic states at ``_INNER`` times evenly spaced in (0, ``dt``] s.

    The engine's exact arcs (:func:`ddr_escape.sim._arcs.propagate_one`): the robot's arc is
    the same in every region's state.
    """
    rows = list(zip(games, states, controls, strict=True))
    return [[propagate_one(g, s, c, dt * k / _INNER) for g, s, c in rows]
            for k in range(1, _INNER + 1)]


def play(
    game: Any,
    centres: Any,
    *,
    evader: object = "plan",
    pursuers: object = "independent",
    control_period: float = 0.05,
    max_time: float | None = None,
    robot: Any = None,
) -> MultiPlay:
    """Play the several-regions game from a reduced state and return what happened.

    Parameters
    ----------
    game : MultiGame
    centres : array_like, shape (N, 2)
        Reduced positions of the centres at t = 0 (robot at the origin heading
        +y), m; or world positions when ``robot`` is given.
    evader : str or callable
        A name of :data:`~ddr_escape.multi.EVADERS` or
        ``evader(t, robot, centres) -> (u1, u2[, hold])``.
    pursuers : str, callable or sequence
        See :func:`~ddr_escape.multi._strategies.pursuer_strategy`.
    control_period : float
        Sample-and-hold period, s (> 0).
    max_time : float, optional
        Horizon, s (> 0, at most ``MAX_PLAY_STEPS`` control periods); default 3 x the
        upper bound + 10 b / V_r.
    robot : array_like, shape (3,), optional
        World pose (x_e, y_e, θ_e); then ``centres`` are world positions.

    Returns
    -------
    MultiPlay

    Raises
    ------
    ValueError
        On a bad argument (named), a strategy returning non-finite controls, or a play
        over its work limits (``MAX_PLAY_STEPS``, ``MAX_UNION_ROUNDS`` of
        :mod:`ddr_escape.model._policy`).
    """
    period = check_real_scalar("control_period", control_period)
    if period <= 0:
        raise ValueError(f"control_period must be > 0, got {period!r}")
    if robot is None:
        reduced = game.check_centres(centres)
        if reduced.ndim != 2:
            raise ValueError(f"centres must have shape ({game.n_regions}, 2), got {reduced.shape}")
        pose, world = initial_world_state(reduced)
    else:
        pose = as_real_array("robot", robot).reshape(-1)
        if pose.shape != (3,):
            raise ValueError(f"robot must be (x_e, y_e, theta_e), got shape {pose.shape}")
        world = game.check_centres(centres).copy()
        reduced = reduced_centres(pose, world)
    if not (np.all(np.isfinite(pose)) and np.all(np.isfinite(world))):
        raise ValueError("centres and robot must be finite")
    if max_time is None:
        upper = float(game.plan(reduced[None]).time[0])
        max_time = 3.0 * upper + 10.0 * game.half_axle / game.evader_speed
    max_time = check_real_scalar("max_time", max_time)
    if max_time <= 0:
        raise ValueError(f"max_time must be > 0, got {max_time!r}")
    if max_time > MAX_PLAY_STEPS * period:
        raise ValueError(
            f"max_time / control_period must be at most {MAX_PLAY_STEPS} "
            f"(ddr_escape.model._policy.MAX_PLAY_STEPS), got {max_time!r} / {period!r}")
    ev = evader_strategy(game, evader) if isinstance(evader, str) else evader
    if not callable(ev):
        raise ValueError(f"evader must be a name or a callable, got {evader!r}")
    pu = pursuer_strategy(game, pursuers)

    games = game.games
    t = 0.0
    times, robots, cents = [0.0], [pose.copy()], [world.copy()]
    escape = 0.0 if not any(inside(games, region_states(pose, world))) else math.nan
    segments = 0
    while math.isnan(escape) and t < max_time:
        if segments >= 2 * MAX_PLAY_STEPS:  # a work limit: holds far shorter than the period
            raise ValueError(
                f"the play needs more than {2 * MAX_PLAY_STEPS} segments: the evader's holds "
                "are too short (ddr_escape.model._policy.MAX_PLAY_STEPS)")
        u = ev(t, pose.copy(), world.copy())
        hold = period
        if len(u) == 3:
            hold = min(period, float(u[2])) if u[2] > 0 else period
        regions = np.asarray(pu(t, pose.copy(), world.copy()), dtype=float)
        controls = held_controls(games, u[:2], regions.reshape(game.n_regions, 2))
        states = region_states(pose, world)
        dt = min(hold, max_time - t)
        hit = union_exit(games, states, controls, dt)
        if hit is not None:
            dt = hit
            escape = t + hit
        if dt > 0:  # (an escape at the segment's start adds no sample)
            rows = _samples(games, states, controls, dt)
            times.extend(t + dt * k / _INNER for k in range(1, _INNER + 1))
            robots.extend(r[0][2:] for r in rows)
            cents.extend([s[:2] for s in r] for r in rows)
            pose, world = np.array(rows[-1][0][2:]), np.array([s[:2] for s in rows[-1]])
        t += dt
        segments += 1
    return MultiPlay(
        escape_time=escape,
        times=np.array(times),
        robot=np.array(robots),
        centres=np.array(cents),
        evader=getattr(ev, "name", type(ev).__name__),
        pursuers=getattr(pu, "name", type(pu).__name__),
        extra={"segments": segments, "control_period": period},
    )
