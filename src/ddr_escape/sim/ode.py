"""The ODE integrator of the simulator: DOP853 for general feedback, switches resolved.

Used for general callables with continuous feedback. The escape is a terminal event
located on the dense output; bang-bang switches are resolved by refining the steps
around them, and sliding modes by short windows of zero-order hold. Every threshold
is in the game's own units (b, b/V_r), so that a rescaled play takes the same steps.
"""

from __future__ import annotations

import math
from collections import deque
from typing import TYPE_CHECKING

import numpy as np

from ..model.dynamics import propagate, realistic_rate
from ..model.policy import MAX_PLAY_STEPS
from .escape import escape_in_segment, gap
from .integrators import Controller, Piece, Segment, breakpoints, segment_piece, transposed

if TYPE_CHECKING:
    from ..model.parameters import GameParameters as Game

__all__ = ["ode_max_step", "run_ode"]

TWO_PI = 2.0 * np.pi


# ODE settings: DOP853 with tight tolerances. Every time and length below is in the
# game's own units, b/V_r and b (times are multiplied by the time unit, positions'
# absolute tolerance by b), so that a play and its rescaled copy take the same steps.
# _CHATTER_STEPS consecutive steps spanning less than _CHATTER_SPAN mean a sliding
# mode (e.g. the optimal pursuer dithering on the dispersal surface against an evader
# that does not commit to a side): the play then goes on for a window of
# _SLIDE_SAMPLES periods under zero-order hold, which follows the Filippov solution to
# O(period). While the sliding lasts (the next ODE stretch chatters again within
# _CALM_TIME) the period doubles up to _SLIDE_PERIOD_MAX and the window doubles too.
# A step across which a control jumps by more than _JUMP of its range (a bang-bang
# switch, seen at the step's end or at the _INSIDE fractions of it) is redone with
# steps 16 times shorter, down to _JUMP_STEP, so that no step straddles a switch: the
# solver's error estimate does not see a jump that falls between its stages. Steps are
# at most _MAX_STEP time units (and 5 % of the time to cross the disk), so that a whole
# rotation of the evader cannot hide between the points that are looked at. Every
# stretch starts with a step of _FIRST_STEP time units. _CHATTER_SWITCHES switches
# within _SWITCH_SPAN time units are a sliding mode too (the feedback switching back
# and forth across a surface), handled like the chattering above.
_RTOL = 1e-11
_ATOL = 1e-12
_CHATTER_SPAN = 1e-6
_CHATTER_STEPS = 30
_CHATTER_SWITCHES = 4
_SWITCH_SPAN = 1e-2
_SLIDE_PERIOD = 1e-5
_SLIDE_PERIOD_MAX = 1e-3
_SLIDE_SAMPLES = 400
_CALM_TIME = 0.1
_JUMP = 0.25
_JUMP_STEP = 1e-11
_JUMP_REFINE = 16.0
_FIRST_STEP = 1e-4
_MAX_STEP = 1.0
_INSIDE = np.array([0.25, 0.5, 0.75])


def ode_max_step(game: Game) -> float:
    """The ODE's longest step, s: _MAX_STEP time units, and 5 % of the time to cross the disk."""
    return min(
        0.05 * game.detection_radius / (game.evader_speed + game.pursuer_speed),
        _MAX_STEP * game.half_axle / game.evader_speed,
    )


def _first_step(unit: float, room: float) -> float:
    """The solver's first step: _FIRST_STEP time units (scipy's own guess is not scale-free)."""
    return min(_FIRST_STEP * unit, room)


def _jumped(game: Game, before: np.ndarray, after: np.ndarray) -> bool:
    """Whether a control changed by more than _JUMP of its range between two evaluations."""
    vr = game.evader_speed
    if abs(after[0] - before[0]) > 2 * _JUMP * vr or abs(after[1] - before[1]) > 2 * _JUMP * vr:
        return True
    if game.pursuer_speed > 0 and abs(after[2] - before[2]) > _JUMP * game.pursuer_speed:
        return True
    turn = abs(math.remainder(after[3] - before[3], TWO_PI))
    return after[2] > 0 and before[2] > 0 and turn > _JUMP * math.pi


def run_ode(game: Game, state0: np.ndarray, ctrl: Controller, max_time: float):
    """DOP853 between breakpoints with an escape event; returns (pieces, escape, breaks, slides).

    ``slides`` lists (start time, period) in s of the zero-order-hold windows
    used for sliding modes.
    """
    from scipy.integrate import DOP853  # deferred: scipy.integrate is heavy to import
    from scipy.optimize import brentq  # deferred: scipy.optimize is heavy to import

    unit = game.half_axle / game.evader_speed  # the game's time unit b/V_r, s
    atol = _ATOL * np.array([game.half_axle] * 4 + [1.0])  # m, m, m, m, rad
    breaks = sorted(
        set(breakpoints(ctrl.evader, max_time)) | set(breakpoints(ctrl.pursuer, max_time))
    )
    edges = [*breaks, max_time]
    max_step = ode_max_step(game)
    pieces: list[Piece] = []
    slides: list[float] = []
    t, state = 0.0, state0
    escape = None
    period = _SLIDE_PERIOD * unit
    window = _SLIDE_SAMPLES * period

    def rhs(tt, y):
        return realistic_rate(game, ctrl(tt, y), y)

    def gap_at(dense, tt):
        return float(gap(game, dense(tt)))

    while escape is None and t < max_time:
        if len(pieces) > MAX_PLAY_STEPS:
            raise ValueError(
                f"the play needs more than {MAX_PLAY_STEPS} steps by t = {t:.6g} s (a sliding "
                "mode of the feedback, followed in short holds; "
                "ddr_escape.model.policy.MAX_PLAY_STEPS): give a control_period, or a "
                "shorter max_time"
            )
        t_bound = next(e for e in edges if e > t)
        step = max_step
        solver = DOP853(rhs, t, state, t_bound, max_step=step, rtol=_RTOL, atol=atol,
                        first_step=_first_step(unit, t_bound - t))
        recent: deque[float] = deque([t], maxlen=_CHATTER_STEPS + 1)
        switches: deque[float] = deque(maxlen=_CHATTER_SWITCHES)
        t_start = t
        g_old = float(gap(game, state))
        c_old = ctrl(t, state)
        chatter = False
        while solver.status == "running":
            msg = solver.step()
            if solver.status == "failed":
                raise RuntimeError(f"the ODE integration failed at t = {solver.t!r} s: {msg}")
            t_old, t_new = solver.t_old, solver.t
            c_new = ctrl(t_new, solver.y)
            jump = _jumped(game, c_old, c_new)
            if not jump and t_new - t_old > _JUMP_STEP * unit:
                # a switch and a switch back inside one step: look inside it too
                dense = solver.dense_output()
                jump = any(
                    _jumped(game, c_old, ctrl(tt, dense(tt)))
                    for tt in t_old + (t_new - t_old) * _INSIDE
                )
            if jump and t_new - t_old > _JUMP_STEP * unit:
                # a switch inside the step: redo it with shorter steps, down to _JUMP_STEP
                step = (t_new - t_old) / _JUMP_REFINE
                solver = DOP853(rhs, t_old, state, t_bound, max_step=step,
                                first_step=min(step, t_bound - t_old), rtol=_RTOL, atol=atol)
                continue
            dense = solver.dense_output()
            y_new = solver.y.copy()
            if jump and step < max_step and t_new < t_bound:
                # across the switch in a step of at most _JUMP_STEP: back to full-length steps
                step = max_step
                solver = DOP853(rhs, t_new, y_new, t_bound, max_step=step, rtol=_RTOL, atol=atol,
                                first_step=_first_step(unit, t_bound - t_new))
            c_old = c_new
            if jump:
                switches.append(t_new)
            g_new = float(gap(game, y_new))
            if 0 < g_old < g_new:
                # outside within rounding at the start (still in play: escape.escaped_at_start)
                # and moving out: the crossing was at the start
                escape = t = t_old
                pieces.append(Piece(t_old, t_old, transposed(dense)))
                break
            if g_old <= 0 < g_new:
                root = brentq(lambda tt, d=dense: gap_at(d, tt), t_old, t_new,
                              xtol=1e-15 * unit, rtol=4 * np.finfo(float).eps, maxiter=200)
                escape = root
                final = dense(root)
                pieces.append(Piece(t_old, root, transposed(dense)))
                state = final
                t = root
                break
            pieces.append(Piece(t_old, t_new, transposed(dense)))
            g_old = g_new
            t, state = t_new, y_new
            recent.append(t_new)
            if len(recent) > _CHATTER_STEPS and t_new - recent[0] < _CHATTER_SPAN * unit:
                chatter = True
                break
            if len(switches) == _CHATTER_SWITCHES and t_new - switches[0] < _SWITCH_SPAN * unit:
                chatter = True  # switching back and forth: a sliding mode, not a switch
                break
        if not chatter or t - t_start > _CALM_TIME * unit:
            # a normal stretch: the next sliding starts fine again
            period = _SLIDE_PERIOD * unit
            window = _SLIDE_SAMPLES * period
        if escape is None and chatter:
            slides.append((t, period))
            window_end = min(t + window, t_bound)
            while t < window_end and escape is None:
                controls = ctrl(t, state)
                dur = min(period, window_end - t)
                hit = escape_in_segment(game, state, controls, dur)
                seg = Segment(t, state, controls, dur if hit is None else hit)
                pieces.append(segment_piece(game, seg))
                if hit is not None:
                    escape = t + hit
                    state = propagate(game, state, controls, hit)
                    t = escape
                    break
                state = propagate(game, state, controls, dur)
                t += dur
            period = min(2 * period, _SLIDE_PERIOD_MAX * unit)
            window *= 2
    kept = np.asarray([b for b in breaks if b < t])
    return pieces, escape, kept, state, slides
