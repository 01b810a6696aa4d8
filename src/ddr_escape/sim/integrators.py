"""The simulator's piecewise-constant integrators and its controller.

* :class:`Controller` asks both strategies for their controls (a read-only copy of the
  state in, two real numbers out, each checked) and clips them to the admissible sets;
* :func:`run_exact` chains the closed-form segments of optimal play (rotation in
  place, then full-speed translation; the pursuer on one straight line);
* :func:`run_sampled` holds the controls for each period and moves exactly in
  between (:func:`ddr_escape.model.dynamics.propagate`).

The ODE integrator for general feedback is in :mod:`.ode`, the escape rule and the
exit search in :mod:`ddr_escape.sim.escape`. Each integrator returns pieces of motion that
:mod:`ddr_escape.sim.simulator` samples into a :class:`~ddr_escape.sim.result.SimulationResult`.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from numbers import Real
from typing import TYPE_CHECKING

import numpy as np

from ..model.dynamics import propagate
from ..model.frames import wrap_angle
from ..model.policy import MAX_BREAKPOINTS
from ..solution.feedback import solution_controls
from ..solution.value import solve
from .escape import escape_in_segment, reduced_of

__all__ = [
    "Controller",
    "Piece",
    "Segment",
    "breakpoints",
    "name_of",
    "run_exact",
    "run_sampled",
    "segment_piece",
    "transposed",
]

if TYPE_CHECKING:
    from ..model.parameters import GameParameters as Game


TWO_PI = 2.0 * np.pi


def name_of(strategy: object) -> str:
    name = getattr(strategy, "name", None)
    if isinstance(name, str):
        return name
    return getattr(strategy, "__name__", type(strategy).__name__)


class Controller:
    """Both strategies, with validation and clipping of their outputs."""

    def __init__(self, game: Game, evader: Callable, pursuer: Callable) -> None:
        self.game = game
        self.evader = evader
        self.pursuer = pursuer
        self.evader_name = name_of(evader)
        self.pursuer_name = name_of(pursuer)

    @staticmethod
    def _pair(out: object, role: str, name: str, t: float) -> tuple[float, float]:
        rule = f"{role} strategy {name!r} must return two real numbers, got {out!r} at t = {t!r} s"
        if not isinstance(out, tuple | list | np.ndarray) or len(out) != 2:
            raise ValueError(rule)  # not a string ("12"), a dict or a set read as a pair
        if not all(isinstance(v, Real | np.integer | np.floating) and not isinstance(v, bool)
                   for v in (out.tolist() if isinstance(out, np.ndarray) else out)):
            raise ValueError(rule)
        a, b = float(out[0]), float(out[1])
        if math.isnan(a) or math.isnan(b):
            raise ValueError(f"{role} strategy {name!r} returned a NaN control at t = {t!r} s")
        return a, b

    def __call__(self, t: float, state: np.ndarray) -> np.ndarray:
        g = self.game
        seen = np.array(state, dtype=float)  # a read-only copy: a strategy cannot change the play
        seen.flags.writeable = False
        u1, u2 = self._pair(self.evader(t, seen), "evader", self.evader_name, t)
        vp, psi = self._pair(self.pursuer(t, seen), "pursuer", self.pursuer_name, t)
        if not math.isfinite(psi):
            raise ValueError(
                f"pursuer strategy {self.pursuer_name!r} returned a non-finite heading "
                f"at t = {t!r} s"
            )
        vr = g.evader_speed
        return np.array(
            [
                min(max(u1, -vr), vr),
                min(max(u2, -vr), vr),
                min(max(vp, 0.0), g.pursuer_speed),
                psi % TWO_PI,
            ]
        )


# ---------------------------------------------------------------------------- integrators
@dataclass
class Segment:
    t0: float
    state: np.ndarray
    controls: np.ndarray
    duration: float


def _optimal_controls(game: Game, state: np.ndarray, dispersal: str):
    """Optimal controls at a state, and how long they stay constant (s).

    Returns (controls, duration, rotating): during a rotation the duration is the
    remaining rotation time; during the translation, the remaining time to escape.
    """
    x, y = reduced_of(state)
    sol = solve(game, x, y, dispersal=dispersal)
    if not float(sol.value) > 0:
        return None, 0.0, False  # on the usable part (up to rounding): escaped now
    u1, u2, v1, v2 = (float(c) for c in solution_controls(game, sol, x, y))
    psi = float(wrap_angle(state[4] - v2))
    # solve() already counts a rotation shorter than rounding as over
    rot = float(sol.rotation_time)
    if rot > 0:
        return np.array([u1, u2, v1, psi]), rot, True
    return np.array([u1, u2, v1, psi]), float(sol.translation_time), False


def run_exact(game: Game, state0: np.ndarray, max_time: float, dispersal: str):
    segments: list[Segment] = []
    t, state = 0.0, state0
    escape = None
    for _ in range(64):
        if t >= max_time:
            break
        controls, dur, rotating = _optimal_controls(game, state, dispersal)
        if controls is None:
            escape = t
            break
        if not rotating:
            # the escape lies at the end of the translation, up to rounding
            dur = dur * (1.0 + 1e-9) + 1e-12 * game.half_axle / game.evader_speed
        dur = min(dur, max_time - t)
        state, escape = _advance(game, segments, t, state, controls, dur)
        if escape is not None:
            break
        t += dur
    return segments, escape


def _advance(game: Game, segments: list, t: float, state: np.ndarray, controls, dur: float):
    """Hold ``controls`` for ``dur`` s from (t, state): append the segment, stop at an escape.

    Returns (state at the end of the segment, escape time or None).
    """
    hit = escape_in_segment(game, state, controls, dur)
    if hit is not None:
        segments.append(Segment(t, state, controls, hit))
        return state, t + hit
    segments.append(Segment(t, state, controls, dur))
    return propagate(game, state, controls, dur), None


def run_sampled(game: Game, state0: np.ndarray, ctrl: Controller, max_time: float, period: float):
    segments: list[Segment] = []
    state = state0
    escape = None
    k = 0
    while True:
        t = k * period
        if t >= max_time:
            break
        controls = ctrl(t, state)
        state, escape = _advance(game, segments, t, state, controls, min(period, max_time - t))
        if escape is not None:
            break
        k += 1
    return segments, escape


def breakpoints(strategy: object, max_time: float) -> list[float]:
    bp = getattr(strategy, "breakpoints", None)
    if bp is None:
        return []
    arr = np.asarray(bp, dtype=float).ravel()
    if arr.size > MAX_BREAKPOINTS:
        raise ValueError(
            f"strategy {name_of(strategy)!r} declares {arr.size} breakpoints; at most "
            f"{MAX_BREAKPOINTS} are supported (ddr_escape.model.policy.MAX_BREAKPOINTS)"
        )
    return [float(v) for v in arr if 0 < v < max_time]


@dataclass
class Piece:
    """A stretch of the play: [t0, t1] and the exact or interpolated motion on it."""

    t0: float
    t1: float
    motion: Callable[[np.ndarray], np.ndarray]  # times (s) -> states (n, 5)
    controls: np.ndarray | None = None  # held controls (ZOH pieces), None for ODE pieces


def segment_piece(game: Game, seg: Segment) -> Piece:
    def motion(ts, seg=seg):
        return propagate(game, seg.state, seg.controls, np.asarray(ts) - seg.t0)

    return Piece(seg.t0, seg.t0 + seg.duration, motion, seg.controls)


def transposed(dense) -> Callable[[np.ndarray], np.ndarray]:
    """A dense-output interpolant as times -> states of shape (n, 5)."""

    def motion(ts):
        return np.asarray(dense(np.asarray(ts, dtype=float))).T

    return motion
