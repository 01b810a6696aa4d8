"""Launch the ddr_escape node with the package's parameter file (or your own).

    ros2 launch ddr_escape_ros escape.launch.py
    ros2 launch ddr_escape_ros escape.launch.py params_file:=/path/to/my_params.yaml
"""

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.substitutions import LaunchConfiguration, PathJoinSubstitution
from launch_ros.actions import Node
from launch_ros.substitutions import FindPackageShare


def generate_launch_description() -> LaunchDescription:
    params_file = DeclareLaunchArgument(
        "params_file",
        default_value=PathJoinSubstitution(
            [FindPackageShare("ddr_escape_ros"), "config", "escape_params.yaml"]),
        description="YAML file of the node's parameters",
    )
    node = Node(
        package="ddr_escape_ros",
        executable="escape_node",
        name="ddr_escape",
        parameters=[LaunchConfiguration("params_file")],
        output="screen",
    )
    return LaunchDescription([params_file, node])
