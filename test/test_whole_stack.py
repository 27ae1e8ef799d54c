"""The whole stack: controller + emulated_arm (bridge + drive_emulator on a virtual CAN bus)
as separate processes, run by ``cfontsm demo --emulate``, tracking the reference."""

import os

import pytest

if os.environ.get("CFONTSM_REQUIRE_ROS") != "1":
    pytest.importorskip("rclpy")

from cfontsm_ros.demo import demo  # noqa: E402

PROTOCOLS = ("mit", "cia402")


@pytest.mark.parametrize("protocol", PROTOCOLS)
def test_whole_stack_tracks_the_reference(protocol):
    # at 1 kHz, as configured; here 6-13 mrad RMSE (two 1 kHz processes and the recorder on
    # 2 shared cores, 2.1-2.4 ms from sample to command)
    # 0.5 s allowed for a stalled process (state, feedback and command timeouts), as in
    # test_soak: this VM has stalled the emulated arm for 337 ms (the bridge rightly faulted on
    # its late cycle; 2026-12-16, up to 240 ms a second stolen by the hypervisor), and the
    # test is about tracking; stalls and their faults are test_bridge's and the fault matrix's
    s = demo(duration=8.0, plot_dir=None, emulate=protocol, state_timeout=0.5)
    assert s["exit_codes"] == {"controller": 0, "emulated_arm": 0}
    assert s["controller_diagnostics"]["mode"] == "running", s["controller_diagnostics"]
    assert s["bridge_diagnostics"]["mode"] == "running", s["bridge_diagnostics"]
    assert max(s["rmse"]) < 0.05, s["rmse"]             # rad; the reference swings +-0.5 rad
    assert s["command_rate_hz"] > 500
