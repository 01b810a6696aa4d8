"""The admissible controls of eq. (1) and the choice on the dispersal surface, in one place.

* **Admissible sets.** The evader's wheel speeds lie in [-V_r^max, V_r^max] (m/s);
  the pursuer's speed in [0, V_d^max] (m/s), its world heading anywhere (rad, kept
  in [0, 2π)). :func:`clip_one` and :func:`clip_many` project controls
  ``(u1, u2, v_p, ψ_p)`` onto these sets: every play of the package (one play or
  many, every integrator, the environments) clips with them.
* **Dispersal side.** On the dispersal surface y = 0 both optimal plays are
  optimal; ``dispersal`` ("upper" or "lower") chooses. :func:`dispersal_side`
  is the rule: +1 above the surface (y > 0), -1 below, and on it +1 for "upper",
  -1 for "lower". :func:`dispersal_surface` is the same surface as a switching
  function for the play engine.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ._constants import TWO_PI, wrap_two_pi

if TYPE_CHECKING:
    from ._parameters import GameParameters as Game

__all__ = [
    "DISPERSAL_CHOICES",
    "check_dispersal",
    "clip_many",
    "clip_one",
    "clip_values",
    "dispersal_side",
    "dispersal_surface",
]

DISPERSAL_CHOICES: tuple[str, ...] = ("upper", "lower")
"""The choices on the dispersal surface y = 0."""


def check_dispersal(dispersal: object) -> str:
    """``dispersal`` itself if it is "upper" or "lower", else a ``ValueError`` naming it."""
    if dispersal != "upper" and dispersal != "lower":
        raise ValueError(f"dispersal must be 'upper' or 'lower', got {dispersal!r}")
    return dispersal  # type: ignore[return-value]


def dispersal_side(y: float, dispersal: str) -> int:
    """+1 or -1: the side of the dispersal surface y = 0 (m) that a play at ``y`` is on."""
    if y > 0.0:
        return 1
    if y < 0.0:
        return -1
    return 1 if dispersal == "upper" else -1


def dispersal_surface(x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The dispersal surface as a switching function: (σ, ∂σ/∂x, ∂σ/∂y) with σ = y (m).

    The optimal feedback (both players) and ``straight`` switch across it; a play
    can slide along it (:mod:`ddr_escape.sim._events`).
    """
    return y, np.zeros_like(x), np.ones_like(y)


def clip_one(
    game: Game, u1: float, u2: float, vp: float, psi: float
) -> tuple[float, float, float, float]:
    """One play's controls on the admissible sets: (u1, u2, v_p, ψ_p), m/s and rad."""
    return clip_values(game.evader_speed, game.pursuer_speed, u1, u2, vp, psi)


def clip_values(
    vr: float, vd: float, u1: float, u2: float, vp: float, psi: float
) -> tuple[float, float, float, float]:
    """:func:`clip_one` with the speed limits V_r^max, V_d^max (m/s) given as floats.

    Plain floats and ``math`` only, so that compiled loops (the ``fast`` extra) clip by
    the same rule.
    """
    return (
        min(max(u1, -vr), vr),
        min(max(u2, -vr), vr),
        min(max(vp, 0.0), vd),
        psi if 0.0 < psi < TWO_PI else wrap_two_pi(psi),  # the same bits, without a mod
    )


def clip_many(game: Game, controls: np.ndarray) -> np.ndarray:
    """:func:`clip_one` on the rows of ``controls`` (M, 4), in place; returns it."""
    vr = game.evader_speed
    np.clip(controls[:, :2], -vr, vr, out=controls[:, :2])
    np.clip(controls[:, 2], 0.0, game.pursuer_speed, out=controls[:, 2])
    np.mod(controls[:, 3], TWO_PI, out=controls[:, 3])
    controls[:, 3] = np.where(controls[:, 3] >= TWO_PI, 0.0, controls[:, 3])
    return controls
