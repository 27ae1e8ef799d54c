"""`colcon build` of the package (colcon from PyPI) lays out what `ros2 run` and `ros2 launch` use."""

import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.process
def test_colcon_build_install_layout(tmp_path):
    colcon = Path(sys.executable).with_name("colcon")
    if not colcon.exists():
        pytest.skip("colcon is not installed (pip install -e '.[test]')")
    src = tmp_path / "src" / "cfontsm_ros"
    shutil.copytree(ROOT, src, ignore=shutil.ignore_patterns(
        ".git", "build", "install", "log", "*.egg-info", "__pycache__", ".venv", "out", "demo_out"))
    p = subprocess.run([str(colcon), "build", "--base-paths", "src"], cwd=tmp_path,
                       capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stdout + p.stderr
    prefix = tmp_path / "install" / "cfontsm_ros"
    exes = re.findall(r'"(\w+) = cfontsm_ros\.', (ROOT / "setup.py").read_text())  # every console script
    assert {"controller", "sim_plant", "bridge", "recorder"} <= set(exes), exes
    for exe in exes:
        assert (prefix / "lib" / "cfontsm_ros" / exe).is_file(), exe
    assert (prefix / "share" / "ament_index" / "resource_index" / "packages" / "cfontsm_ros").is_file()
    share = prefix / "share" / "cfontsm_ros"
    assert (share / "package.xml").is_file()
    assert {"controller.yaml", "sim_plant.yaml"} <= {f.name for f in (share / "config").iterdir()}
    for band in ("", "500hz", "250hz", "family"):  # the 1 kHz gains, the rate bands, the family-tuned
        assert (share / "config" / "gains" / band / "cfontsm.yaml").is_file(), band
    assert {"sim.launch.py", "hardware.launch.py"} <= {f.name for f in (share / "launch").iterdir()}
