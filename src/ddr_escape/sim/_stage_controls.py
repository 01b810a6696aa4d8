"""The built-in pair's clipped controls at one stage, in plain floats (the ``fast`` extra).

For the compiled loops (:mod:`ddr_escape.sim._flow_kernels`, through
:func:`._step_kernels.evaluate_values`): the evader's and the pursuer's built-in
strategies (their codes and parameters from :meth:`~ddr_escape.sim.Strategy.kernel_form`)
at a state of the engine's coordinates z = (x, y, θ_e, x_e, y_e):

* ``_reduced_at``, what a stage reads: the controls and the pursuer's velocity in the
  reduced frame, each strategy evaluated where it is simplest (the reduced state, as the
  built-ins are invariant under rotations of the world);
* :func:`controls` and ``_at``, the controls through the world state, as the
  strategies' plain-float functions of :mod:`ddr_escape.sim._strategies` take it (Filippov's and the
  Jacobian's callers, and tests).
"""

from __future__ import annotations

import math

from ..model._constants import wrap_two_pi
from ..model._controls import clip_values
from ..model._frames import world_of_reduced
from ..solution._kernel import play_controls_one
from ..solution._kernel_outside import outside_heading_one
from ._strategies import (
    KERNEL_CHASE,
    KERNEL_FLEE,
    KERNEL_OPTIMAL,
    chase_controls,
    chase_reduced,
    flee_controls,
    optimal_controls,
    straight_controls,
    straight_reduced,
)

__all__ = ["controls"]


def _strategies(ev: int, pe, pu: int, pp, table, xp: float, yp: float, xe: float,
                ye: float, th: float):
    """The pair's clipped controls (u1, u2, v_p, ψ_p) at one realistic state (floats).

    ``ev``, ``pu`` the strategies' codes and ``pe``, ``pp`` their parameters
    (:meth:`~ddr_escape.sim.Strategy.kernel_form`), the clip's speed limits at
    the end of ``pe``; ``table`` the optimal strategy's guess table.
    """
    if ev == KERNEL_OPTIMAL:
        u1, u2, _, _ = optimal_controls(pe[0], pe[1], pe[2], pe[3], pe[4], pe[5], pe[6],
                                        pe[7], table, xp, yp, xe, ye, th)
    elif ev == KERNEL_FLEE:
        u1, u2 = flee_controls(pe[0], pe[1], pe[2], xp, yp, xe, ye, th)
    else:
        u1, u2 = straight_controls(pe[0], xp, yp, xe, ye, th)
    if pu == KERNEL_OPTIMAL:
        _, _, vp, psi = optimal_controls(pp[0], pp[1], pp[2], pp[3], pp[4], pp[5], pp[6],
                                         pp[7], table, xp, yp, xe, ye, th)
    elif pu == KERNEL_CHASE:
        vp, psi = chase_controls(pp[0], pp[1], xp, yp, xe, ye, th)
    else:
        vp, psi = 0.0, 0.0
    return clip_values(pe[-2], pe[-1], u1, u2, vp, psi)


def controls(ev: int, pe, pu: int, pp, table, x: float, y: float, th: float, xe: float,
             ye: float):
    """The pair's clipped controls at reduced coordinates z = (x, y, θ_e, x_e, y_e)."""
    xp, yp, xe, ye, th = world_of_reduced(x, y, xe, ye, th)
    return _strategies(ev, pe, pu, pp, table, xp, yp, xe, ye, th)


def _at(ev, pe, pu, pp, table, s: float, c: float, x: float, y: float, th: float,
        xe: float, ye: float):
    """:func:`controls` with sin θ_e, cos θ_e given (world_of_reduced's formula)."""
    return _strategies(ev, pe, pu, pp, table, xe + x * s + y * c, ye - x * c + y * s, xe,
                       ye, th)


def _reduced_at(ev, pe, pu, pp, table, s: float, c: float, x: float, y: float, th: float,
                xe: float, ye: float):
    """The pair's clipped controls at reduced z (as ``_at``) and the pursuer's velocity
    in the reduced frame: (u1, u2, v_p, ψ_p, v_x, v_y), (v_x, v_y) = v_p (sin(θ_e - ψ_p),
    cos(θ_e - ψ_p)), eq. (3)'s terms (m/s).

    The built-ins are invariant under rotations of the world, so their controls are
    functions of the reduced state; taken there (the optimal strategy by
    :func:`ddr_escape.solution._kernel.play_controls_one`, ``chase`` by
    :func:`~._strategies.chase_reduced`, ``straight`` by
    :func:`~._strategies.straight_reduced`; ``flee`` at the world state from ``s``, ``c``
    = sin θ_e, cos θ_e), the pursuer's velocity comes as a vector of the reduced frame and
    a stage evaluates no sine or cosine but sin θ_e, cos θ_e (one arctangent for a moving
    pursuer's world heading ψ_p, none for the optimal pursuer in the rotation region, whose
    heading comes from its costate angle; in the primary region none for the optimal
    evader). The
    same controls as ``_at``'s, to rounding (tests/sim/test_flow_kernels.py holds the
    stage to 1e-12 of the numpy one). Outside the disk the optimal pursuer's heading is
    the primary closed form continued past the circle where it is defined
    (:func:`ddr_escape.solution._kernel_outside.outside_heading_one`, as the strategy's ``one``
    and ``many``: tests/sim/test_stage_outside.py), so that the stages of a step that
    leaves the disk read one smooth field.
    """
    if ev == KERNEL_OPTIMAL:
        u1, u2, _, _, _, _ = play_controls_one(x, y, pe[0], pe[1], pe[2], pe[3], pe[4],
                                               pe[5], pe[6], pe[7] != 0.0, table)
    elif ev == KERNEL_FLEE:
        u1, u2 = flee_controls(pe[0], pe[1], pe[2], xe + x * s + y * c, ye - x * c + y * s,
                               xe, ye, th)
    else:
        u1, u2 = straight_reduced(pe[0], y)
    if pu == KERNEL_OPTIMAL:
        px = math.nan
        py = math.nan
        vp = pp[1]
        if x * x + y * y > pp[3] * pp[3]:  # outside: the continued heading, if defined
            px, py = outside_heading_one(x, y, pp[2], pp[3], pp[4], pp[7] != 0.0)
        if math.isnan(px):
            _, _, vp, px, py, heading = play_controls_one(x, y, pp[0], pp[1], pp[2], pp[3],
                                                          pp[4], pp[5], pp[6], pp[7] != 0.0,
                                                          table)
            if math.isnan(heading):  # (the primary region: the vector's own angle)
                heading = math.atan2(px, py)
        else:
            heading = math.atan2(px, py)
        psi = wrap_two_pi(th - heading)
    elif pu == KERNEL_CHASE:
        vp, psi, px, py = chase_reduced(pp[0], pp[1], x, y, th)
    else:
        vp, psi, px, py = 0.0, 0.0, 0.0, 0.0
    u1, u2, vp, psi = clip_values(pe[-2], pe[-1], u1, u2, vp, psi)
    return u1, u2, vp, psi, vp * px, vp * py
