"""Certified bounds on the value of the several-regions game, vectorised over states.

* **Lower bound** :func:`lower_bound`: max_i V_i(p_i), each region's exact
  single-region value (:func:`ddr_escape.solution._value.value`). Region i alone,
  playing its single-region optimal strategy, keeps the robot inside region i
  until V_i(p_i) whatever the robot and the other regions do.
* **Upper bound** :func:`open_loop_plan`: the best open-loop plan "turn in place
  by α at the full rate V_r/b, then drive straight, forward or backward, at V_r".
  Region i may be anywhere in the disc of radius V_i t around its start p_i, so
  the plan has surely escaped once the robot's distance to every p_i exceeds
  r_i + V_i t (:func:`plan_times`, closed form: one quadratic per region).

The proofs are in docs/multi.md. Angles are the paper's: clockwise from the
robot's initial heading +y, in the initial reduced frame (eq. 2).

Optimisation over α (:func:`open_loop_plan`). α in [-π/2, π/2] and the two
directions cover every straight line (a larger turn is dominated by the
opposite direction). The minimum is exact: :mod:`._turn` lists every turn at which
T(α) can be smallest (the ends, the stationary points of each region's exit
time, the turns where two regions' intervals meet), each root bracketed by
certified subdivision and solved to rounding, and T is evaluated at all of
them. Every evaluated plan is a genuine upper bound, so the returned time is
certified; the candidates make it the infimum over the family (docs/multi.md,
"How the bound is optimised", with the proof).
"""

from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..model._policy import BOUND_ULPS, EPS, MULTI_WORK_NUMBERS
from ..solution._value import solve, value
from ._kernels import compiled
from ._roots import CELLS
from ._turn import best_turn

MultiGame = Any
"""What the functions here take: a :class:`ddr_escape.multi.MultiGame` (not imported,
game.py imports this module)."""

__all__ = ["OpenLoopPlan", "certified_bounds", "lower_bound", "open_loop_plan", "plan_times"]

_CHUNK = 4096  # states per chunk (the candidate lists grow with it)
_WORKERS = max(1, min(os.cpu_count() or 1, 8))
_EXACT_TOL = 4e-15  # relative: a candidate this close to max_i V_i is optimal


@dataclass(frozen=True)
class OpenLoopPlan:
    """The best plan "turn in place by α, then drive straight at full speed".

    Every attribute is an array of the state shape.

    Attributes
    ----------
    time : ndarray
        Its guaranteed escape time, s: the upper bound on the value.
    turn : ndarray
        α, rad in [-π/2, π/2], clockwise (the paper's convention: α > 0 turns the
        robot to its right). The turn takes |α| b / V_r seconds (wheel speeds
        u1 = -u2 = V_r sgn α).
    direction : ndarray of int8
        +1: then drive forward (u1 = u2 = V_r); -1: backward (u1 = u2 = -V_r);
        0 where the robot is already outside every region.
    rotation_time : ndarray
        |α| b / V_r, s.
    exact : ndarray of bool
        True where the plan's time meets the lower bound max_i V_i(p_i) (to 4 ulp):
        there the value is known exactly and the plan is optimal. False says only
        that no such certificate was found.
    """

    time: np.ndarray
    turn: np.ndarray
    direction: np.ndarray
    rotation_time: np.ndarray
    exact: np.ndarray

    @property
    def heading(self) -> np.ndarray:
        """The direction of travel, rad clockwise from the initial heading (+y)."""
        back = self.direction < 0
        return np.where(back, np.mod(self.turn + 2 * np.pi, 2 * np.pi) - np.pi, self.turn)


def lower_bound(game: MultiGame, centres: np.ndarray, reduce: bool = True) -> np.ndarray:
    """max_i V_i(p_i) in s (or, with ``reduce=False``, every V_i(p_i), shape (..., N)).

    ``centres`` has shape (..., N, 2) (reduced positions, m), checked by the caller.
    In the max, a region whose centre is strictly farther than r_i from the robot
    counts 0: the robot is outside it now, as :func:`open_loop_plan` decides. (The
    single-region value takes a state up to CIRCLE_ULPS ulps outside the circle as
    on it, where its value may be positive; counted, a robot 1 ulp outside both of
    two regions got the lower bound 0.51 s and the upper bound 0, raised to it.)
    """
    values = np.stack(
        [value(g, centres[..., i, 0], centres[..., i, 1]) for i, g in enumerate(game.games)],
        axis=-1,
    )
    if not reduce:
        return values
    with np.errstate(invalid="ignore"):
        outside = np.hypot(centres[..., 0], centres[..., 1]) > game.radii
    return np.where(outside, 0.0, values).max(axis=-1)


def certified_bounds(game: MultiGame, centres: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(lower, upper) in s: :func:`lower_bound` and :func:`open_loop_plan`, rounded outward.

    Each is moved BOUND_ULPS ulps of max(t, b/V_r) in its safe direction (down for the
    lower bound, never below 0; up for the upper one), which covers the rounding of the
    single-region value and of the plan's time; where a region's optimum is the plan the
    two computed times agree to a few ulps only, and without the margin the lower bound
    came out above the upper one in 13-ulp steps (issue 23). Finally upper >= lower (the
    value lies between them). 0 stays 0 where the robot is outside every region; NaN
    stays NaN. ``centres`` (..., N, 2) is checked by the caller.
    """
    lower = lower_bound(game, centres)
    upper = open_loop_plan(game, centres).time
    unit = game.half_axle / game.evader_speed
    slack = BOUND_ULPS * EPS
    with np.errstate(invalid="ignore"):
        lower = np.where(lower > 0, np.maximum(lower - slack * np.maximum(lower, unit), 0.0),
                         lower)
        upper = np.where(upper > 0, upper + slack * np.maximum(upper, unit), upper)
        upper = np.maximum(upper, lower)
    return lower, upper


def plan_times(
    game: MultiGame, centres: np.ndarray, turn: np.ndarray, direction: np.ndarray
) -> np.ndarray:
    """Guaranteed escape time of the plans (turn, direction) from states ``centres``, s.

    Parameters
    ----------
    game : MultiGame
    centres : ndarray, shape (S, N, 2)
        Reduced centres, m; at least one region must hold the robot (|p_i| <= r_i).
    turn : ndarray, shape (S, K)
        α, rad (clockwise), |α| <= π.
    direction : ndarray, shape (S, K) or scalar
        +1 forward, -1 backward.

    Returns
    -------
    ndarray, shape (S, K)
        inf{t : |R(t) - p_i| > r_i + V_i t for every i}, where R(t) is the robot's
        position under the plan: at the origin while turning (t <= τ = |α| b/V_r),
        then R = V_r (t - τ) u with u = direction (sin α, cos α).

    Notes
    -----
    Along the straight part (σ = t - τ >= 0) the condition for region i is the
    quadratic A σ² - 2 B σ + C > 0 with A = V_r² - V_i², a = r_i + V_i τ,
    B = V_r p_i·u + a V_i and C = |p_i|² - a². It fails exactly on the interval
    between its roots. The robot is clear of every region right after the
    smallest σ >= 0 outside the union of these intervals.
    """
    vr, b = game.evader_speed, game.half_axle
    speeds, radii = game.speeds, game.radii
    kern = compiled()
    if kern is not None:  # the same arithmetic, fused (multi._kernels)
        turn = np.asarray(turn, dtype=float)
        shape = np.broadcast_shapes(turn.shape, np.shape(direction), (centres.shape[0], 1))
        turn = np.ascontiguousarray(np.broadcast_to(turn, shape))
        direction = np.ascontiguousarray(np.broadcast_to(direction, shape), dtype=float)
        return kern["plan_times_many"](
            np.ascontiguousarray(centres[..., 0], dtype=float),
            np.ascontiguousarray(centres[..., 1], dtype=float), turn, direction,
            speeds, radii, float(vr), float(b), np.empty(shape))
    tau = np.abs(turn) * (b / vr)
    ux = direction * np.sin(turn)
    uy = direction * np.cos(turn)
    px = centres[:, None, :, 0]
    py = centres[:, None, :, 1]
    dist = np.hypot(px, py)
    # in-place arithmetic: this is the inner loop of the bound
    a = speeds * tau[..., None]
    a += radii
    B = px * ux[..., None]
    B += py * uy[..., None]
    B *= vr
    B += a * speeds
    A = (vr - speeds) * (vr + speeds)
    C = dist - a
    C *= dist + a
    D = B * B
    D -= A * C
    real = D > 0  # two distinct real roots
    np.maximum(D, 0.0, out=D)
    np.sqrt(D, out=D)
    q = np.copysign(D, B, out=D)
    q += B
    with np.errstate(divide="ignore", invalid="ignore"):
        r1 = q / A
        r2 = np.divide(C, q, out=np.zeros_like(C), where=q != 0)
    hi = np.maximum(r1, r2)
    blocking = C <= 0  # the robot is inside region i's reachable disc when it starts driving
    start = np.max(np.where(blocking, hi, 0.0), axis=-1)
    np.maximum(start, 0.0, out=start)
    if game.n_regions == 1:
        return tau + start  # a single region holds the robot from the start: no later interval
    lo = np.minimum(r1, r2)
    ahead = (~blocking) & (B > 0) & real  # a later interval in region i's reachable disc
    if ahead.any():
        for _ in range(game.n_regions):
            trapped = ahead & (lo <= start[..., None]) & (start[..., None] < hi)
            if not trapped.any():
                break
            start = np.maximum(start, np.max(np.where(trapped, hi, -np.inf), axis=-1))
    return tau + start


def _plan_chunk(game: MultiGame, P: np.ndarray, best: np.ndarray):
    """Best plan of a chunk of states (S, N, 2) that start inside some region.

    :func:`._turn.best_turn` evaluates T at every candidate turn (the ends, the
    stationary points of each region's exit time, the events) that a certified
    lower bound does not rule out against ``best``; the smallest is the infimum
    over the family (docs/multi.md).
    """

    def evaluate(state, turn, direction):
        return plan_times(game, P[state], turn[:, None], direction[:, None])[:, 0]

    def evaluate_grid(turns, directions):
        return plan_times(game, P, turns, directions)

    return best_turn(game, P, evaluate, evaluate_grid, best)


def _single_region_candidates(game: MultiGame, P: np.ndarray):
    """Each region's optimal single-region play as a plan, its time here, and max_i V_i.

    Returns (times (S, N), turns (S, N), directions (S, N), lower (S,)). Region i's
    optimal play is a turn in place (its rotation, eqs. 21-24) and a straight run,
    backward when cos s > 0 (eq. 18): a plan of the family.
    """
    turns, dirs, vals = [], [], []
    for i, g in enumerate(game.games):
        sol = solve(g, P[:, i, 0], P[:, i, 1])
        a = np.nan_to_num(-sol.rotation_rate * sol.rotation_time)
        d = np.where(np.cos(np.nan_to_num(sol.terminal_angle)) > 0, -1.0, 1.0)
        turns.append(a)
        dirs.append(d)
        vals.append(sol.value)
    turns = np.stack(turns, axis=-1)
    dirs = np.stack(dirs, axis=-1)
    times = plan_times(game, P, turns, dirs)
    return times, turns, dirs.astype(np.int8), np.max(np.stack(vals, axis=-1), axis=-1)


def open_loop_plan(
    game: MultiGame, centres: np.ndarray, *, seeds: bool = True
) -> OpenLoopPlan:
    """The best open-loop plan and its guaranteed escape time (the upper bound), s.

    Parameters
    ----------
    game : MultiGame
    centres : ndarray, shape (..., N, 2)
        Reduced centres, m (checked by the caller).
    seeds : bool
        Start from each region's single-region optimal play (default). Where the
        best of them meets max_i V_i it is optimal and the search is skipped;
        ``False`` runs the search alone.

    Returns
    -------
    OpenLoopPlan
        Arrays of shape (...). Where the robot is already strictly outside every
        region the time is 0 (turn 0, direction 0); non-finite input gives NaN.
    """
    n = game.n_regions
    shape = centres.shape[:-2]
    P = centres.reshape(-1, n, 2)
    finite = np.isfinite(P).all(axis=(1, 2))
    with np.errstate(invalid="ignore"):
        outside = (np.hypot(P[..., 0], P[..., 1]) > game.radii).all(axis=-1)
    time = np.where(finite, 0.0, np.nan)
    certified = finite & outside  # already outside every region: the value is 0
    turn = np.where(finite, 0.0, np.nan)
    direction = np.zeros(P.shape[0], dtype=np.int8)
    idx = np.nonzero(finite & ~outside)[0]
    lower = np.full(P.shape[0], np.nan)
    if idx.size:
        # candidates: each region's single-region optimal play (exact, from the library)
        cand_t, cand_a, cand_d, low = _single_region_candidates(game, P[idx])
        k = np.argmin(cand_t, axis=-1)
        rows = np.arange(idx.size)
        time[idx], turn[idx], direction[idx] = cand_t[rows, k], cand_a[rows, k], cand_d[rows, k]
        lower[idx] = low
        # where the best candidate meets the lower bound it is optimal: no search needed
        unit = game.half_axle / game.evader_speed
        exact = cand_t[rows, k] <= low + _EXACT_TOL * np.maximum(low, unit)
        if seeds:
            certified[idx] = exact
            idx = idx[~exact]
        else:  # the search alone (for the tests of the optimiser)
            time[idx] = np.inf

    # states per chunk: the pruning's tables hold 4 N CELLS numbers per state
    chunk = max(1, min(_CHUNK, MULTI_WORK_NUMBERS // (4 * n * CELLS)))

    def run(start: int) -> None:
        sel = idx[start : start + chunk]
        t, a, d = _plan_chunk(game, P[sel], time[sel])
        better = t < time[sel]
        time[sel] = np.where(better, t, time[sel])
        turn[sel] = np.where(better, a, turn[sel])
        direction[sel] = np.where(better, d, direction[sel])

    starts = range(0, idx.size, chunk)
    if idx.size <= chunk or _WORKERS == 1:
        for start in starts:
            run(start)
    else:
        # numpy releases the GIL inside ufuncs: chunks run in parallel
        with ThreadPoolExecutor(max_workers=_WORKERS) as pool:
            list(pool.map(run, starts))
    rotation = np.abs(turn) * game.half_axle / game.evader_speed
    return OpenLoopPlan(
        time=time.reshape(shape),
        turn=turn.reshape(shape),
        direction=direction.reshape(shape),
        rotation_time=rotation.reshape(shape),
        exact=certified.reshape(shape),
    )
