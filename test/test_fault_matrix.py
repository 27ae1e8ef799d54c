"""The fault matrix against the real processes: each row starts the nodes it needs, injects
the fault, checks the safe outcome and the way back to running. Rows already covered
elsewhere are named in the README's table. Bounds are generous: 2 shared cores."""

import os
import signal
import time

import numpy as np
import pytest
from nodehelp import (
    CFG,
    ParameterClient,
    clear,
    diag,
    enable,
    last_cmd,
    rate_args,
    set_params,
    stack_rate,
    start_loop,
    wait_for,
)

from cfontsm_ros.config import controller_gains
from cfontsm_ros.tools.processes import start_node, stop_node

pytestmark = [pytest.mark.ros, pytest.mark.process, pytest.mark.slow]


def test_plant_stopped_100_ms_then_continued(rec, nodes):
    plant, _ = start_loop(rec, nodes, state_timeout=0.08)  # under the 100 ms stop, over a loaded host's usual stall
    rec.spin_for(1.0)
    os.kill(plant.pid, signal.SIGSTOP)
    time.sleep(0.1)
    os.kill(plant.pid, signal.SIGCONT)
    rec.spin_for(0.5)
    d = diag(rec)
    assert d["mode"] == "fault" and "stale" in d["cause"], d
    # the recovery is what follows, not the 80 ms: a stall of a loaded machine must not fault it
    assert set_params(rec, {"state_timeout": 0.5})[0][0].successful
    enable(rec)
    rec.spin_for(1.0)
    assert diag(rec)["mode"] == "running"


def test_plant_restarted(rec, nodes):
    plant, _ = start_loop(rec, nodes)
    rec.spin_for(0.5)
    plant.kill()
    plant.wait()
    # 5 s, as for SIGSTOP: a plant killed while it holds its shared-memory port's lock holds
    # the controller inside publish until Fast DDS's health check gives up (1 s each; README, "Safety")
    wait_for(rec, lambda: last_cmd(rec) == [0.0, 0.0], 5.0, "zero torque after the plant died")
    nodes("sim_plant", [CFG / "sim_plant.yaml"], rate_args())  # at the loop's rate, as the first
    clear(rec)
    wait_for(rec, lambda: len(rec.decode()["joint_states"]) > 50, 30, "joint_states from the new plant")
    enable(rec)
    rec.spin_for(1.0)
    d = diag(rec)
    assert d["mode"] == "running" and max(abs(x) for x in last_cmd(rec)) > 0, d


class FakeArm:
    """A test publisher of joint states in place of sim_plant."""

    def __init__(self, rec):
        from sensor_msgs.msg import JointState

        from cfontsm_ros.nodes.common import STREAM_PUB
        self.rec, self.JointState = rec, JointState
        self.pub = rec.node.create_publisher(JointState, "joint_states", STREAM_PUB)

    def send(self, offset_s=0.0, **fields):
        from rclpy.duration import Duration
        msg = self.JointState(name=["joint1", "joint2"], position=[-1.0, 0.3], velocity=[0.0, 0.0])
        for k, v in fields.items():
            setattr(msg, k, v)
        now = self.rec.node.get_clock().now()
        msg.header.stamp = (now + Duration(nanoseconds=int(offset_s * 1e9))).to_msg()
        self.pub.publish(msg)

    def run_enabled(self, nodes):
        """A controller (state_timeout 0.5 s: a Python publisher) enabled on good states."""
        # a publisher that never moves: no following error to judge
        nodes("controller", [CFG / "controller.yaml"], ["state_timeout:=0.5", "tracking_error_limit:=0.0"])
        clear(self.rec)
        end, ok = time.monotonic() + 20, False
        while time.monotonic() < end and not ok:
            self.send()
            self.rec.spin_for(0.01)
            if len(self.rec.decode()["motor_torque_cmd"]) > 5:
                ok, _ = self.rec.enable(True, timeout=2.0)
        assert ok
        for _ in range(30):
            self.send()
            self.rec.spin_for(0.005)

    def close(self):
        self.rec.node.destroy_publisher(self.pub)


@pytest.fixture
def fake(rec):
    f = FakeArm(rec)
    yield f
    f.close()


@pytest.mark.parametrize("offset_s,cause", [(-0.3, "went back"), (5.0, "future")])
def test_joint_state_stamps_out_of_order_or_in_the_future(rec, nodes, fake, offset_s, cause):
    fake.run_enabled(nodes)
    for _ in range(10):
        fake.send(offset_s=offset_s)
        rec.spin_for(0.005)
    wait_for(rec, lambda: last_cmd(rec) == [0.0, 0.0], 2.0, "zero torque")
    d = diag(rec)
    assert d["mode"] == "fault" and cause in d["cause"], d


def test_joint_states_at_ten_times_the_rate(rec, nodes, fake):
    fake.run_enabled(nodes)
    clear(rec)
    end = time.monotonic() + 2.0
    sent = 0
    while time.monotonic() < end:      # as fast as Python publishes: several kHz
        for _ in range(20):
            fake.send()
        sent += 20
        rec.spin_for(0.001)
    rec.diagnostics.pop("controller: loop", None)
    end = time.monotonic() + 5.0
    while "controller: loop" not in rec.diagnostics and time.monotonic() < end:
        fake.send()                    # keep the state fresh until the next diagnostics
        rec.spin_for(0.005)
    d = rec.diagnostics["controller: loop"]
    assert d["mode"] == "running", d
    # the premise, measured: states well over the loop's own rate (a slow machine's Python
    # publisher may not get there: then there is no flood to judge)
    rate = float(d["rate_hz"])
    if sent / 2.0 < 2.0 * rate:
        pytest.skip(f"the test's publisher sent {sent / 2.0:.0f} joint states/s, under twice the "
                    f"controller's {rate:.0f} Hz")
    cmds = np.array([c[2] for c in rec.decode()["motor_torque_cmd"]])
    assert np.isfinite(cmds).all()


def test_second_commander_on_motor_torque_cmd_zeroes_the_plant(rec, nodes):
    from sensor_msgs.msg import JointState
    start_loop(rec, nodes)
    rec.spin_for(0.5)
    intruder = rec.node.create_publisher(JointState, "motor_torque_cmd", 10)
    try:
        wait_for(rec, lambda: (rec.decode() and rec.applied == [0.0, 0.0]), 5.0, "zero applied torque")
        d = diag(rec, "sim_plant: plant")
        # the intruder is a node outside `commanders`: named so, or counted as the second
        # publisher, whichever of the plant's graph checks saw it first
        foreign = f"foreign publisher(s) ['{rec.node.get_fully_qualified_name()}']"
        assert "two commanders" in d["command"] or d["command"].startswith(foreign), d
    finally:
        rec.node.destroy_publisher(intruder)
    # the controller's torque applies again. The arm falls while it gets none, and the
    # following error may fault the controller at any time until then, even after a status
    # said running: each status until the torque applies is read, and a fault is reset
    end, seen = time.monotonic() + 10.0, []
    while rec.decode() and rec.applied == [0.0, 0.0]:
        assert time.monotonic() < end, f"no torque applied 10 s after the intruder left: {seen}"
        d = diag(rec)
        seen.append((d["mode"], d.get("cause"), rec.diagnostics.get("sim_plant: plant", {}).get("command")))
        if d["mode"] == "fault":
            assert "tracking error" in d["cause"], d
            enable(rec)


def test_burst_of_parameter_sets_while_running(rec, nodes):
    # k1 up to 1.3 times the running band's (25 at 250 Hz, 41 at 1 kHz): values the law may
    # take, not a gain that would fault it on tracking at the suite's rate
    k1 = controller_gains("cfontsm", rate_hz=stack_rate())["k1"]
    start_loop(rec, nodes)
    client = ParameterClient(rec)  # one, as a tuning tool (rqt_reconfigure) keeps
    try:
        for k in range(30):
            want = [round(x * (1.0 + 0.01 * k), 6) for x in k1]
            results, values = client.set({"cfontsm.k1": want})
            assert results[0].successful, results[0].reason
    finally:
        client.close()
    assert values[0] == want
    rec.spin_for(0.5)
    d = diag(rec)
    assert d["mode"] == "running", f"{d}"  # whole: the cause, missed periods and tick periods


@pytest.mark.parametrize("body,name", [
    ("controller:\n  ros__parameters:\n    state_timeout: soon\n", "state_timeout"),      # wrong type
    ("controller:\n  ros__parameters:\n    cfontsm:\n      k1: [-5.0, 1.0]\n", "cfontsm.k1"),  # out of range
    ("controller:\n  ros__parameters:\n    thread_priority: 100\n", "thread_priority"),  # out of range
])
def test_bad_parameter_file_exits_and_sends_nothing(rec, tmp_path, body, name):
    f = tmp_path / "bad.yaml"
    f.write_text(body)
    rec.spin_for(1.0)      # the last test's nodes' final messages are through
    clear(rec)
    p = start_node("controller", [f], ["autostart:=true"])
    out, _ = p.communicate(timeout=60)
    rec.spin_for(0.5)
    assert p.returncode != 0 and name in out, out
    assert not rec.decode()["motor_torque_cmd"]    # nothing ever reached a motor


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
@pytest.mark.parametrize("mode", ["disabled", "running", "fault"])
def test_signals_in_each_mode_end_with_zero_torque(rec, nodes, sig, mode):
    plant, ctrl = start_loop(rec, nodes, run=mode != "disabled")
    rec.spin_for(0.5)
    if mode == "fault":
        os.kill(plant.pid, signal.SIGSTOP)
        wait_for(rec, lambda: diag(rec)["mode"] == "fault", 5.0, "fault")
        os.kill(plant.pid, signal.SIGCONT)
    assert diag(rec)["mode"] == mode
    clear(rec)
    ctrl.send_signal(sig)
    assert ctrl.wait(10) == 0
    rec.spin_for(0.3)
    assert last_cmd(rec) == [0.0, 0.0]


STALL_SLACK = ["drive_timeout_ms:=2000", "bridge:feedback_timeout:=1.0", "cia402.heartbeat_ms:=500"]


@pytest.mark.parametrize("fault,expect", [
    ("fault.drop_fraction:=0.1", "running"),
    ("fault.malformed_hz:=200.0", "running"),
    ("fault.silent_at:=12.0", "fault"),   # s after the emulator started: after the enable
    ("fault.fault_at:=12.0", "fault"),
], ids=["drop", "malformed", "silent", "fault_at"])  # the README's fault matrix names them so
def test_can_faults_in_the_emulated_arm(rec, nodes, fault, expect):
    """emulated_arm (CiA 402) with a fault injected by parameter, bridge enabled, at the
    suite's stack rate. Its timeouts are over the stalls of a loaded 2-core host (up to a few
    hundred ms), which would fault a row expecting "running" and come before a row's own cause;
    the silent drive still faults, a second later."""
    nodes("emulated_arm", [CFG / "hardware_cia402.yaml"], [fault, *STALL_SLACK, *rate_args("bridge")])
    clear(rec)
    wait_for(rec, lambda: len(rec.decode()["joint_states"]) > 50, 30, "joint_states")
    ok, why = rec.enable(True, node="bridge")
    assert ok, why
    faulted = lambda: rec.diagnostics.get("bridge: bus", {}).get("mode") == "fault"  # noqa: E731
    if expect == "fault" and not rec.spin_for(20.0, until=faulted):
        d, e = rec.diagnostics.get("bridge: bus", {}), rec.diagnostics.get("drive_emulator: drives", {})
        pytest.fail(f"no fault within 20 s of the enable: bridge {d.get('mode')} {d.get('cause')!r}; drives: plant "
                    f"time {e.get('plant_time_s')} s, lost {e.get('plant_time_lost_s')} s, frames in {e.get('frames_in')}, "
                    f"out {e.get('frames_out')}, running {e.get('running')}")
    if expect != "fault":
        rec.spin_for(3.0)
    d = diag(rec, "bridge: bus")
    assert d["mode"] == expect, d
    if "malformed" in fault:
        assert int(d["unexpected_frames"]) > 100, d
    if "drop" in fault:  # frames were dropped indeed
        assert sum(int(v["cycles_missed"]) for k, v in rec.diagnostics.items() if k.startswith("bridge: drive")) > 0
    if "silent" in fault:
        assert "no feedback" in d["cause"] or "heartbeat" in d["cause"], d
    if "fault_at" in fault:
        assert "EMCY 0x2310" in d["cause"], d
        from std_srvs.srv import Trigger
        ok, msg = rec.call("bridge/reset_fault", Trigger, Trigger.Request())
        assert ok, msg
        assert rec.enable(True, node="bridge")[0]
        rec.spin_for(0.5)
        assert diag(rec, "bridge: bus")["mode"] == "running"


def test_can_bus_error_frame_faults_the_bridge(rec):
    """An error frame from a third node on the bus (bridge and emulator as processes)."""
    import can

    from cfontsm_ros.tools.processes import start_hardware
    procs = start_hardware("mit", STALL_SLACK, STALL_SLACK)  # else a stall fault could come first
    try:
        clear(rec)
        wait_for(rec, lambda: len(rec.decode()["joint_states"]) > 50, 30, "joint_states")
        assert rec.enable(True, node="bridge")[0]
        channel = [a for a in procs[0].args if a.startswith("can.channel:=")][0].split(":=", 1)[1]
        with can.Bus(interface="remote", channel=channel) as bus:
            bus.send(can.Message(arbitration_id=0x040, is_error_frame=True, data=bytes(8)))
            rec.spin_for(0.5)
        d = diag(rec, "bridge: bus")
        assert d["mode"] == "fault" and "bus-off" in d["cause"], d
    finally:
        for p in procs:
            stop_node(p)
