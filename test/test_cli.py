"""The offline closed-loop command, run as a user would."""

import json
import subprocess
import sys


def test_simulate_prints_table_and_writes_json(tmp_path):
    out = tmp_path / "m.json"
    p = subprocess.run([sys.executable, "-m", "cfontsm_ros.cli", "simulate", "--duration", "2",
                        "--controllers", "cfontsm,pid", "--json", str(out)],
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    assert "cfontsm" in p.stdout and "pid" in p.stdout
    doc = json.loads(out.read_text())
    for kind in ("cfontsm", "pid"):
        c = doc["controllers"][kind]
        assert len(c["rmse"]) == 2 and not c["diverged"]
        assert max(c["rmse"]) < 0.05


def test_unknown_controller_is_an_error():
    p = subprocess.run([sys.executable, "-m", "cfontsm_ros.cli", "simulate", "--duration", "0.1",
                        "--controllers", "lqr"], capture_output=True, text=True, timeout=120)
    assert p.returncode != 0 and "unknown controller 'lqr'" in p.stderr
