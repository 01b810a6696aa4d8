"""The ROS 2 package ros2/ddr_escape_ros parses and is wired as colcon expects (no ROS here).

rclpy is not installed, so the node itself is not run: its logic is
ddr_escape.sim.EscapeNodeLogic, tested in tests/sim/test_escape_node.py. What can break without
ROS is checked here: package.xml is format-3 XML of build type ament_python, setup.py names
the entry point and installs the marker, the launch file and the parameters, setup.cfg puts
the executable where ``ros2 run`` looks, the parameter file holds the library's defaults,
and the node declares every parameter with dynamic typing (``-p rate_hz:=20``).
"""

from __future__ import annotations

import ast
import configparser
import xml.etree.ElementTree as ET
from pathlib import Path

import yaml

import ddr_escape
from ddr_escape.model._policy import NODE_DEFAULTS

PKG = Path(__file__).resolve().parents[1] / "ros2" / "ddr_escape_ros"
NAME = "ddr_escape_ros"


def _setup_call() -> dict[str, ast.expr]:
    tree = ast.parse((PKG / "setup.py").read_text(encoding="utf-8"))
    calls = [n for n in ast.walk(tree) if isinstance(n, ast.Call)
             and getattr(n.func, "id", None) == "setup"]
    assert len(calls) == 1
    return {k.arg: k.value for k in calls[0].keywords}


def _literal(node: ast.expr, names: dict[str, str]):
    """A literal of setup.py, with the module's string constants (package_name) and
    ``+`` of strings and ``glob(...)`` (kept as the pattern) evaluated."""
    if isinstance(node, ast.Name):
        return names[node.id]
    if isinstance(node, ast.BinOp) and isinstance(node.op, ast.Add):
        return _literal(node.left, names) + _literal(node.right, names)
    if isinstance(node, ast.Call) and getattr(node.func, "id", None) == "glob":
        return ["glob:" + _literal(node.args[0], names)]
    if isinstance(node, ast.List | ast.Tuple):
        return [_literal(e, names) for e in node.elts]
    if isinstance(node, ast.Dict):
        return {_literal(k, names): _literal(v, names) for k, v in zip(node.keys, node.values,
                                                                      strict=True)}
    return ast.literal_eval(node)


def test_package_xml_is_format_3_ament_python():
    root = ET.parse(PKG / "package.xml").getroot()
    assert root.tag == "package" and root.get("format") == "3"
    assert root.findtext("name") == NAME
    assert root.findtext("version") == ddr_escape.__version__
    assert root.findtext("license") == "MIT"
    assert root.find("maintainer").get("email")
    assert root.findtext("export/build_type") == "ament_python"
    deps = {e.text for e in root.findall("exec_depend")}
    assert {"rclpy", "geometry_msgs", "std_srvs", "rcl_interfaces", "launch",
            "launch_ros"} <= deps


def test_setup_names_the_entry_point_and_installs_the_files():
    names = {"package_name": NAME}
    kw = {k: _literal(v, names) for k, v in _setup_call().items()}
    assert kw["name"] == NAME and kw["packages"] == [NAME]
    assert kw["version"] == ddr_escape.__version__
    scripts = kw["entry_points"]["console_scripts"]
    assert scripts == ["escape_node = ddr_escape_ros.escape_node:main"]
    data = dict((d, tuple(f)) for d, f in kw["data_files"])
    assert data["share/ament_index/resource_index/packages"] == (f"resource/{NAME}",)
    assert data[f"share/{NAME}"] == ("package.xml",)
    assert data[f"share/{NAME}/launch"] == ("glob:launch/*.launch.py",)
    assert data[f"share/{NAME}/config"] == ("glob:config/*.yaml",)
    assert (PKG / "resource" / NAME).is_file()  # the ament index marker
    assert list(PKG.glob("launch/*.launch.py")) and list(PKG.glob("config/*.yaml"))
    # the entry point exists: a module-level main
    node = ast.parse((PKG / NAME / "escape_node.py").read_text(encoding="utf-8"))
    assert "main" in {f.name for f in node.body if isinstance(f, ast.FunctionDef)}
    assert (PKG / NAME / "__init__.py").is_file()


def test_setup_cfg_installs_the_executable_where_ros2_run_looks():
    cfg = configparser.ConfigParser()
    cfg.read(PKG / "setup.cfg")
    assert cfg["develop"]["script_dir"] == f"$base/lib/{NAME}"
    assert cfg["install"]["install_scripts"] == f"$base/lib/{NAME}"


def test_the_parameter_file_holds_the_librarys_defaults():
    (path,) = PKG.glob("config/*.yaml")
    params = yaml.safe_load(path.read_text(encoding="utf-8"))["ddr_escape"]["ros__parameters"]
    assert params == NODE_DEFAULTS


def test_the_launch_file_starts_the_node_with_the_parameter_file():
    text = (PKG / "launch" / "escape.launch.py").read_text(encoding="utf-8")
    tree = ast.parse(text)
    assert "generate_launch_description" in {f.name for f in tree.body
                                             if isinstance(f, ast.FunctionDef)}
    for needle in ('executable="escape_node"', f'package="{NAME}"', '"escape_params.yaml"',
                   'name="ddr_escape"'):
        assert needle in text, needle


def test_the_node_is_a_thin_shell_with_dynamically_typed_parameters():
    text = (PKG / NAME / "escape_node.py").read_text(encoding="utf-8")
    tree = ast.parse(text)
    imported = {a.name if isinstance(n, ast.Import) else n.module
                for n in ast.walk(tree) if isinstance(n, ast.Import | ast.ImportFrom)
                for a in (n.names if isinstance(n, ast.Import) else [n])}
    assert {"ddr_escape.sim", "ddr_escape.model"} <= imported
    assert "ParameterDescriptor(dynamic_typing=True)" in text
    assert "for name, default in NODE_DEFAULTS.items()" in text
    # every decision is the library's: no geometry or timing in the shell
    for word in ("hypot", "pose_timeout", "atan2", "yaw_from_quaternion"):
        assert word not in text, word
    for call in ("logic.tick", "logic.reset", "logic.shutdown", "logic.on_pursuer",
                 "logic.on_robot"):
        assert call in text, call
