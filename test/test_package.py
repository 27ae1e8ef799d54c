"""Package layout a ROS 2 Jazzy user expects, its dependencies declared for rosdep and pip, and an
install that puts the scripts where users look for them (the layers: test_layout)."""

import ast
import configparser
import re
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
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


# rosdep keys (rosdistro's rosdep/python.yaml) of the pip requirements in setup.py
ROSDEP = {"numpy": "python3-numpy", "scipy": "python3-scipy", "PyYAML": "python3-yaml",
          "matplotlib": "python3-matplotlib", "python-can": "python3-can", "canopen": "canopen-pip",
          "rosbags": "python3-rosbags-pip"}
NO_ROSDEP = {"python-can-remote"}  # no key exists: the README has `pip install python-can-remote`


def _setup_requirements() -> tuple[list[str], list[str]]:
    """``(install_requires, the ros extra)`` as written in setup.py, names without versions."""
    tree = ast.parse((ROOT / "setup.py").read_text())
    consts = {t.id: n.value for n in tree.body if isinstance(n, ast.Assign) for t in n.targets
              if isinstance(t, ast.Name)}
    call = next(n for n in ast.walk(tree) if isinstance(n, ast.Call) and getattr(n.func, "id", "") == "setup")
    kw = {k.arg: k.value for k in call.keywords}
    names = [re.split(r"[<>=\[ ]", ast.literal_eval(e))[0] for e in kw["install_requires"].elts]
    extras = kw["extras_require"]
    ros = ast.literal_eval(consts[extras.values[[k.value for k in extras.keys].index("ros")].id])
    return names, [re.split(r"[<>=\[ ]", r)[0] for r in ros]


def test_runtime_dependencies_declared_in_both_places():
    pkg = ET.parse(ROOT / "package.xml").getroot()
    exec_deps = {e.text.strip() for e in pkg.findall("exec_depend")}
    pip, ros = _setup_requirements()
    for name in pip:  # every pip requirement: its rosdep key in package.xml, or none exists
        assert name in NO_ROSDEP or ROSDEP[name] in exec_deps, name
    readme = (ROOT / "README.md").read_text()
    for name in NO_ROSDEP:
        assert name in pip and f"pip install {name}" in readme
    # every ROS package the nodes import: rosdep key in package.xml, PyPI wheel in the ros extra
    imported = {m.group(1) for f in (ROOT / "cfontsm_ros").rglob("*.py")
                for m in re.finditer(r"^\s*(?:from|import) (rclpy|\w+_(?:msgs|srvs|interfaces))\b",
                                     f.read_text(), re.MULTILINE)}
    assert {"rclpy", "sensor_msgs", "builtin_interfaces", "rcl_interfaces"} <= imported, imported
    for name in imported:
        assert name in exec_deps and f"ros-jazzy-{name.replace('_', '-')}" in ros, name


@pytest.mark.process
@pytest.mark.slow
def test_pip_install_puts_the_scripts_in_bin_even_with_wheel_installed(tmp_path):
    """With ``wheel`` in the venv, a pip before 25.3 builds a project without pyproject.toml
    through ``setup.py develop``, which honours setup.cfg's script_dir (for colcon) and puts the
    scripts in <venv>/lib/cfontsm_ros. pyproject.toml's build-system makes it PEP 660."""
    src = tmp_path / "src"
    shutil.copytree(ROOT, src, ignore=shutil.ignore_patterns(
        ".git", "build", "install", "log", "*.egg-info", "__pycache__", ".venv", "out", "demo_out"))
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True, timeout=120)
    pip = [str(venv / "bin" / "python"), "-m", "pip", "install", "--quiet"]
    p = subprocess.run(pip + ["wheel", "setuptools>=64"], capture_output=True, text=True, timeout=300)
    if p.returncode:
        pytest.skip(f"cannot install wheel into a new venv (no package index?): {p.stderr[-300:]}")
    p = subprocess.run(pip + ["--no-deps", "--no-build-isolation", "-e", str(src)], capture_output=True,
                       text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    exes = re.findall(r'"(\w+) = cfontsm_ros\.', (ROOT / "setup.py").read_text())
    for exe in exes:
        assert (venv / "bin" / exe).is_file(), exe
    assert not (venv / "lib" / "cfontsm_ros").exists()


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
