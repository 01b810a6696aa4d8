"""The ament_python build of ddr_escape_ros: colcon build --packages-select ddr_escape_ros."""

from glob import glob

from setuptools import setup

package_name = "ddr_escape_ros"

setup(
    name=package_name,
    version="0.2.0",
    packages=[package_name],
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
        ("share/" + package_name + "/launch", glob("launch/*.launch.py")),
        ("share/" + package_name + "/config", glob("config/*.yaml")),
    ],
    # ddr-escape is installed with pip (README.md); ROS's build does not resolve it
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="ddr-escape developers",
    maintainer_email="ddr-escape@users.noreply.github.com",
    description="ROS 2 node: the optimal escape of a differential-drive robot (ddr-escape)",
    license="MIT",
    entry_points={
        "console_scripts": [
            "escape_node = ddr_escape_ros.escape_node:main",
        ],
    },
)
