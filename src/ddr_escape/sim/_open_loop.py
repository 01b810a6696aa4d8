"""Open-loop strategies: controls that depend on time only, constant between switch times.

:class:`ConstantPursuer` runs a straight line; :class:`PiecewiseConstantEvader` and
:class:`PiecewiseConstantPursuer` hold given controls between declared switch times
(their ``breakpoints``, which the continuous-time engine hits exactly). Re-exported by
:mod:`ddr_escape.sim._strategies`.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, ClassVar

import numpy as np

from ..model._validation import check_real_scalar
from ._strategy import Strategy

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

__all__ = ["ConstantPursuer", "PiecewiseConstantEvader", "PiecewiseConstantPursuer"]


class ConstantPursuer(Strategy):
    """Constant speed (m/s) and world heading (rad): a straight line.

    Parameters
    ----------
    speed : float
        v_p, m/s (clipped to [0, V_d^max] by the play).
    heading : float
        ψ_p, rad, counter-clockwise from the world x-axis.
    """

    role = "pursuer"

    def __init__(self, speed: float, heading: float) -> None:
        self.speed = check_real_scalar("speed", speed)
        self.heading = check_real_scalar("heading", heading)
        self.name = f"constant(speed={self.speed:.6g}, heading={self.heading:.6g})"

    def one(self, t: float, state: ArrayLike) -> tuple[float, float]:
        return self.speed, self.heading

    def many(self, t: float, states: np.ndarray) -> np.ndarray:
        return np.tile([self.speed, self.heading], (states.shape[0], 1))


def _check_schedule(times: Sequence[float], n: int, what: str) -> np.ndarray:
    ts = np.asarray(times, dtype=float).ravel()
    if ts.size != n - 1:
        raise ValueError(
            f"times must have one entry fewer than {what} ({n - 1}), got {ts.size}"
        )
    if not np.all(np.isfinite(ts)) or np.any(np.diff(ts) <= 0) or (ts.size and ts[0] <= 0):
        raise ValueError("times must be finite, > 0 and strictly increasing")
    return ts


class _PiecewiseConstant(Strategy):
    """Open-loop controls, constant between switch times (the ``breakpoints``)."""

    _what: ClassVar[str] = "controls"
    timeless = False

    def __init__(self, times: Sequence[float], values: Sequence[tuple[float, float]]) -> None:
        self.values = np.asarray(values, dtype=float).reshape(-1, 2)
        self.breakpoints = _check_schedule(times, len(self.values), self._what)
        self.name = f"piecewise-{self.role}({len(self.values)} pieces)"

    def one(self, t: float, state: ArrayLike) -> tuple[float, float]:
        k = int(np.searchsorted(self.breakpoints, t, side="right"))
        return float(self.values[k, 0]), float(self.values[k, 1])

    def many(self, t: float, states: np.ndarray) -> np.ndarray:
        return np.tile(self.one(t, states[0]) if len(states) else (0.0, 0.0),
                       (states.shape[0], 1))


class PiecewiseConstantEvader(_PiecewiseConstant):
    """Open-loop wheel speeds, constant between switch times.

    Parameters
    ----------
    times : sequence of float
        Switch times t_1 < t_2 < ... (s, > 0); one fewer than ``wheels``.
    wheels : sequence of (u1, u2)
        Wheel speeds (m/s) on [0, t_1), [t_1, t_2), ..., [t_last, ∞).
    """

    role = "evader"
    _what = "wheels"

    def __init__(self, times: Sequence[float], wheels: Sequence[tuple[float, float]]) -> None:
        super().__init__(times, wheels)
        self.wheels = self.values


class PiecewiseConstantPursuer(_PiecewiseConstant):
    """Open-loop pursuer controls, constant between switch times.

    Parameters
    ----------
    times : sequence of float
        Switch times (s, > 0, increasing); one fewer than ``controls``.
    controls : sequence of (speed, heading)
        Speed (m/s) and world heading (rad) on each interval.
    """

    role = "pursuer"
    _what = "controls"

    def __init__(self, times: Sequence[float], controls: Sequence[tuple[float, float]]) -> None:
        super().__init__(times, controls)
        self.controls = self.values
