"""The exit from the union of N detection disks under held controls, by the engine's rule.

One *segment* of a several-regions play holds the robot's wheel speeds (u1, u2) and
each region's (speed, heading) for a duration T (s). Region i with the robot is then a
single-region play of :mod:`ddr_escape.sim`: the realistic state
``(x_i, y_i, x_e, y_e, θ_e)`` (eq. 1) under the controls ``(u1, u2, V_i, ψ_i)``, the
robot on the one circular arc that all regions share and the centre on its own straight
line (:func:`ddr_escape.sim._arcs.propagate_one`). The controls are clipped by
:func:`ddr_escape.model._controls.clip_one`, and the exit of disk i is the engine's own
:func:`ddr_escape.sim._arcs.escape_one` (the closed form on a translation or a rotation in
place, which are the built-in evaders' arcs; a bracket refined by Newton's method on other
arcs): the first time its gap g_i = |c_i - e|² - r_i² crosses from <= 0 to > 0.

**Union rule.** The robot is under surveillance while it is inside at least one disk
(g_i < 0 for some i) and escapes at the first time T* from which it is outside every
disk at once; regions may re-enter after they have lost it. As in the one-region rule, a
tangential touch of a circle without crossing is not an exit. :func:`union_exit` finds
T* exactly, with no search of its own, by this induction:

    At a time t of the segment let I(t) be the disks the robot is inside. If I(t) is
    empty, T* = t. Otherwise every i in I(t) keeps the robot until its first exit
    e_i(t) > t, so no instant of [t, max_{i in I(t)} e_i(t)) is outside all of them:
    T* >= t' = max e_i(t). If some e_i does not exist within the segment, neither does
    T*. At t' the disk that sets the maximum has just let the robot go; the others are
    looked at again (a disk may have entered, or re-entered, in between), and the
    induction goes on from t'.

Every round passes at least one exit of one disk, so the rounds are bounded by the
crossings in the segment (at most two per disk on a line); a work limit
(:data:`~ddr_escape.model._policy.MAX_UNION_ROUNDS`) guards the rest. Each exit is the
engine's, so the union escape is exact to the engine's accuracy, whatever the length of
a window between two disks (tests/multi/test_multi_union.py checks it against a fine scan
of the depth max_i (r_i - |c_i - e|) along the play). With N = 1 the segment ends where
:func:`ddr_escape.sim.step_many` ends it.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING

from ..model._controls import clip_one
from ..model._policy import MAX_UNION_ROUNDS
from ..sim._arcs import escape_one, gap_one, propagate_one

if TYPE_CHECKING:
    import numpy as np

    from ..model._parameters import GameParameters as Game

__all__ = ["held_controls", "inside", "region_states", "union_exit"]

State = tuple[float, float, float, float, float]
Controls = tuple[float, float, float, float]


def region_states(robot: Sequence[float], centres: np.ndarray) -> list[State]:
    """The realistic state (x_i, y_i, x_e, y_e, θ_e) of each region with the robot (m, rad)."""
    xe, ye, th = (float(v) for v in robot)
    return [(float(c[0]), float(c[1]), xe, ye, th) for c in centres]


def held_controls(games: Sequence[Game], u: Sequence[float], regions: np.ndarray) -> list[Controls]:
    """Each region's clipped controls (u1, u2, V_i, ψ_i) for the held segment.

    Parameters
    ----------
    games : sequence of GameParameters
        Region i on its own (the robot's V_r and b, the region's V_i and r_i).
    u : (u1, u2)
        The robot's wheel speeds, m/s.
    regions : ndarray, shape (N, 2)
        Each region's (speed, heading): m/s, rad counter-clockwise from world x.

    Raises
    ------
    ValueError
        If a control is not finite (the message names which).
    """
    u1, u2 = float(u[0]), float(u[1])
    if not (math.isfinite(u1) and math.isfinite(u2)):
        raise ValueError(f"the evader strategy returned non-finite controls {[u1, u2]}")
    out = []
    for g, (speed, heading) in zip(games, regions, strict=True):
        if not (math.isfinite(speed) and math.isfinite(heading)):
            raise ValueError(
                f"the region strategy returned non-finite controls {regions.tolist()}")
        out.append(clip_one(g, u1, u2, float(speed), float(heading)))
    return out


def inside(games: Sequence[Game], states: Sequence[State]) -> list[bool]:
    """Whether the robot is inside each disk (g_i < 0): the union holds it if any is true."""
    return [gap_one(g, s) < 0.0 for g, s in zip(games, states, strict=True)]


def union_exit(games: Sequence[Game], states: Sequence[State], controls: Sequence[Controls],
               duration: float) -> float | None:
    """First dt in [0, ``duration``] s from which the held segment is outside every disk.

    Parameters
    ----------
    games : sequence of N GameParameters
    states : sequence of N realistic states
        Each region with the robot at the segment's start (the same robot pose).
    controls : sequence of N (u1, u2, V_i, ψ_i)
        Clipped (:func:`held_controls`).
    duration : float
        The segment, s.

    Returns
    -------
    float or None
        The union's escape instant (module docstring), or None if the robot is still
        inside some disk at the end of the segment.

    Raises
    ------
    ValueError
        If the segment needs more than ``MAX_UNION_ROUNDS`` rounds (a work limit).
    """
    n = len(games)
    t = 0.0
    now = list(states)
    held = inside(games, now)
    for _ in range(MAX_UNION_ROUNDS):
        if not any(held):
            return t
        latest, leaving = t, []
        for i in range(n):
            if not held[i]:
                continue
            hit = escape_one(games[i], now[i], controls[i], duration - t)
            if hit is None:  # disk i keeps the robot to the end of the segment
                return None
            e = t + hit
            if e > latest:
                latest, leaving = e, [i]
            elif e == latest:
                leaving.append(i)
        t = latest
        now = [propagate_one(g, s, c, t) for g, s, c in zip(games, states, controls,
                                                             strict=True)]
        held = inside(games, now)
        for i in leaving:  # it has just crossed out, whatever its rounded gap says
            held[i] = False
    raise ValueError(
        f"a segment of {duration!r} s needs more than {MAX_UNION_ROUNDS} rounds of the union "
        "exit (ddr_escape.model._policy.MAX_UNION_ROUNDS)")
