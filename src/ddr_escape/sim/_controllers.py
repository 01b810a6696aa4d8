"""Controllers for a robot's control loop: world poses in, commands out.

:class:`EvaderController` turns the pursuer's position and the robot's pose into
wheel speeds (u1, u2) or a twist (v, ω), what a ROS ``geometry_msgs/Twist``
carries; :class:`PursuerController` turns them into the pursuer's world velocity
(v_x, v_y). Both play the optimal feedback of the paper (Secs. IV-V, eq. 13,
through the one-state play :func:`ddr_escape.solution._scalar.play_full`, compiled with
the ``fast`` extra) and add what a real loop needs:

**Dispersal-side memory (hysteresis).** On the dispersal surface y = 0 (the
reduced x-axis) two plays are optimal: toward the usable arc at y > 0 or at
y < 0. Measurement noise that moves the state back and forth across the axis
would make the optimal feedback chatter between them (turn left, turn right,
...). A controller chooses a side the first time it is asked (the sign of y, or
``dispersal`` on the axis itself) and keeps it while the measured y stays within
``hysteresis`` (m) on the other side; there it plays the chosen side's optimal
control *of the axis*, (x, 0). Only a measurement more than ``hysteresis`` beyond
the axis switches the side. ``reset()`` forgets the choice (a new play).

The cost of the memory is bounded: inside the band the controller plays the
control of a state at most ``hysteresis`` away, so by the Lipschitz continuity of
V its loss is of the order of ``hysteresis`` times the gradient's norm; and the
chosen side's controls move the state away from the axis into the chosen side
(that is what makes the axis a dispersal surface), so the band is crossed once.

**Sample-and-hold (evader).** With a ``control_period`` T the command is held for
T. The optimal continuous play from a state of the rotation region rotates in
place for τ (the remaining rotation time) at rate ω = ±V_r/b, then translates
at u_t = ∓V_r. Holding the rotation command for a whole period with τ < T
overshoots the switch by T - τ; holding the translation starts it with a heading
error ω τ. The controller holds instead the *time average of the optimal
controls over the period*::

    α = min(τ / T, 1),   (u1, u2) = α (-ω b, ω b) + (1 - α) (u_t, u_t).

This command is admissible (a convex combination of admissible ones). Since the
heading rate (u2 - u1)/(2b) is linear in the controls, the held command turns the
robot by exactly α T ω = τ ω over the period: the heading at the end of the period
is the one the continuous play has there, and the path length, V_r (T - τ), is the
same too. Only the position differs, by the gap between an arc and a turn followed
by a straight line: at most V_r (T - τ) · |ω| τ / 2 <= V_r² T² / (8 b). So the hold
costs O(T²) at the switch instead of the O(T) of holding the rotation (or the
translation) for the whole period; away from the switch (α = 1 or τ = 0) the
command is the optimal feedback itself. docs/controllers.md has the details and
the tests (tests/sim/test_controllers.py) check the gain.

The pursuer's optimal play is a straight line at V_d^max (eq. 13): its command
is constant along optimal play, so holding it costs nothing and
:class:`PursuerController` needs no correction; it accepts ``control_period``
for symmetry and reports it.

Both controllers are also strategies of the simulator: calling one with
``(t, state)`` returns its command (wheel speeds, or speed and world heading).
:func:`twist_from_poses` turns pose messages' fields into the Twist's (linear.x,
angular.z); the whole node without ROS (stale poses, frames, the stop after the escape) is
:class:`ddr_escape.sim.EscapeNodeLogic`, under the ROS 2 package
``ros2/ddr_escape_ros``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING

from ..model._constants import TWO_PI
from ..model._validation import check_real_scalar
from ..solution._scalar import play_full
from ..solution._value import Region

if TYPE_CHECKING:
    from ..model._parameters import GameParameters as Game

__all__ = [
    "DEFAULT_HYSTERESIS",
    "EvaderController",
    "PursuerController",
    "twist_from_poses",
    "yaw_from_quaternion",
]

DEFAULT_HYSTERESIS = 0.01
"""Default width of the dispersal-side band, relative to r_d (so 0.02 m in the paper's game)."""


def _pair(name: str, value: object, size: int) -> tuple[float, ...]:
    try:
        items = tuple(value)  # type: ignore[arg-type]
    except TypeError:
        raise ValueError(f"{name} must be {size} real numbers, got {value!r}") from None
    if len(items) != size or isinstance(value, str | bytes):
        raise ValueError(f"{name} must be {size} real numbers, got {value!r}")
    out = tuple(check_real_scalar(name, v) for v in items)
    if not all(math.isfinite(v) for v in out):
        raise ValueError(f"{name} must be {size} finite real numbers, got {value!r}")
    return out


class _SideMemory:
    """The dispersal-side choice and its hysteresis band (see the module docstring)."""

    def __init__(self, game: Game, dispersal: str, hysteresis: float | None) -> None:
        if dispersal not in ("upper", "lower"):
            raise ValueError(f"dispersal must be 'upper' or 'lower', got {dispersal!r}")
        if hysteresis is None:
            hysteresis = DEFAULT_HYSTERESIS * game.detection_radius
        hysteresis = check_real_scalar("hysteresis", hysteresis)
        if not (math.isfinite(hysteresis) and hysteresis >= 0):
            raise ValueError(f"hysteresis must be finite and >= 0 m, got {hysteresis!r}")
        self.game = game
        self.dispersal = dispersal
        self.hysteresis = hysteresis
        self.side = 0  # 0: not chosen yet; +1 upper, -1 lower

    def reset(self) -> None:
        self.side = 0

    def effective(self, y: float) -> tuple[float, str]:
        """(the y to solve at, the dispersal choice) after updating the memory with y."""
        if self.side == 0:
            self.side = 1 if y > 0 else -1 if y < 0 else (1 if self.dispersal == "upper" else -1)
        elif self.side * y < -self.hysteresis:
            self.side = -self.side
        choice = "upper" if self.side > 0 else "lower"
        if self.side * y < 0:
            return 0.0, choice  # inside the band: the chosen side's control of the axis
        return y, choice


class _Controller:
    """What both controllers share: the game, the side memory, the reduced state."""

    name = "controller"

    def __init__(
        self,
        game: Game,
        control_period: float | None = None,
        *,
        dispersal: str = "upper",
        hysteresis: float | None = None,
    ) -> None:
        if control_period is not None:
            control_period = check_real_scalar("control_period", control_period)
            if not (math.isfinite(control_period) and control_period > 0):
                raise ValueError(f"control_period must be finite and > 0 s, got {control_period!r}")
        self.game = game
        self.control_period = control_period
        self._memory = _SideMemory(game, dispersal, hysteresis)

    @property
    def side(self) -> str | None:
        """The dispersal side chosen so far: "upper", "lower", or None before the first call."""
        return {0: None, 1: "upper", -1: "lower"}[self._memory.side]

    @property
    def hysteresis(self) -> float:
        """Width of the dispersal-side band, m."""
        return self._memory.hysteresis

    def reset(self) -> None:
        """Forget the dispersal side (call it when a new play starts)."""
        self._memory.reset()

    def _solve(self, pursuer_xy: Sequence[float], evader_pose: Sequence[float]):
        xp, yp = _pair("pursuer_xy", pursuer_xy, 2)
        xe, ye, th = _pair("evader_pose", evader_pose, 3)
        dx, dy = xp - xe, yp - ye
        sn, cs = math.sin(th), math.cos(th)
        x, y = dx * sn - dy * cs, dx * cs + dy * sn  # eq. (2)
        y_eff, choice = self._memory.effective(y)
        # one state: the per-state kernel (compiled when ready), as feedback() does
        _, region, u1, u2, v1, v2, rotation, terminal = play_full(self.game, x, y_eff, choice)
        return (region, rotation, terminal), (u1, u2, v1, v2), th


class EvaderController(_Controller):
    """The robot's optimal controller for a control loop (world poses in, wheels or twist out).

    Parameters
    ----------
    game : Game
    control_period : float, optional
        Sample-and-hold period T, s (> 0): the command is the time average of the
        optimal controls over the next period (module docstring). None (default)
        for continuous feedback.
    dispersal : {"upper", "lower"}, optional
        The side chosen when the first state lies exactly on the dispersal surface.
    hysteresis : float, optional
        Width of the dispersal-side band, m (>= 0). Default
        :data:`DEFAULT_HYSTERESIS` × r_d. Choose it above the noise of the
        measured reduced y (position noise plus distance times heading noise).

    Examples
    --------
    >>> from ddr_escape import EvaderController, Game
    >>> ctrl = EvaderController(Game.paper(), control_period=0.05)
    >>> v, omega = ctrl.twist((1.0, 0.5), (0.0, 0.0, 1.2))
    """

    name = "evader-controller"

    def wheels(
        self, pursuer_xy: Sequence[float], evader_pose: Sequence[float]
    ) -> tuple[float, float]:
        """Left and right wheel speeds (u1, u2), m/s.

        Parameters
        ----------
        pursuer_xy : (float, float)
            The detection region's centre in the world, m.
        evader_pose : (float, float, float)
            The robot's position (m) and heading (rad, counter-clockwise from world x).
        """
        (region, tau, terminal), (u1, u2, _, _), _ = self._solve(pursuer_xy, evader_pose)
        if self.control_period is None or not tau > 0:
            return u1, u2
        if region == Region.ESCAPED:
            return u1, u2
        vr = self.game.evader_speed
        u_t = -math.copysign(vr, math.cos(terminal))
        alpha = min(tau / self.control_period, 1.0)
        # the time average of rotate-for-tau-then-translate over the period
        return alpha * u1 + (1 - alpha) * u_t, alpha * u2 + (1 - alpha) * u_t

    def twist(
        self, pursuer_xy: Sequence[float], evader_pose: Sequence[float]
    ) -> tuple[float, float]:
        """Forward speed v = (u1 + u2)/2 (m/s) and turn rate ω = (u2 - u1)/(2b) (rad/s, CCW)."""
        u1, u2 = self.wheels(pursuer_xy, evader_pose)
        return 0.5 * (u1 + u2), (u2 - u1) / (2.0 * self.game.half_axle)

    def __call__(self, t: float, state: Sequence[float]) -> tuple[float, float]:
        """The simulator's strategy interface: (u1, u2) at the realistic state."""
        xp, yp, xe, ye, th = (float(v) for v in state)
        return self.wheels((xp, yp), (xe, ye, th))


class PursuerController(_Controller):
    """The pursuer's optimal controller: world velocity toward the optimal heading (eq. 13).

    Parameters are those of :class:`EvaderController`. The optimal pursuer moves on
    a straight line at V_d^max, so a hold needs no correction.
    """

    name = "pursuer-controller"

    def command(
        self, pursuer_xy: Sequence[float], evader_pose: Sequence[float]
    ) -> tuple[float, float]:
        """Speed v_p (m/s) and world heading ψ_p (rad in [0, 2π), counter-clockwise from x)."""
        _, (_, _, v1, v2), th = self._solve(pursuer_xy, evader_pose)
        return v1, (th - v2) % TWO_PI

    def velocity(
        self, pursuer_xy: Sequence[float], evader_pose: Sequence[float]
    ) -> tuple[float, float]:
        """The pursuer's world velocity (v_x, v_y), m/s; arguments as in ``wheels``."""
        speed, psi = self.command(pursuer_xy, evader_pose)
        return speed * math.cos(psi), speed * math.sin(psi)

    def __call__(self, t: float, state: Sequence[float]) -> tuple[float, float]:
        """The simulator's strategy interface: (speed, world heading) at the realistic state."""
        xp, yp, xe, ye, th = (float(v) for v in state)
        return self.command((xp, yp), (xe, ye, th))


def yaw_from_quaternion(x: float, y: float, z: float, w: float) -> float:
    """The heading (rad, counter-clockwise about +z) of an orientation quaternion.

    The yaw of the ZYX Euler angles, atan2(2(wz + xy), 1 - 2(y² + z²)), as a ROS
    ``geometry_msgs/Quaternion`` of a planar pose carries it.
    """
    x, y, z, w = _pair("quaternion", (x, y, z, w), 4)
    if x == y == z == w == 0:
        raise ValueError("quaternion must not be zero")
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def twist_from_poses(
    controller: EvaderController,
    pursuer_position: Sequence[float],
    evader_position: Sequence[float],
    evader_orientation: Sequence[float],
) -> tuple[float, float]:
    """The Twist a ROS node publishes: (linear.x m/s, angular.z rad/s) from pose fields.

    Parameters
    ----------
    controller : EvaderController
    pursuer_position : (x, y) or (x, y, z)
        The pursuer's position, m (z is ignored).
    evader_position : (x, y) or (x, y, z)
        The robot's position, m (z is ignored).
    evader_orientation : (x, y, z, w)
        The robot's orientation quaternion.
    """
    pp = tuple(pursuer_position)[:2]
    ep = tuple(evader_position)[:2]
    theta = yaw_from_quaternion(*evader_orientation)
    return controller.twist(pp, (*ep, theta))
