"""Angle constants and the two wraps of an angle, in one place.

Every module of the package that needs 2π or wraps an angle imports it from here
(``math`` only, so that one-play paths pay no numpy call):

* :data:`TWO_PI`: 2π, rad;
* :func:`wrap_pi`: an angle to (-π, π], rad (the heading error of a steering law);
* :func:`wrap_two_pi`: an angle to [0, 2π), rad (a world heading, eq. 2's v2).

The array twin of :func:`wrap_two_pi` is :func:`ddr_escape.model.wrap_angle`.
"""

from __future__ import annotations

import math

__all__ = ["TWO_PI", "wrap_pi", "wrap_two_pi"]

TWO_PI = 2.0 * math.pi
"""2π, rad."""
_FOUR_PI = 2.0 * TWO_PI


def _mod_two_pi(angle: float) -> float:
    """``angle % TWO_PI`` (Python's floor modulo), to the bit, without the call to ``fmod``
    where -4π < angle < 4π (so that numba's compiled wraps skip its ``fmod`` helper).

    There ``fmod(angle, 2π)`` is the angle itself (|angle| < 2π) or angle ∓ 2π, which the
    subtraction gives exactly (Sterbenz's lemma: the two are within a factor 2); the floor
    modulo then adds 2π to a negative remainder and turns a zero one into +0.
    """
    if 0.0 < angle < TWO_PI:
        return angle
    if -TWO_PI < angle < 0.0:
        return angle + TWO_PI
    if TWO_PI <= angle < _FOUR_PI:
        return angle - TWO_PI  # +0 at 2π, as fmod's zero turned to +0
    if -_FOUR_PI < angle <= -TWO_PI:
        rest = angle + TWO_PI  # fmod's remainder, exact, in (-2π, 0]
        return rest + TWO_PI if rest < 0.0 else 0.0
    return angle % TWO_PI


def wrap_pi(angle: float) -> float:
    """``angle`` (rad) reduced to (-π, π]."""
    return math.pi - _mod_two_pi(math.pi - angle)


def wrap_two_pi(angle: float) -> float:
    """``angle`` (rad) reduced to [0, 2π): a tiny negative angle gives 0, not 2π."""
    out = _mod_two_pi(angle)
    return 0.0 if out >= TWO_PI else out
