"""The whole stack: controller + emulated_arm (bridge + drive_emulator on a virtual CAN bus)
as separate processes, run by ``cfontsm demo --emulate``, tracking the reference."""

import json
import os

import pytest

from cfontsm_ros.runtime.capacity import RATES
from cfontsm_ros.tools.demo import MIN_RATE_SHARE, demo, loop_failures

pytestmark = [pytest.mark.ros, pytest.mark.process, pytest.mark.slow]

PROTOCOLS = ("mit", "cia402")


def _seen(s: dict) -> str:
    c, b, d = s["controller_diagnostics"], s["bridge_diagnostics"], s["drives_diagnostics"]
    return (f"controller {c.get('mode')} {c.get('cause')!r} at {c.get('rate_hz')} Hz, missed periods "
            f"{c.get('missed_periods')}; bridge {b.get('mode')} {b.get('cause')!r} at {b.get('rate_hz')} Hz; "
            f"drives: plant time {d.get('plant_time_s')} s, lost {d.get('plant_time_lost_s')} s, "
            f"frames in {d.get('frames_in')}")


def _short(s: dict, rate: float) -> str:
    """Why the stack did not hold ``rate`` (Hz), empty if it did: the demo's own verdict on the
    controller's loop (its rate, and ticks over a period at most 1 %) and the bridge's rate by its
    own count, each at least 95 %."""
    why = loop_failures(s["controller_diagnostics"])
    bridge = float(s["bridge_diagnostics"].get("rate_hz", 0.0))
    if bridge < MIN_RATE_SHARE * rate:
        why.append(f"bridge at {bridge:.0f} of {rate:g} Hz")
    return "; ".join(why)


@pytest.mark.parametrize("protocol", PROTOCOLS)
def test_whole_stack_tracks_the_reference(protocol):
    # At the lowest band, 250 Hz, whichever band the check passed for the other process tests
    # (stack_rate), and judged on this run's own rates, not on the check's short probe. The
    # emulated stacks are the heaviest work here (controller, bridge, drive emulator and the
    # demo's observer, all Python): at 500 Hz on a 2-core machine, idle and with the rate held,
    # they tracked at 13-61 mrad against 0.3-0.5 / 1.4-1.7 offline (nominal, 1-3 periods of
    # delay; docs/capacity.md). 0.5 s allowed for a stalled process (state, feedback and command
    # timeouts), as in test_soak: the test is about tracking; stalls and their faults are
    # test_bridge's and the fault matrix's.
    rate = min(RATES)
    s = demo(duration=8.0, plot_dir=None, emulate=protocol, state_timeout=0.5, rate_hz=rate)
    assert s["exit_codes"] == {"controller": 0, "emulated_arm": 0}
    assert s["bridge_diagnostics"]["mode"] == "running", _seen(s)
    if short := _short(s, rate):
        # The premise not met: the stack did not hold 250 Hz (the demo's verdict on the
        # controller's loop, and the bridge's rate). Then it tracks on late, irregular samples (on
        # a busy 2-core machine: 9-81 mrad, once in three runs over the following-error limit),
        # which is not the law's tracking this test judges. What still holds: the bridge ran
        # (above), and the controller ran or its following-error limit stopped it.
        c = s["controller_diagnostics"]
        assert c["mode"] == "running" or c.get("cause", "").startswith("tracking error"), _seen(s)
        rmse = [round(x, 1) for x in s.get("rmse_mrad", [])]
        pytest.skip(f"{protocol}: tracking not judged: the stack did not hold {rate:g} Hz ({short}); {_seen(s)}; "
                    f"RMSE {rmse or 'none'} mrad")
    assert s["controller_diagnostics"]["mode"] == "running", _seen(s)
    assert max(s["rmse_mrad"]) < 50.0, (s["rmse_mrad"], _seen(s))   # the reference swings +-0.5 rad
    # the loop's rate by the controller's own count; the recorder (best effort, depth 1, three
    # 1 kHz topics in Python) drops messages under load, so what it received is only a sanity check
    assert 0.5 * rate < float(s["controller_diagnostics"]["rate_hz"]) < 1.1 * rate, s["controller_diagnostics"]
    assert s["command_rate_hz"] > 0.2 * rate


def test_demo_exits_1_when_the_controller_faults(tmp_path, monkeypatch, capsys):
    """``cfontsm demo`` (no test node alive here: the demo makes its own rclpy context)."""
    from cfontsm_ros.tools.cli import main
    f = tmp_path / "strict.yaml"
    f.write_text("controller:\n  ros__parameters:\n    tracking_error_limit: 0.00001\n")  # 10 µrad: faults
    domain = os.environ["ROS_DOMAIN_ID"]
    monkeypatch.setenv("CFONTSM_DOMAIN_ID", domain)  # restored afterwards: --domain-id sets it
    out = tmp_path / "s.json"
    assert main(["demo", "--duration", "2", "--params", str(f), "--out", "", "--json", str(out),
                 "--domain-id", domain]) == 1
    s = json.loads(out.read_text())
    assert not s["ok"] and "controller ended in mode fault: tracking error" in s["failures"][0], s["failures"]
    assert "FAILED: controller ended in mode fault" in capsys.readouterr().err


def test_demo_stops_its_nodes_when_it_cannot_start_listening(monkeypatch):
    """A demo whose own test node cannot start (here: rclpy already initialised in this
    process) raises, and leaves none of the nodes it started running."""
    import rclpy

    import cfontsm_ros.tools.demo as d
    started = []

    def start(*args, **kw):
        started.append(real(*args, **kw))
        return started[-1]
    real = d.start_node
    monkeypatch.setattr(d, "start_node", start)
    rclpy.init()
    try:
        with pytest.raises(RuntimeError, match="must only be called once"):
            d.demo(duration=1.0, plot_dir=None)
    finally:
        rclpy.try_shutdown()
    assert len(started) == 2 and all(p.poll() is not None for p in started)


def test_the_nodes_started_never_join_the_shells_domain(monkeypatch):
    """Without CFONTSM_DOMAIN_ID (a benchmark or the demo run from a shell on the arm's
    computer), the nodes get a domain of their own, never the exported ROS_DOMAIN_ID."""
    import cfontsm_ros.tools.processes as d
    for _ in range(50):
        monkeypatch.delenv("CFONTSM_DOMAIN_ID")
        monkeypatch.setenv("ROS_DOMAIN_ID", "42")
        env = d.ros_env()
        assert env["ROS_DOMAIN_ID"] != "42" and env["ROS_DOMAIN_ID"] == env["CFONTSM_DOMAIN_ID"]
        assert d.ros_env()["ROS_DOMAIN_ID"] == env["ROS_DOMAIN_ID"]  # kept for the process
    monkeypatch.setenv("CFONTSM_DOMAIN_ID", "7")
    assert d.ros_env()["ROS_DOMAIN_ID"] == "7"


def test_the_tests_never_join_the_shells_domain():
    """pytest run from a shell on the arm's computer: the tests' own nodes, and those they
    start, take a domain of their own too (test/conftest.py)."""
    import subprocess
    import sys
    from pathlib import Path
    env = {k: v for k, v in os.environ.items() if k != "CFONTSM_DOMAIN_ID"} | {"ROS_DOMAIN_ID": "42"}
    probe = "import conftest, os; print(os.environ['ROS_DOMAIN_ID'], os.environ['CFONTSM_DOMAIN_ID'])"
    for _ in range(5):
        out = subprocess.run([sys.executable, "-c", probe], cwd=Path(__file__).parent, env=env,
                             capture_output=True, text=True, check=True).stdout.split()
        assert out[0] != "42" and out[0] == out[1], out
