"""ROS 2 shell of ddr-escape's robot node (the logic is ddr_escape.sim)."""
