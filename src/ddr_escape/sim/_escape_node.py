"""What a robot's escape node does, without ROS: poses in, a safe twist out, every tick.

The ROS 2 package ``ros2/ddr_escape_ros`` is a thin shell over :class:`EscapeNodeLogic`:
its subscriptions hand the pose messages' fields to :meth:`EscapeNodeLogic.on_pursuer` and
:meth:`EscapeNodeLogic.on_robot`, its timer publishes :meth:`EscapeNodeLogic.tick`'s
command, its ``reset`` service calls :meth:`EscapeNodeLogic.reset`, and on shutdown it
publishes :meth:`EscapeNodeLogic.shutdown`'s zero twist. Everything that can go wrong on a
robot is decided here, where the tests reach it:

* **Stop after the escape.** Once the robot is out of the detection region (distance to the
  centre >= r_d), the command is a zero twist, and stays one until
  :meth:`EscapeNodeLogic.reset`: the game
  is over, and driving on is no part of the optimal play.
* **Stop on stale poses.** A pose is used only while its stamp is within ``pose_timeout``
  seconds of the node's clock (either way: a stamp from the future by more than that is a
  clock fault). Until both poses are fresh the command is a zero twist.
* **Frame ids.** Both poses must be in ``frame_id`` (or, with ``frame_id`` empty, in one
  common frame). A pose in another frame is refused, counted and reported; it is not used.
* **Reset between plays.** :meth:`EscapeNodeLogic.reset` forgets the poses, the escape and
  the dispersal side of the :class:`~ddr_escape.sim.EvaderController`.
* **Parameters.** :meth:`EscapeNodeSettings.from_parameters` takes integers or floats for
  every number (``-p rate_hz:=20`` gives an integer) and refuses anything else with a
  ``ValueError`` naming the parameter.

While driving, the command is :class:`~ddr_escape.sim.EvaderController`'s
sample-and-hold twist for the period 1 / ``rate_hz`` (docs/controllers.md).
"""

from __future__ import annotations

import enum
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import NamedTuple

from ..model._parameters import GameParameters
from ..model._policy import MIN_CONTROL_PERIOD, NODE_DEFAULTS
from ._controllers import EvaderController, yaw_from_quaternion

__all__ = [
    "EscapeNodeLogic",
    "EscapeNodeSettings",
    "NodeCommand",
    "NodeStatus",
    "StampedPosition",
]


class NodeStatus(enum.Enum):
    """Why the node sends the command it sends."""

    DRIVING = "driving"
    """Both poses are fresh: the optimal twist."""
    WAITING = "waiting"
    """A pose has not arrived yet (since the start or the last reset): zero twist."""
    STALE = "stale"
    """A pose is older than ``pose_timeout`` (or stamped in the future): zero twist."""
    ESCAPED = "escaped"
    """The robot is out of the region: zero twist until :meth:`EscapeNodeLogic.reset`."""
    STOPPED = "stopped"
    """After :meth:`EscapeNodeLogic.shutdown`: zero twist for good."""


class NodeCommand(NamedTuple):
    """One tick's command: a ``geometry_msgs/Twist``'s two fields and why."""

    linear_x: float
    """Forward speed, m/s."""
    angular_z: float
    """Turn rate, rad/s, counter-clockwise."""
    status: NodeStatus
    """Why this command."""
    detail: str = ""
    """A sentence for the log (empty while driving)."""

    @property
    def is_zero(self) -> bool:
        """Whether this command stops the robot."""
        return self.linear_x == 0.0 and self.angular_z == 0.0


@dataclass(frozen=True)
class StampedPosition:
    """A pose as a message carries it: a stamp (s), a frame id, a position and a heading."""

    stamp: float
    """s, on the node's clock."""
    frame_id: str
    x: float
    """m."""
    y: float
    """m."""
    theta: float = 0.0
    """Heading, rad, counter-clockwise from the frame's x (the robot's; 0 for the pursuer)."""


def _number(name: str, value: object) -> float:
    # bool is an int subclass, and True is no rate
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ValueError(f"parameter {name} must be a number (an integer or a float), "
                         f"got {value!r}")
    out = float(value)
    if not math.isfinite(out):
        raise ValueError(f"parameter {name} must be finite, got {value!r}")
    return out


@dataclass(frozen=True)
class EscapeNodeSettings:
    """The node's parameters, checked (defaults: :data:`~ddr_escape.model._policy.NODE_DEFAULTS`).

    Parameters
    ----------
    game : GameParameters
        V_r (``evader_speed``, m/s), V_d (``pursuer_speed``, m/s), b (``half_axle``, m)
        and r_d (``detection_radius``, m).
    rate_hz : float
        Control rate, Hz (> 0, at most 1 / ``MIN_CONTROL_PERIOD``).
    pose_timeout : float
        Oldest usable pose, s (> 0).
    frame_id : str
        The world frame of both poses; "" accepts any one common frame.
    """

    game: GameParameters
    rate_hz: float = float(NODE_DEFAULTS["rate_hz"])
    pose_timeout: float = float(NODE_DEFAULTS["pose_timeout"])
    frame_id: str = str(NODE_DEFAULTS["frame_id"])

    def __post_init__(self) -> None:
        rate = _number("rate_hz", self.rate_hz)
        if not (rate > 0 and 1.0 / rate >= MIN_CONTROL_PERIOD):
            raise ValueError(f"parameter rate_hz must be > 0 and <= {1 / MIN_CONTROL_PERIOD:g} "
                             f"Hz, got {self.rate_hz!r}")
        timeout = _number("pose_timeout", self.pose_timeout)
        if not timeout > 0:
            raise ValueError(f"parameter pose_timeout must be > 0 s, got {self.pose_timeout!r}")
        if not isinstance(self.frame_id, str):
            raise ValueError(f"parameter frame_id must be a string, got {self.frame_id!r}")
        object.__setattr__(self, "rate_hz", rate)
        object.__setattr__(self, "pose_timeout", timeout)

    @property
    def period(self) -> float:
        """The control period 1 / ``rate_hz``, s."""
        return 1.0 / self.rate_hz

    @classmethod
    def from_parameters(cls, values: Mapping[str, object]) -> EscapeNodeSettings:
        """Settings from a node's parameter values (missing names take their defaults).

        Parameters
        ----------
        values : mapping
            Names of :data:`~ddr_escape.model._policy.NODE_DEFAULTS` to values: an
            integer or a float for each number, a string for ``frame_id``.

        Raises
        ------
        ValueError
            For an unknown name, a value of the wrong type, or one that breaks a rule
            (the game's rules of :class:`~ddr_escape.model.GameParameters`
            included); the message names the parameter.
        """
        unknown = sorted(set(values) - set(NODE_DEFAULTS))
        if unknown:
            raise ValueError(f"unknown parameter {unknown[0]!r}; the parameters are "
                             f"{', '.join(NODE_DEFAULTS)}")
        got = {**NODE_DEFAULTS, **values}
        game = GameParameters(*(_number(name, got[name]) for name in
                                ("evader_speed", "pursuer_speed", "half_axle",
                                 "detection_radius")))
        return cls(game, rate_hz=_number("rate_hz", got["rate_hz"]),
                   pose_timeout=_number("pose_timeout", got["pose_timeout"]),
                   frame_id=got["frame_id"])  # type: ignore[arg-type]


@dataclass
class _Input:
    """The latest accepted pose of one player and the count of refused ones."""

    pose: StampedPosition | None = None
    refused: int = 0
    last_refusal: str = ""


@dataclass
class EscapeNodeLogic:
    """The escape node's decisions, fed by message fields and a clock (see the module).

    Parameters
    ----------
    settings : EscapeNodeSettings

    Examples
    --------
    >>> from ddr_escape import Game
    >>> node = EscapeNodeLogic(EscapeNodeSettings(Game.paper()))
    >>> node.on_pursuer(10.0, "map", (1.0, 0.5))
    True
    >>> node.on_robot(10.0, "map", (0.0, 0.0), (0.0, 0.0, 0.0, 1.0))
    True
    >>> node.tick(10.02).status.value
    'driving'
    >>> node.tick(11.0).status.value  # half a second without new poses
    'stale'
    """

    settings: EscapeNodeSettings
    controller: EvaderController = field(init=False)
    escaped: bool = field(init=False, default=False)
    stopped: bool = field(init=False, default=False)
    _pursuer: _Input = field(init=False, default_factory=_Input)
    _robot: _Input = field(init=False, default_factory=_Input)

    def __post_init__(self) -> None:
        self.controller = EvaderController(self.settings.game,
                                           control_period=self.settings.period)

    # ------------------------------------------------------------------ inputs
    def on_pursuer(self, stamp: float, frame_id: str, position: Sequence[float]) -> bool:
        """Take the region's centre (m) stamped ``stamp`` (s); False if refused (frame)."""
        x, y = (float(v) for v in tuple(position)[:2])
        return self._accept(self._pursuer, "pursuer", StampedPosition(
            float(stamp), frame_id, x, y))

    def on_robot(self, stamp: float, frame_id: str, position: Sequence[float],
                 orientation: Sequence[float]) -> bool:
        """Take the robot's position (m) and orientation quaternion (x, y, z, w).

        Returns False if the pose is refused (its frame, or a zero quaternion).
        """
        x, y = (float(v) for v in tuple(position)[:2])
        try:
            theta = yaw_from_quaternion(*orientation)
        except (TypeError, ValueError) as exc:
            self._robot.refused += 1
            self._robot.last_refusal = f"robot pose refused: {exc}"
            return False
        return self._accept(self._robot, "robot", StampedPosition(
            float(stamp), frame_id, x, y, theta))

    def _accept(self, slot: _Input, who: str, pose: StampedPosition) -> bool:
        want = self.settings.frame_id
        other = self._robot if slot is self._pursuer else self._pursuer
        if not want and other.pose is not None:
            want = other.pose.frame_id  # "" : any frame, but one for both poses
        if want and pose.frame_id != want:
            slot.refused += 1
            slot.last_refusal = (f"{who} pose refused: frame {pose.frame_id!r}, expected "
                                 f"{want!r}")
            return False
        if not all(math.isfinite(v) for v in (pose.stamp, pose.x, pose.y, pose.theta)):
            slot.refused += 1
            slot.last_refusal = f"{who} pose refused: not finite"
            return False
        slot.pose = pose
        return True

    @property
    def refused(self) -> dict[str, int]:
        """How many poses of each player were refused since the start."""
        return {"pursuer": self._pursuer.refused, "robot": self._robot.refused}

    @property
    def last_refusal(self) -> str:
        """Why the latest refused pose was refused ("" if none)."""
        return self._robot.last_refusal or self._pursuer.last_refusal

    # ------------------------------------------------------------------ output
    def tick(self, now: float) -> NodeCommand:
        """The command at time ``now`` (s, the clock of the poses' stamps)."""
        if self.stopped:
            return NodeCommand(0.0, 0.0, NodeStatus.STOPPED, "the node has shut down")
        if self.escaped:
            return NodeCommand(0.0, 0.0, NodeStatus.ESCAPED,
                               "the robot has escaped; reset for a new play")
        p, r = self._pursuer.pose, self._robot.pose
        if p is None or r is None:
            missing = " and ".join(n for n, q in (("pursuer", p), ("robot", r)) if q is None)
            return NodeCommand(0.0, 0.0, NodeStatus.WAITING, f"no {missing} pose yet")
        timeout = self.settings.pose_timeout
        for who, pose in (("pursuer", p), ("robot", r)):
            age = float(now) - pose.stamp
            if not abs(age) <= timeout:  # NaN too
                return NodeCommand(0.0, 0.0, NodeStatus.STALE,
                                   f"{who} pose is {age:.3g} s old (pose_timeout {timeout:g} s)")
        if math.hypot(p.x - r.x, p.y - r.y) >= self.settings.game.detection_radius:
            self.escaped = True
            return NodeCommand(0.0, 0.0, NodeStatus.ESCAPED,
                               "the robot has escaped; reset for a new play")
        v, omega = self.controller.twist((p.x, p.y), (r.x, r.y, r.theta))
        return NodeCommand(v, omega, NodeStatus.DRIVING)

    def reset(self) -> None:
        """A new play: forget the poses, the escape and the dispersal side."""
        self.controller.reset()
        self.escaped = False
        self._pursuer.pose = None
        self._robot.pose = None

    def shutdown(self) -> NodeCommand:
        """The last command (a zero twist); every later tick is a zero twist too."""
        self.stopped = True
        return NodeCommand(0.0, 0.0, NodeStatus.STOPPED, "the node has shut down")
