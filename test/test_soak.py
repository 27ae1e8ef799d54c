"""The soak benchmark's short variant: both stacks for a few seconds through ``bench/soak.py``,
so the script the hour-long figures come from keeps working. Timing is not asserted (this
machine is shared); what is: the run completes, every figure is there, ticks were counted,
the law ran, no node crashed, memory was read, and a fault, if one came, was reported with its
cause and recovered from (the script clears it and enables again; the last window's tracking
shows the loop ran again). Whether a fault comes is the hour-long benchmark's figure, not this
test's: with the 0.5 s allowance a stale input is not a fault, but a stall of a few tens of ms
on a shared host still delays the loop past what the gains tolerate (about 5 ms, see
``bench/delay_margin.py``), and the bridge's velocity guard may then cut torque (a joint a
little over its 6 rad/s limit)."""

import json
import subprocess
import sys
from pathlib import Path

import pytest
from nodehelp import stack_rate

pytestmark = [pytest.mark.ros, pytest.mark.process, pytest.mark.slow]


SOAK = Path(__file__).resolve().parents[1] / "bench" / "soak.py"


@pytest.mark.parametrize("stack", ["sim", "can"])
def test_short_soak_reports_every_figure(stack, tmp_path):
    out = tmp_path / "soak.json"
    p = subprocess.run([sys.executable, str(SOAK), "--stack", stack, "--duration", "8", "--window", "3",
                        "--timeout", "0.5", "--rate", str(stack_rate()), "--json", str(out)],
                       capture_output=True, text=True, timeout=180)
    assert p.returncode == 0, p.stdout + p.stderr
    r = json.loads(out.read_text())
    assert r["expected_ticks"] > 3 * stack_rate() and r["ticks"] > 0.5 * r["expected_ticks"], r
    assert 0 <= r["missed_periods"] < r["expected_ticks"], r  # periods without a tick while running
    assert set(r["exit_codes"].values()) == {0}, r
    nodes = {"controller: loop", "bridge: bus", "sim_plant: plant"}
    for t, cause, node, steal in r["faults"]:
        assert 0 <= t <= r["duration_s"] + 2 and cause and node in nodes and steal >= 0, r["faults"]
    assert len(r["rmse_first_mrad"]) == 2 and len(r["rmse_last_mrad"]) == 2, r
    # that the loop ran and tracked (standing still is about 300 mrad here); how well, on a loaded
    # host, is the soak benchmark's figure: 100 mrad (the excursion before a trip is in the window)
    if not any(f[0] >= r["duration_s"] - 3 - 1 for f in r["faults"]):
        assert max(r["rmse_last_mrad"]) < 100.0, r
    for name, mib in r["rss_mib"]["end"].items():
        assert 20 < mib < 1000, (name, mib)
    assert all(v > 0 for v in r["compute_first_us"] + r["compute_last_us"]), r
    # ms: under the state timeout given (--timeout 0.5), past which the input is a fault, not a torque
    assert all(0 < v < 500 for v in r["latency_first_ms"] + r["latency_last_ms"]), r
