<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>ddr_escape_ros</name>
  <version>0.2.0</version>
  <description>
    A ROS 2 node that drives a differential-drive robot out of a circular detection region
    with the exact optimal strategy of ddr-escape (Ruiz, arXiv 2501.18899): poses in,
    geometry_msgs/Twist out; it stops after the escape, on shutdown and on stale poses.
  </description>
  <maintainer email="ddr-escape@users.noreply.github.com">ddr-escape developers</maintainer>
  <license>MIT</license>
  <url type="website">https://github.com/ddr-escape/ddr-escape</url>
  <url type="bugtracker">https://github.com/ddr-escape/ddr-escape/issues</url>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <!-- ddr-escape itself is a pip package (no rosdep key): pip install ddr-escape, or the
       repository, into the Python that ROS 2 runs (README.md of this package). Its
       dependencies have rosdep keys: -->
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
