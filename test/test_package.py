"""Package layout a ROS 2 Jazzy user expects, and a control core free of ROS."""

import configparser
import re
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]


def test_ament_python_layout():
    assert (ROOT / "resource" / "cfontsm_ros").is_file()
    pkg = ET.parse(ROOT / "package.xml").getroot()
    assert pkg.get("format") == "3"
    assert pkg.findtext("name") == "cfontsm_ros"
    assert pkg.find("export/build_type").text == "ament_python"
    cfg = configparser.ConfigParser()
    cfg.read(ROOT / "setup.cfg")
    assert cfg["develop"]["script_dir"] == "$base/lib/cfontsm_ros"
    assert cfg["install"]["install_scripts"] == "$base/lib/cfontsm_ros"


def test_runtime_dependencies_declared_in_both_places():
    pkg = ET.parse(ROOT / "package.xml").getroot()
    exec_deps = {e.text for e in pkg.findall("exec_depend")}
    setup = (ROOT / "setup.py").read_text()
    rosdep_to_pip = {"python3-numpy": "numpy", "python3-scipy": "scipy", "python3-yaml": "PyYAML",
                     "python3-matplotlib": "matplotlib", "python3-can": "python-can",
                     "canopen-pip": "canopen"}  # keys of rosdistro's rosdep/python.yaml
    for rosdep, pip_name in rosdep_to_pip.items():
        assert rosdep in exec_deps and f'"{pip_name}' in setup
    # every ROS package the nodes import: rosdep key in package.xml, PyPI wheel in the ros extra
    imported = {m.group(1) for f in (ROOT / "cfontsm_ros").rglob("*.py")
                for m in re.finditer(r"^\s*(?:from|import) (rclpy|\w+_(?:msgs|srvs|interfaces))\b",
                                     f.read_text(), re.MULTILINE)}
    assert {"rclpy", "sensor_msgs", "builtin_interfaces", "rcl_interfaces"} <= imported, imported
    for name in imported:
        assert name in exec_deps and f'"ros-jazzy-{name.replace("_", "-")}' in setup, name
    readme = (ROOT / "README.md").read_text()
    for pip_name in ("rosbags", "python-can-remote"):  # no rosdep key: named in package.xml, pip-installed
        assert f'"{pip_name}' in setup and pip_name in (ROOT / "package.xml").read_text()
        assert "pip install rosbags python-can-remote" in readme


def test_control_core_imports_no_ros():
    code = ("import sys, cfontsm_ros.control, cfontsm_ros.plant, cfontsm_ros.sim, cfontsm_ros.bridge, "
            "cfontsm_ros.can.emulator, cfontsm_ros.can.mit_drives; "
            "bad = [m for m in sys.modules if m.split('.')[0] in ('rclpy', 'rcl_interfaces')]; "
            "sys.exit(1 if bad else 0)")
    assert subprocess.run([sys.executable, "-c", code], cwd=ROOT).returncode == 0


def test_config_files_are_ros_parameter_files():
    from cfontsm_ros.control import CONTROLLERS

    doc = yaml.safe_load((ROOT / "config" / "controller.yaml").read_text())
    assert doc["controller"]["ros__parameters"]["controller_type"] in CONTROLLERS
    for kind in CONTROLLERS:
        gains = yaml.safe_load((ROOT / "config" / "gains" / f"{kind}.yaml").read_text())
        assert set(gains["controller"]["ros__parameters"]) == {kind}


def test_launch_files_compile_and_name_installed_executables():
    import py_compile
    import re

    setup = (ROOT / "setup.py").read_text()
    for f in (ROOT / "launch").glob("*.launch.py"):
        py_compile.compile(str(f), doraise=True)
        for exe in re.findall(r'executable="(\w+)"', f.read_text()):
            assert f'"{exe} = ' in setup, (f.name, exe)
