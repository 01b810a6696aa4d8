"""The ddr_escape node: a thin rclpy shell over ddr_escape.sim.EscapeNodeLogic.

Subscribes to ``pursuer/pose`` (the detection region's centre) and ``robot/pose`` (the
robot), both ``geometry_msgs/PoseStamped``; publishes ``geometry_msgs/Twist`` on
``cmd_vel`` every 1 / ``rate_hz`` s; offers ``~/reset`` (``std_srvs/Trigger``) for a new
play. What it publishes and why (the escape, stale poses, frame ids, shutdown) is decided by
the library class, which the library's tests cover without ROS; this file only moves message
fields in and out. Parameters: ddr_escape.model.NODE_DEFAULTS (config/escape_params.yaml).

    ros2 run ddr_escape_ros escape_node --ros-args -p rate_hz:=20 -p half_axle:=0.16
"""

from __future__ import annotations

import sys

import rclpy
from geometry_msgs.msg import PoseStamped, Twist
from rcl_interfaces.msg import ParameterDescriptor
from rclpy.node import Node
from std_srvs.srv import Trigger

from ddr_escape.model import NODE_DEFAULTS
from ddr_escape.sim import EscapeNodeLogic, EscapeNodeSettings, NodeStatus


def _seconds(stamp) -> float:
    """A builtin_interfaces/Time (or the clock's Time message) in seconds."""
    return stamp.sec + stamp.nanosec * 1e-9


class EscapeNode(Node):
    """Poses in, the optimal (or a zero) twist out, at a fixed rate."""

    def __init__(self) -> None:
        super().__init__("ddr_escape")
        # dynamic typing: `-p rate_hz:=20` (an integer) must work as well as 20.0
        dynamic = ParameterDescriptor(dynamic_typing=True)
        for name, default in NODE_DEFAULTS.items():
            self.declare_parameter(name, default, dynamic)
        values = {name: self.get_parameter(name).value for name in NODE_DEFAULTS}
        self.logic = EscapeNodeLogic(EscapeNodeSettings.from_parameters(values))
        self._status: NodeStatus | None = None
        self.publisher = self.create_publisher(Twist, "cmd_vel", 10)
        self.create_subscription(PoseStamped, "pursuer/pose", self._on_pursuer, 10)
        self.create_subscription(PoseStamped, "robot/pose", self._on_robot, 10)
        self.create_service(Trigger, "~/reset", self._on_reset)
        self.create_timer(self.logic.settings.period, self._tick)

    def _now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def _on_pursuer(self, msg: PoseStamped) -> None:
        p = msg.pose.position
        if not self.logic.on_pursuer(_seconds(msg.header.stamp), msg.header.frame_id,
                                     (p.x, p.y)):
            self.get_logger().warning(self.logic.last_refusal, throttle_duration_sec=2.0)

    def _on_robot(self, msg: PoseStamped) -> None:
        p, q = msg.pose.position, msg.pose.orientation
        if not self.logic.on_robot(_seconds(msg.header.stamp), msg.header.frame_id,
                                   (p.x, p.y), (q.x, q.y, q.z, q.w)):
            self.get_logger().warning(self.logic.last_refusal, throttle_duration_sec=2.0)

    def _publish(self, linear_x: float, angular_z: float) -> None:
        msg = Twist()
        msg.linear.x = float(linear_x)
        msg.angular.z = float(angular_z)
        self.publisher.publish(msg)

    def _tick(self) -> None:
        cmd = self.logic.tick(self._now())
        self._publish(cmd.linear_x, cmd.angular_z)
        if cmd.status is not self._status:  # log each change of status once
            self._status = cmd.status
            text = cmd.status.value + (f": {cmd.detail}" if cmd.detail else "")
            self.get_logger().info(text)

    def _on_reset(self, request: Trigger.Request, response: Trigger.Response):
        self.logic.reset()
        self._publish(0.0, 0.0)
        response.success = True
        response.message = "reset: waiting for fresh poses of a new play"
        return response

    def stop(self) -> None:
        """Publish the last, zero twist (shutdown)."""
        cmd = self.logic.shutdown()
        self._publish(cmd.linear_x, cmd.angular_z)


def main(args: list[str] | None = None) -> int:
    """Spin the node until Ctrl-C; stop the robot on the way out."""
    rclpy.init(args=args)
    try:
        node = EscapeNode()
    except ValueError as exc:  # a bad parameter: one line, no traceback
        print(f"ddr_escape: {exc}", file=sys.stderr)
        rclpy.try_shutdown()
        return 2
    try:
        rclpy.spin(node)
    except KeyboardInterrupt:
        pass
    finally:
        try:
            node.stop()
        except Exception:  # noqa: BLE001 - the context may be gone already (signal)
            pass
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
