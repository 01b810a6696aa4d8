"""The robot node's logic without ROS (ddr_escape.sim._escape_node): stop, stale, frames, reset.

The ROS 2 package (ros2/ddr_escape_ros) is a thin shell over this class; rclpy is not
needed here. A closed loop drives a simulated robot with the node's commands at its rate.
"""

from __future__ import annotations

import math

import pytest

from ddr_escape import EvaderController, Game
from ddr_escape.model._policy import NODE_DEFAULTS
from ddr_escape.sim._controllers import twist_from_poses
from ddr_escape.sim._escape_node import (
    EscapeNodeLogic,
    EscapeNodeSettings,
    NodeStatus,
)

GAME = Game.paper()
UP = (0.0, 0.0, math.sin(math.pi / 4), math.cos(math.pi / 4))  # heading +y


def _quaternion(theta: float) -> tuple[float, float, float, float]:
    return (0.0, 0.0, math.sin(theta / 2), math.cos(theta / 2))


def _node(**kwargs) -> EscapeNodeLogic:
    return EscapeNodeLogic(EscapeNodeSettings.from_parameters(kwargs))


# ---------------------------------------------------------------------- parameters
def test_integer_and_float_parameters_are_the_same_settings():
    a = EscapeNodeSettings.from_parameters({"rate_hz": 20, "half_axle": 1, "pose_timeout": 1})
    b = EscapeNodeSettings.from_parameters({"rate_hz": 20.0, "half_axle": 1.0,
                                            "pose_timeout": 1.0})
    assert a == b and a.period == 0.05 and type(a.rate_hz) is float
    default = EscapeNodeSettings.from_parameters({})
    assert default.game.as_dict() == {k: NODE_DEFAULTS[k] for k in GAME.as_dict()}
    assert (default.rate_hz, default.pose_timeout, default.frame_id) == (
        NODE_DEFAULTS["rate_hz"], NODE_DEFAULTS["pose_timeout"], NODE_DEFAULTS["frame_id"])


@pytest.mark.parametrize(
    ("values", "words"),
    [
        ({"rate_hz": True}, ["rate_hz", "number"]),
        ({"rate_hz": "20"}, ["rate_hz", "number"]),
        ({"rate_hz": 0}, ["rate_hz", "> 0"]),
        ({"rate_hz": float("nan")}, ["rate_hz", "finite"]),
        ({"pose_timeout": -1}, ["pose_timeout", "> 0"]),
        ({"frame_id": 3}, ["frame_id", "string"]),
        ({"pursuer_speed": 2.0}, ["pursuer_speed"]),
        ({"detection_radius": 0.5}, ["detection_radius"]),
        ({"rate": 20}, ["unknown parameter 'rate'", "rate_hz"]),
    ],
)
def test_bad_parameters_name_themselves(values, words):
    with pytest.raises(ValueError) as info:
        EscapeNodeSettings.from_parameters(values)
    for w in words:
        assert w in str(info.value)


# ---------------------------------------------------------------------- the command
def test_driving_command_is_the_controllers_twist():
    node = _node()
    assert node.on_pursuer(5.0, "map", (1.0, 0.5, 0.0))
    assert node.on_robot(5.0, "map", (0.2, -0.1, 0.0), _quaternion(1.2))
    cmd = node.tick(5.01)
    assert cmd.status is NodeStatus.DRIVING and cmd.detail == ""
    ref = EvaderController(GAME, control_period=1 / NODE_DEFAULTS["rate_hz"])
    want = twist_from_poses(ref, (1.0, 0.5), (0.2, -0.1), _quaternion(1.2))
    assert (cmd.linear_x, cmd.angular_z) == want and not cmd.is_zero


def test_waiting_until_both_poses_and_stale_poses_stop_the_robot():
    node = _node(pose_timeout=0.2)
    assert node.tick(0.0).status is NodeStatus.WAITING
    node.on_pursuer(1.0, "map", (1.0, 0.5))
    cmd = node.tick(1.0)
    assert cmd.status is NodeStatus.WAITING and "robot" in cmd.detail and cmd.is_zero
    node.on_robot(1.0, "map", (0.0, 0.0), UP)
    assert node.tick(1.2).status is NodeStatus.DRIVING  # exactly pose_timeout old: usable
    late = node.tick(1.2000001)
    assert late.status is NodeStatus.STALE and late.is_zero and "0.2" in late.detail
    node.on_pursuer(1.3, "map", (1.0, 0.5))  # the robot's pose is still old
    assert node.tick(1.3).status is NodeStatus.STALE
    node.on_robot(1.3, "map", (0.0, 0.0), UP)
    assert node.tick(1.3).status is NodeStatus.DRIVING
    future = node.tick(1.0)  # stamps 0.3 s ahead of the clock: a clock fault
    assert future.status is NodeStatus.STALE and future.is_zero
    assert node.tick(float("nan")).status is NodeStatus.STALE


def test_frames_are_checked_and_refusals_counted():
    node = _node()
    assert not node.on_pursuer(1.0, "odom", (1.0, 0.5))
    assert node.refused == {"pursuer": 1, "robot": 0}
    assert "frame 'odom', expected 'map'" in node.last_refusal
    assert not node.on_robot(1.0, "map", (0.0, 0.0), (0.0, 0.0, 0.0, 0.0))  # zero quaternion
    assert not node.on_robot(1.0, "map", (float("nan"), 0.0), UP)
    assert node.refused == {"pursuer": 1, "robot": 2}
    node.on_robot(1.0, "map", (0.0, 0.0), UP)
    assert node.tick(1.0).status is NodeStatus.WAITING  # the refused pursuer pose is unused
    # frame_id "": any frame, but one frame for both poses
    anyframe = _node(frame_id="")
    assert anyframe.on_robot(1.0, "odom", (0.0, 0.0), UP)
    assert not anyframe.on_pursuer(1.0, "map", (1.0, 0.5))
    assert anyframe.on_pursuer(1.0, "odom", (1.0, 0.5))
    assert anyframe.tick(1.0).status is NodeStatus.DRIVING


def _closed_loop(node: EscapeNodeLogic, start_robot, pursuer, t0: float, steps: int):
    """Drive a unicycle with the node's commands (held for a period, 20 sub-steps);
    the pursuer stands still. Returns (escape time or None, commands)."""
    x, y, th = start_robot
    period = node.settings.period
    commands = []
    t = t0
    for _ in range(steps):
        node.on_pursuer(t, "map", pursuer)
        node.on_robot(t, "map", (x, y), _quaternion(th))
        cmd = node.tick(t)
        commands.append(cmd)
        if cmd.status is NodeStatus.ESCAPED:
            return t - t0, commands
        h = period / 20
        for _ in range(20):
            x += cmd.linear_x * math.cos(th) * h
            y += cmd.linear_x * math.sin(th) * h
            th += cmd.angular_z * h
        t += period
    return None, commands


def test_the_robot_stops_after_the_escape_until_a_reset():
    node = _node(rate_hz=20)
    pursuer = (0.3, 1.0)  # reduced state (0.3, 1.0) for a robot at the origin heading +y
    v0 = float(GAME.value(0.3, 1.0))
    escape, commands = _closed_loop(node, (0.0, 0.0, math.pi / 2), pursuer, 100.0, 400)
    assert escape is not None
    # against a pursuer that stands still the optimal robot is no slower than V(s0),
    # give or take a control period (the escape is seen at the next tick)
    assert escape <= v0 + node.settings.period + 1e-9
    assert all(c.status is NodeStatus.DRIVING for c in commands[:-1])
    # latched: even poses back inside the region give zero twists
    node.on_pursuer(200.0, "map", pursuer)
    node.on_robot(200.0, "map", (0.0, 0.0), UP)
    cmd = node.tick(200.0)
    assert cmd.status is NodeStatus.ESCAPED and cmd.is_zero and "reset" in cmd.detail
    node.reset()
    assert node.tick(200.0).status is NodeStatus.WAITING  # the old poses are forgotten
    assert node.controller.side is None  # and the dispersal side
    again, _ = _closed_loop(node, (0.0, 0.0, math.pi / 2), pursuer, 300.0, 400)
    assert again == pytest.approx(escape, abs=1e-9)  # the same play again


def test_shutdown_sends_zero_for_good():
    node = _node()
    node.on_pursuer(1.0, "map", (1.0, 0.5))
    node.on_robot(1.0, "map", (0.0, 0.0), UP)
    assert node.tick(1.0).status is NodeStatus.DRIVING
    last = node.shutdown()
    assert last.is_zero and last.status is NodeStatus.STOPPED
    assert node.tick(1.01).status is NodeStatus.STOPPED and node.tick(1.01).is_zero
