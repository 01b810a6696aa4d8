"""A ROS 2 node that drives the robot out of the detection region (rclpy; not a dependency).

It subscribes to two poses, the detection region's centre (``/pursuer/pose``) and
the robot's (``/robot/pose``), both ``geometry_msgs/PoseStamped`` in one world
frame, and publishes ``geometry_msgs/Twist`` on ``/cmd_vel`` at a fixed rate with
the optimal sample-and-hold command of :class:`ddr_escape.EvaderController`.

Everything that is not ROS (pose fields in, (linear.x, angular.z) out) is
:func:`ddr_escape.sim.controllers.twist_from_poses`, which the tests cover. Run it
in a sourced ROS 2 workspace::

    python examples/ros2_node.py --ros-args -p rate_hz:=20.0 -p half_axle:=0.16
"""

from __future__ import annotations

import rclpy
from geometry_msgs.msg import PoseStamped, Twist
from rclpy.node import Node

from ddr_escape import EvaderController, Game
from ddr_escape.sim.controllers import twist_from_poses


class EscapeNode(Node):
    """Publish the optimal Twist whenever both poses are known."""

    def __init__(self) -> None:
        super().__init__("ddr_escape")
        params = {
            "evader_speed": 1.0,  # V_r^max, m/s (the largest wheel speed)
            "pursuer_speed": 0.6,  # V_d^max, m/s
            "half_axle": 1.0,  # b, m
            "detection_radius": 2.0,  # r_d, m
            "rate_hz": 20.0,  # control rate, Hz: the hold period is 1 / rate_hz s
        }
        for name, default in params.items():
            self.declare_parameter(name, default)
        get = {name: self.get_parameter(name).value for name in params}
        game = Game(get["evader_speed"], get["pursuer_speed"], get["half_axle"],
                    get["detection_radius"])
        period = 1.0 / get["rate_hz"]
        self.controller = EvaderController(game, control_period=period)
        self.pursuer: PoseStamped | None = None
        self.robot: PoseStamped | None = None
        self.create_subscription(PoseStamped, "/pursuer/pose", self._on_pursuer, 10)
        self.create_subscription(PoseStamped, "/robot/pose", self._on_robot, 10)
        self.publisher = self.create_publisher(Twist, "/cmd_vel", 10)
        self.create_timer(period, self._tick)

    def _on_pursuer(self, msg: PoseStamped) -> None:
        self.pursuer = msg

    def _on_robot(self, msg: PoseStamped) -> None:
        self.robot = msg

    def _tick(self) -> None:
        if self.pursuer is None or self.robot is None:
            return
        p, r = self.pursuer.pose, self.robot.pose
        linear_x, angular_z = twist_from_poses(
            self.controller,
            (p.position.x, p.position.y),
            (r.position.x, r.position.y),
            (r.orientation.x, r.orientation.y, r.orientation.z, r.orientation.w),
        )
        msg = Twist()
        msg.linear.x = linear_x
        msg.angular.z = angular_z
        self.publisher.publish(msg)


def main() -> None:
    """Spin the node until Ctrl-C."""
    rclpy.init()
    node = EscapeNode()
    try:
        rclpy.spin(node)
    finally:
        node.destroy_node()
        rclpy.shutdown()


if __name__ == "__main__":
    main()
