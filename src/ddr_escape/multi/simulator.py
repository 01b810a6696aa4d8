"""Closed-loop plays of one robot against N regions, with exact motion between updates.

Every control period (or earlier, when the evader asks for a shorter hold) the
strategies are asked for their controls; they are held constant and the motion
is the exact arc of :func:`ddr_escape.model.dynamics.propagate` (the robot on a
circular arc, each centre on a straight line). The robot escapes at the first
time it is outside every region (distance >= r_i to every centre), located
inside a segment on 32 sub-samples, a golden-section search of the smallest
depth (a window between two regions can be much shorter than a sub-sample) and
then by bisection.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..model.dynamics import propagate
from ..model.frames import reduced_to_realistic
from ..model.validation import as_real_array, check_real_scalar
from .strategies import evader_strategy, pursuer_strategy, reduced_centres

__all__ = ["MultiPlay", "initial_world_state", "play"]

_SUB = 32  # sub-samples of a segment in which the escape is looked for
_BISECTIONS = 60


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
        """One line, as :class:`~ddr_escape.sim.result.SimulationResult`'s: no arrays."""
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


def _depth(game: Any, robot_xy: np.ndarray, centres: np.ndarray) -> np.ndarray:
    """max_i (r_i - |robot - c_i|), m: <= 0 exactly when the robot is outside every region."""
    d = np.hypot(centres[..., 0] - robot_xy[..., None, 0], centres[..., 1] - robot_xy[..., None, 1])
    return np.max(game.radii - d, axis=-1)


def _outside(game: Any, robot_xy: np.ndarray, centres: np.ndarray) -> np.ndarray:
    """Whether the robot is outside every region: robot (..., 2), centres (..., N, 2)."""
    return _depth(game, robot_xy, centres) <= 0


def _first_escape(game: Any, pose, world, u, controls, dt: float) -> float | None:
    """First time in (0, dt] at which the robot is outside every region, or None.

    The depth max_i (r_i - d_i) is sampled at 32 points. It is Lipschitz with
    constant V_r + max V_i, so a window outside every region (which can be far
    shorter than the sample spacing: leaving one region just before entering
    another) can only lie between samples whose depths sum to less than that
    constant times the spacing; there a golden-section search looks for it. The
    first crossing before an outside point is found by bisection.
    """

    def depth(t):
        r, c = _motion(game, pose, world, u, controls, t)
        return _depth(game, r[..., :2], c)

    sub = np.linspace(0.0, dt, _SUB + 1)
    f = depth(sub)
    out = np.nonzero(f[1:] <= 0)[0]
    hit = sub[1 + out[0]] if out.size else None
    # The depth changes at most at rate V_r + max V_i, so between two samples it can
    # reach 0 only if f_k + f_{k+1} <= (V_r + max V_i) (t_{k+1} - t_k): search only there.
    rate = game.evader_speed + float(np.max(game.speeds))
    last = (1 + out[0]) if out.size else _SUB
    maybe = np.nonzero(f[:last] + f[1 : last + 1] <= rate * (sub[1] - sub[0]))[0]
    g = 0.5 * (3.0 - math.sqrt(5.0))
    for k in maybe:
        lo, hi = sub[k], sub[k + 1]
        x1, x2 = lo + g * (hi - lo), hi - g * (hi - lo)
        f1, f2 = float(depth(x1)), float(depth(x2))
        found = None
        for _ in range(_BISECTIONS):
            if min(f1, f2) <= 0:
                found = x1 if f1 <= 0 else x2
                break
            if min(f1, f2) > rate * (hi - lo):  # no zero left in [lo, hi]
                break
            if f1 <= f2:
                hi, x2, f2 = x2, x1, f1
                x1 = lo + g * (hi - lo)
                f1 = float(depth(x1))
            else:
                lo, x1, f1 = x1, x2, f2
                x2 = hi - g * (hi - lo)
                f2 = float(depth(x2))
        if found is not None:
            hit = found
            break
    if hit is None:
        return None
    # bisection for the first crossing in [left, hit]
    left = sub[max(0, int(np.searchsorted(sub, hit)) - 1)]
    lo, hi = left, hit
    if depth(lo) <= 0:
        return float(lo)
    for _ in range(_BISECTIONS):
        mid = 0.5 * (lo + hi)
        if depth(mid) <= 0:
            hi = mid
        else:
            lo = mid
        if hi - lo <= 1e-13 * max(1.0, dt):
            break
    return float(hi)


def _motion(game: Any, robot: np.ndarray, centres: np.ndarray, u, controls: np.ndarray, dt):
    """Robot poses (..., 3) and centres (..., N, 2) dt after the start of a segment."""
    dt = np.asarray(dt, dtype=float)
    out_c = []
    out_r = None
    for i, g in enumerate(game.games):
        speed, heading = controls[i]
        s = propagate(g, (centres[i, 0], centres[i, 1], *robot), (u[0], u[1], speed, heading), dt)
        out_c.append(s[..., :2])
        if out_r is None:
            out_r = s[..., 2:]
    return out_r, np.stack(out_c, axis=-2)


def _clip_controls(game: Any, u, controls) -> tuple[tuple[float, float], np.ndarray]:
    vr = game.evader_speed
    u1 = min(max(float(u[0]), -vr), vr)
    u2 = min(max(float(u[1]), -vr), vr)
    c = np.asarray(controls, dtype=float).reshape(game.n_regions, 2).copy()
    if not np.all(np.isfinite(c)):
        raise ValueError(f"the region strategy returned non-finite controls {c.tolist()}")
    c[:, 0] = np.clip(c[:, 0], 0.0, game.speeds)
    return (u1, u2), c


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
        A name of :data:`~ddr_escape.multi.strategies.EVADERS` or
        ``evader(t, robot, centres) -> (u1, u2[, hold])``.
    pursuers : str, callable or sequence
        See :func:`~ddr_escape.multi.strategies.pursuer_strategy`.
    control_period : float
        Sample-and-hold period, s (> 0).
    max_time : float, optional
        Horizon, s (> 0); default 3 x the upper bound + 10 b / V_r.
    robot : array_like, shape (3,), optional
        World pose (x_e, y_e, θ_e); then ``centres`` are world positions.

    Returns
    -------
    MultiPlay

    Raises
    ------
    ValueError
        On a bad argument (named) or a strategy returning non-finite controls.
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
    ev = evader_strategy(game, evader) if isinstance(evader, str) else evader
    if not callable(ev):
        raise ValueError(f"evader must be a name or a callable, got {evader!r}")
    pu = pursuer_strategy(game, pursuers)

    t = 0.0
    times, robots, cents = [0.0], [pose.copy()], [world.copy()]
    escape = 0.0 if _outside(game, pose[:2], world) else math.nan
    segments = 0
    while math.isnan(escape) and t < max_time:
        u = ev(t, pose.copy(), world.copy())
        hold = period
        if len(u) == 3:
            hold = min(period, float(u[2])) if u[2] > 0 else period
        u, controls = _clip_controls(game, u[:2], pu(t, pose.copy(), world.copy()))
        dt = min(hold, max_time - t)
        hit = _first_escape(game, pose, world, u, controls, dt)
        if hit is not None:
            dt = hit
            escape = t + hit
        inner = np.linspace(0.0, dt, 9)[1:]
        r_in, c_in = _motion(game, pose, world, u, controls, inner)
        times.extend((t + inner).tolist())
        robots.extend(r_in)
        cents.extend(c_in)
        pose, world = r_in[-1].copy(), c_in[-1].copy()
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
