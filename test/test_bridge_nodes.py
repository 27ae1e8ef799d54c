"""The bridge and drive_emulator executables as separate processes on a loopback CAN bus
(the emulator serves its virtual bus through python-can-remote), talked to over topics and
services from a test node. Bounds are generous: 2 shared cores."""

import math
import os
import re
import signal
import subprocess
import sys
import threading
import time
import uuid

import numpy as np
import pytest
from nodehelp import rate_args

from cfontsm_ros.config import config_dir
from cfontsm_ros.tools.observer import Observer, enable_nodes
from cfontsm_ros.tools.processes import ros_env, start_hardware, stop_node

pytestmark = [pytest.mark.ros, pytest.mark.can]

CFG = config_dir()
PROTOCOLS = ("mit", "cia402")
# behaviour, not timing: timeouts of 1 s and heartbeats of 500 ms, over the stalls of a websocket
# relay on a loaded 2-core host (a few hundred ms: more than three CiA 402 heartbeats of 100 ms)
SLACK = ["bridge:feedback_timeout:=1.0", "bridge:command_timeout:=1.0", "cia402.heartbeat_ms:=500"]
DRIVE_SLACK = ["drive_timeout_ms:=2000"]  # the drives' own watchdog on the master
COMMANDER = ["bridge:commanders:=[/cfontsm_demo]"]  # this module's observer commands the bridge


@pytest.fixture(scope="module")
def rec():
    r = Observer()
    from sensor_msgs.msg import JointState
    from std_srvs.srv import Trigger
    r.plant = []
    r.node.create_subscription(JointState, "drive_emulator/plant_state", lambda m: r.plant.append(m), 10)
    r.cmd_pub = r.node.create_publisher(JointState, "motor_torque_cmd", 10)
    r.Trigger = Trigger
    PUBLISHERS.append(r.cmd_pub)
    yield r
    PUBLISHERS.remove(r.cmd_pub)
    r.close()


PUBLISHERS = []  # command publishers alive in this process, which an in-process bridge must see


@pytest.fixture
def hardware():
    procs = []

    def start(protocol, extra=(), emulator_extra=()):  # at the suite's stack rate: not these tests' subject
        procs.extend(start_hardware(protocol, SLACK + DRIVE_SLACK + COMMANDER + rate_args("bridge") + list(extra),
                                    DRIVE_SLACK + list(emulator_extra)))
        return procs

    yield start
    for p in procs:
        stop_node(p)


def send_torque(rec, tau, names=("joint1", "joint2")):
    from sensor_msgs.msg import JointState
    m = JointState(name=list(names), effort=[float(x) for x in tau])
    m.header.stamp = rec.node.get_clock().now().to_msg()
    rec.cmd_pub.publish(m)


def bus_diag(rec, timeout=5.0, tau=None, **kw):
    """The bridge's next diagnostics; with ``tau``, commanding it all the while."""
    rec.diagnostics.pop("bridge: bus", None)
    end = time.monotonic() + timeout
    while "bridge: bus" not in rec.diagnostics:
        assert time.monotonic() < end, "no bridge diagnostics"
        if tau is not None:
            send_torque(rec, tau, **kw)
        rec.spin_for(0.005)
    return rec.diagnostics["bridge: bus"]


def wait_joint_states(rec, n=50, timeout=30.0):
    rec.raw["joint_states"].clear()
    assert rec.spin_for(timeout, until=lambda: len(rec.raw["joint_states"]) > n), "no joint_states from the bridge"


def enable_bridge(rec):
    """Enable the bridge. A relay stall before it (no feedback or no heartbeat for the slack
    above) latches a fault that refuses the enable: reset it and try again, as an operator would."""
    enable_nodes(rec, ["bridge"], tries=3, started=True)


def test_enable_nodes_resets_only_a_stall_fault_of_a_bridge_it_started(capsys):
    class Rec:  # answers as the bridge does: refused in fault until reset_fault
        def __init__(self, cause):
            self.cause, self.calls = cause, []

        def enable(self, on, node, timeout):
            self.calls.append("enable")
            return (False, f"in fault ({self.cause}): call reset_fault first") if self.cause else (True, "enabling")

        def call(self, service, srv_type, request, timeout):
            self.calls.append(service)
            self.cause = ""
            return True, "cleared"

        def spin_for(self, seconds, until=None):
            return False

    r = Rec("drive 1: no heartbeat for 502 ms")
    enable_nodes(r, ["bridge"], started=True)
    assert r.calls == ["enable", "bridge/reset_fault", "enable"]
    assert "no heartbeat for 502 ms" in capsys.readouterr().err
    for cause, started in (("drive 1: no heartbeat for 502 ms", False), ("two commanders on motor_torque_cmd", True),
                           ("drive 2: EMCY 0x2310 (over current)", True)):
        r = Rec(cause)
        with pytest.raises(RuntimeError, match=re.escape(cause)):
            enable_nodes(r, ["bridge"], tries=3, started=started)
        assert "bridge/reset_fault" not in r.calls, cause


def hold_torque(rec, tau, seconds, **kw):
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        send_torque(rec, tau, **kw)
        rec.spin_for(0.005)


@pytest.mark.process
@pytest.mark.parametrize("protocol", PROTOCOLS)
def test_bridge_and_emulator_processes_enable_command_and_stop(rec, hardware, protocol):
    bridge, emulator = hardware(protocol)
    wait_joint_states(rec)
    q = np.array(rec.decode()["joint_states"][-1][2])
    assert abs(q[0] + math.pi / 2) < 0.05, q           # hanging at rest, joint side
    d = bus_diag(rec)
    assert d["mode"] == "disabled", d["cause"]
    ok, why = rec.enable(True, node="bridge")
    assert ok, why
    rec.plant.clear()
    d = bus_diag(rec, tau=[1.5, -0.8])                   # joint side, N m
    assert d["mode"] == "running" and d["command"] == "fresh", (d["cause"], d["command"])
    end = time.monotonic() + 2.0                         # the diagnostics can come first
    while len(rec.plant) < 3 and time.monotonic() < end:
        send_torque(rec, [1.5, -0.8])
        rec.spin_for(0.005)
    effort = np.array(rec.plant[-1].effort)             # what the emulated drives apply, joint side
    step = 0.05                                         # MIT 12-bit torque step times the ratio
    assert np.allclose(effort, [1.5, -0.8], atol=step), effort
    # unknown joint names give zero torque, not a fault
    d = bus_diag(rec, tau=[1.5, -0.8], names=("joint1", "elbow"))
    assert d["mode"] == "running" and "unknown joint" in d["command"], d["command"]
    zero = 0.006    # MIT's 12-bit torque has no exact zero: the nearest code, times the ratio
    assert np.allclose(rec.plant[-1].effort, 0.0, atol=zero), rec.plant[-1].effort
    # SIGINT: zero torque, drives out of the enabled state, exit 0
    hold_torque(rec, [1.5, -0.8], 0.1)
    assert stop_node(bridge) == 0
    rec.plant.clear()
    rec.spin_for(0.3, until=lambda: len(rec.plant) > 3)
    assert np.allclose(rec.plant[-1].effort, 0.0, atol=zero), rec.plant[-1].effort


@pytest.mark.process
@pytest.mark.parametrize("protocol", PROTOCOLS)
def test_a_stopped_bridge_leaves_no_torque_held(rec, hardware, protocol):
    """SIGSTOP the bridge (a hung master, or one held in a publish by a frozen subscriber:
    bench/frozen_peer.py): the drives, in their own process, remove torque after their
    drive_timeout_ms. Without that watchdog they would hold the last torque."""
    bridge, _ = hardware(protocol, ["drive_timeout_ms:=500"], ["drive_timeout_ms:=500"])  # over relay stalls
    wait_joint_states(rec)
    enable_bridge(rec)
    end = time.monotonic() + 5.0     # until the drives apply it (the enable takes some cycles)
    while not (rec.plant and np.abs(rec.plant[-1].effort).min() > 0.5) and time.monotonic() < end:
        hold_torque(rec, [1.5, -0.8], 0.05)
    assert np.abs(rec.plant[-1].effort).min() > 0.5, rec.plant[-1].effort
    zero = 0.006    # MIT's nearest code to zero, times the ratio
    os.kill(bridge.pid, signal.SIGSTOP)
    stopped = time.monotonic()
    try:
        rec.plant.clear()
        # held past the drives' deadline and up to the latest watchdog time the check below allows:
        # if this process was itself late in stopping the bridge, the bridge may have zeroed a stale
        # command first, and the torque is then zero before any watchdog runs
        assert rec.spin_for(5.0, until=lambda: rec.plant and np.allclose(rec.plant[-1].effort, 0.0, atol=zero)
                            and time.monotonic() - stopped > 1.5)
    finally:
        os.kill(bridge.pid, signal.SIGCONT)
    rec.diagnostics.pop("drive_emulator: drives", None)   # 1 Hz, from a process just resumed: a loaded
    assert rec.spin_for(10.0, until=lambda: "drive_emulator: drives" in rec.diagnostics)  # host delays it
    d = rec.diagnostics["drive_emulator: drives"]
    # timed by the drives from the newest command they got (frames the relay still held when
    # the bridge stopped arrive later): not sooner than the deadline, nor much later
    assert int(d["watchdog_timeouts"]) >= 1 and 500 <= float(d["watchdog_after_ms"]) < 500 + 1000, d
    # back, the bridge faults: its cycle came later than the drives' timeout
    assert rec.spin_for(3.0, until=lambda: bus_diag(rec, 2.0)["mode"] == "fault")
    if protocol == "cia402":        # and it heard the drive's EMCY
        drive = "bridge: drive 1 (joint1)"
        assert rec.spin_for(3.0, until=lambda: "0x8250" in rec.diagnostics.get(drive, {}).get("last_emcy", "")), \
            rec.diagnostics.get(drive)


@pytest.mark.process
@pytest.mark.parametrize("protocol", PROTOCOLS)
def test_two_commanders_fault_and_reset_fault(rec, hardware, protocol):
    hardware(protocol)
    wait_joint_states(rec)
    enable_bridge(rec)
    intruder = rec.node.create_publisher(rec.JointState, "motor_torque_cmd", 10)
    try:
        assert rec.spin_for(5.0, until=lambda: bus_diag(rec, 2.0)["mode"] == "fault")
        d = rec.diagnostics["bridge: bus"]
        assert "two commanders" in d["cause"] and d["level"] == 2
        ok, _ = rec.enable(True, node="bridge")
        assert not ok                                   # no enable out of a fault
    finally:
        rec.node.destroy_publisher(intruder)
    rec.spin_for(1.0)                                   # the graph forgets the second publisher
    for _ in range(3):  # a relay stall can fault it again on feedback or heartbeat: try again
        ok, msg = rec.call("bridge/reset_fault", rec.Trigger, rec.Trigger.Request())
        assert ok, msg
        enable_bridge(rec)
        d = bus_diag(rec, tau=[0.5, 0.0])
        if d["mode"] == "running" or not any(k in d["cause"] for k in ("no feedback", "no heartbeat")):
            break
    assert d["mode"] == "running" and d["command"] == "fresh", (d["cause"], d["command"])


@pytest.mark.process
@pytest.mark.parametrize("protocol", PROTOCOLS)
def test_bridge_refuses_bad_parameters_and_a_missing_bus(protocol):
    env = ros_env()
    hw = str(CFG / f"hardware_{protocol}.yaml")
    for extra, expect in ((["-p", "protocol:=canfd"], "protocol"),
                          (["-p", "bridge:ratio:=[0.0, 1.0]"], "ratio"),
                          (["-p", "drive_timeout_ms:=2"], "drive_timeout_ms"),   # 2 cycles: trips on jitter
                          (["-p", "use_sim_time:=true"], "parameter 'use_sim_time' = true"),
                          ([], "cannot start")):               # socketcan can0: not on this machine
        out = subprocess.run([sys.executable, "-m", "cfontsm_ros.nodes.bridge", "--ros-args", "--params-file", hw,
                              *extra], env=env, capture_output=True, text=True, timeout=60)
        assert out.returncode == 1, out
        assert expect in out.stderr, out.stderr


@pytest.mark.process
@pytest.mark.parametrize("protocol", PROTOCOLS)
def test_drive_emulator_refuses_a_real_bus(protocol):
    """The hardware files name the arm's socketcan can0: the emulator must not answer there
    as the drives unless told to (then, here, it fails on the missing bus instead)."""
    env = ros_env()
    hw = str(CFG / f"hardware_{protocol}.yaml")
    for extra, expect, unexpected in (([], "parameter 'allow_real_bus' = false", None),
                                      (["-p", "allow_real_bus:=true"], "cannot start", "allow_real_bus")):
        out = subprocess.run([sys.executable, "-m", "cfontsm_ros.nodes.drive_emulator", "--ros-args",
                              "--params-file", hw, *extra], env=env, capture_output=True, text=True, timeout=60)
        assert out.returncode == 1, out
        assert expect in out.stderr and (unexpected is None or unexpected not in out.stderr), out.stderr


# -- the bridge node in this process, on a virtual bus: what it does inside its start-up and cycle

class InProcess:
    """A BridgeNode in this process (an rclpy context of its own, never spun: the test calls
    its cycle) and emulated drives in a thread, on a python-can virtual bus."""

    def __init__(self, protocol, ros_args=(), emulator_feedback="motor", **params):
        import can
        import rclpy
        from rclpy.context import Context
        from rclpy.parameter import Parameter

        from cfontsm_ros.emulation.emulator import emulator_class
        from cfontsm_ros.hardware.transmission import Transmission
        from cfontsm_ros.plant import reference_arm
        self.ctx = Context()
        rclpy.init(context=self.ctx, args=["--ros-args", *ros_args] if ros_args else None)
        channel = uuid.uuid4().hex
        self.emu_bus = can.Bus(interface="virtual", channel=channel)
        extra = dict(mit=dict(can_timeout=2.0), cia402=dict(rated_torque_mnm=[2000, 2000]))[protocol]
        self.emu = emulator_class(protocol)(self.emu_bus, [1, 2], Transmission([1, 1], [1.0, 1.0], [0.0, 0.0]),
                                            reference_arm(), feedback=emulator_feedback, **extra)
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self.emu.run, kwargs=dict(should_stop=self._stop.is_set), daemon=True)
        self._thread.start()
        # timeouts over the stalls of a loaded host (a few hundred ms): no test here is about them; the
        # module's observer publishes commands in this domain, and is allowed to
        params = {"protocol": protocol, "can.interface": "virtual", "can.channel": channel, "drive_timeout_ms": 2000,
                  "torque_limit": [2.0, 2.0], "feedback_timeout": 0.5, "command_timeout": 0.5,
                  "commanders": ["/controller", "/cfontsm_demo"], **params}
        self.overrides = [Parameter(k, value=v) for k, v in params.items()]
        self.node = None

    def start(self):
        from cfontsm_ros.nodes.bridge import BridgeNode
        self.node = BridgeNode(context=self.ctx, parameter_overrides=self.overrides)
        # the node is never spun: check the graph until it has discovered and named the command
        # publishers of this process (the module's observer), so no test here begins while
        # commands are dropped for that (discovery on a loaded host takes a second or more)
        topic = self.node._sub_cmd.topic_name
        expected = sum(p.topic_name == topic for p in PUBLISHERS)
        end = time.monotonic() + 30.0
        while self.node.commanders.issue or self.node.count_publishers(topic) < expected:
            if time.monotonic() > end:
                pytest.fail(f"the in-process bridge's graph did not settle in 30 s: {self.node.commanders.issue or ''} "
                            f"({self.node.count_publishers(topic)} of {expected} publishers on {topic})")
            time.sleep(0.05)
            self.node._check_commanders()
        return self.node

    def run(self, seconds, tau=None):
        from sensor_msgs.msg import JointState
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            if tau is not None:
                m = JointState(name=["joint1", "joint2"], effort=[float(x) for x in tau])
                m.header.stamp = self.node.get_clock().now().to_msg()
                self.node._on_cmd(m)
            self.node._cycle()
            time.sleep(0.001)

    def enable(self):
        from std_srvs.srv import SetBool
        self.run(0.1)
        r = self.node._on_enable(SetBool.Request(data=True), SetBool.Response())
        assert r.success, r.message
        end = time.monotonic() + 3.0
        while not all(self.node.drives.enabled()) and time.monotonic() < end:
            self.run(0.01, tau=[0.5, 0.5])
        assert all(self.node.drives.enabled()), [self.node.drives.state(i) for i in range(2)]
        self.run(0.05, tau=[0.5, 0.5])

    def close(self):
        if self.node is not None:
            self.node.safe_stop()
            self.node.destroy_node()
        self._stop.set()
        self._thread.join(2.0)
        self.emu_bus.shutdown()
        self.ctx.try_shutdown()


@pytest.fixture
def in_process():
    made = []

    def make(protocol, ros_args=(), **params):
        made.append(InProcess(protocol, ros_args, **params))
        return made[-1]

    yield make
    for m in made:
        m.close()


def _drives_off(emu):
    return not any(emu._motor_mode) if emu.protocol == "mit" else all(s.value == "switch on disabled" for s in emu._state)


@pytest.mark.parametrize("protocol", PROTOCOLS)
def test_an_exception_in_the_cycle_faults_and_the_drives_get_zero(in_process, protocol):
    """Whatever raises inside the cycle (here the drivers' poll, every cycle) latches a fault
    naming it, and the node goes on sending zero torque and disabling the drives."""
    a = in_process(protocol)
    node = a.start()
    a.enable()
    assert np.abs(a.emu.tau_motor).min() > 0.1, a.emu.tau_motor

    def broken(now):
        raise RuntimeError("a bug in poll")

    node.drives.poll = broken
    a.run(0.3, tau=[0.5, 0.5])
    b = node.bridge
    assert b.mode.value == "fault" and b.cause == "internal error: RuntimeError('a bug in poll')", b.cause
    assert node.internal_errors > 10 and not b.last_torque.any()
    assert _drives_off(a.emu) and not a.emu.tau_motor.any(), a.emu.tau_motor


def test_use_sim_time_cannot_be_set_at_run_time(in_process):
    from rclpy.parameter import Parameter
    node = in_process("mit").start()
    result = node.set_parameters([Parameter("use_sim_time", value=True)])[0]
    assert not result.successful and "use_sim_time" in result.reason, result
    assert not node.get_parameter("use_sim_time").value and not node.get_clock().ros_time_is_active
    before = node.bridge.command_timeout
    result = node.set_parameters_atomically([Parameter("command_timeout", value=0.5), Parameter("use_sim_time", value=True)])
    assert not result.successful and node.bridge.command_timeout == before  # a refused set applies nothing
    assert node.set_parameters([Parameter("command_timeout", value=0.5)])[0].successful
    assert node.bridge.command_timeout == 0.5


@pytest.mark.parametrize("protocol", PROTOCOLS)
def test_a_failure_late_in_start_up_stops_the_drives_and_closes_the_bus(in_process, monkeypatch, protocol):
    """After the drives are configured (CiA 402: NMT operational) something else fails; the
    node stops the drives (CiA 402: back to pre-operational) and closes the bus."""
    import cfontsm_ros.nodes.bridge as bridge_node
    seen = []

    def broken(node, topics):
        seen.append(node)
        raise RuntimeError("recorder cannot start")

    monkeypatch.setattr(bridge_node, "start_recording", broken)
    a = in_process(protocol)
    with pytest.raises(RuntimeError, match="recorder cannot start"):
        a.start()
    node = seen[0]
    assert node.bus._is_shutdown
    if protocol == "cia402":
        end = time.monotonic() + 2.0
        while any(a.emu.nmt(i) != "PRE-OPERATIONAL" for i in range(2)) and time.monotonic() < end:
            time.sleep(0.01)
        assert [a.emu.nmt(i) for i in range(2)] == ["PRE-OPERATIONAL"] * 2
    node.destroy_node()


@pytest.mark.parametrize("offset", [[0.0, 0.0], [0.1, 0.0]])
def test_mit_set_zero_only_with_every_offset_zero(in_process, offset):
    """SET_ZERO makes the motors read 0 at the present pose, but the joint angle is
    direction (theta - offset) / ratio: with an offset the joints, their soft limits and the
    enable check would be off by -direction offset / ratio. So it is refused, naming it."""
    from std_srvs.srv import Trigger
    a = in_process("mit", offset=offset)
    node = a.start()
    a.run(0.1)
    q = node.bridge.sample.q.copy()                      # hanging at rest: -pi/2, 0 (minus the offset)
    r = node._on_set_zero(Trigger.Request(), Trigger.Response())
    a.run(0.1)
    if any(offset):
        assert not r.success and "set_zero needs parameter 'offset' = 0 for every joint" in r.message, r.message
        assert np.allclose(node.bridge.sample.q, q, atol=0.01) and not a.emu._zero.any()
    else:
        assert r.success, r.message
        assert abs(q[0] + math.pi / 2) < 0.05 and np.allclose(node.bridge.sample.q, 0.0, atol=0.01)


def _two_publishers(ctx, topic, node, seconds=5.0):
    """Two publishers on ``topic`` (two nodes of ``ctx``), once ``node`` sees both in the graph."""
    import rclpy
    from sensor_msgs.msg import JointState
    others = [rclpy.create_node(f"commander{i}", context=ctx) for i in range(2)]
    for other in others:
        other.create_publisher(JointState, topic, 10)
    end = time.monotonic() + seconds
    while node.count_publishers(topic) < 2 and time.monotonic() < end:
        time.sleep(0.02)
    assert node.count_publishers(topic) == 2
    return others


def test_two_commanders_on_a_remapped_command_topic_fault_the_bridge(in_process):
    """Graph queries take a topic name as given, not remapped: the check must ask for the
    subscription's own name, or under a remap it counts another topic's publishers."""
    a = in_process("mit", ros_args=["-r", "motor_torque_cmd:=/arm/cmd"])
    node = a.start()
    assert node._sub_cmd.topic_name == "/arm/cmd"
    others = _two_publishers(a.ctx, "/arm/cmd", node)
    try:
        node._check_commanders()
        assert node.bridge.mode.value == "fault" and node.bridge.cause.startswith(
            "2 publishers on /arm/cmd (two commanders)"), node.bridge.cause
    finally:
        for other in others:
            other.destroy_node()


def test_two_commanders_on_a_remapped_command_topic_zero_the_sim_plant():
    import rclpy
    from rclpy.context import Context
    from sensor_msgs.msg import JointState

    from cfontsm_ros.nodes.sim_plant import SimPlantNode
    ctx = Context()
    rclpy.init(context=ctx, args=["--ros-args", "-r", "motor_torque_cmd:=/arm/cmd"])
    try:
        plant = SimPlantNode(context=ctx)
        others = _two_publishers(ctx, "/arm/cmd", plant)
        m = JointState(name=["joint1", "joint2"], effort=[1.0, 1.0])
        m.header.stamp = plant.get_clock().now().to_msg()
        plant._on_cmd(m)
        plant._count_commanders()
        tau, until = plant._command()
        assert not tau.any() and until == 0, (tau, until)
        assert plant._cause == "2 publishers on /arm/cmd (two commanders)", plant._cause
        for other in others:
            other.destroy_node()
        plant.destroy_node()
    finally:
        ctx.try_shutdown()


class Published:
    """Stands in for a publisher: keeps what was published."""

    def __init__(self):
        self.sent = []

    def publish(self, msg):
        self.sent.append(msg)


def test_the_bridge_diagnostics_say_whether_commands_arrive_in_every_mode(in_process):
    """``command`` is what the checklist waits for ("fresh") before enabling the controller,
    and a monitor reads the bus status: both must be about now, whatever the mode."""
    a = in_process("mit")
    node = a.start()
    node._pub_diag = Published()

    def bus():
        node._diagnostics()
        st = node._pub_diag.sent[-1].status[0]
        return st.level, st.message, {kv.key: kv.value for kv in st.values}["command"]

    a.run(0.1)
    assert bus() == (b"\x00", "disabled", "no command yet")
    a.run(0.1, tau=[0.0, 0.0])                     # a controller's zero torque, bridge disabled
    assert bus() == (b"\x00", "disabled", "fresh")
    a.run(0.6)                                     # the commander left (command_timeout 0.5 s)
    level, message, command = bus()
    assert level == b"\x00" and message == "disabled" and command.startswith("command is stale: received"), command
    a.enable()
    assert bus() == (b"\x00", "running", "fresh")
    a.run(0.6)                                     # running, and the commands stop: zero torque
    level, message, command = bus()
    assert level == b"\x01" and message.startswith("running: zero torque, command is stale"), message


@pytest.mark.parametrize("name,value,expect", [
    ("can.bitrate", 0, "parameter 'can.bitrate' = 0: in 10000..1000000 bit/s"),   # the bus load divides by it
    ("mit.reply_id", 0x800, "parameter 'mit.reply_id' = 2048: in 0..2047"),
    ("cia402.heartbeat_ms", -100, "parameter 'cia402.heartbeat_ms' = -100: in 0..65535 ms"),
    ("drive_timeout_ms", 70000, "parameter 'drive_timeout_ms' = 70000: in 0..60000 ms"),
])
def test_bridge_refuses_hardware_numbers_out_of_range_naming_them(in_process, name, value, expect):
    a = in_process("cia402" if name.startswith("cia402") else "mit", **{name: value})
    with pytest.raises(ValueError, match=re.escape(expect)):
        a.start()


@pytest.mark.process
def test_the_nodes_of_one_process_run_on_the_last_ones_loop_settings():
    """emulated_arm spins drive_emulator and bridge in one loop: a loop setting given to the
    bridge (checklist step 6 names the bridge) applies, and the emulator's other one is named."""
    import select

    from cfontsm_ros.tools.processes import start_node
    proc = start_node("emulated_arm", [CFG / "hardware_mit.yaml"], ["bridge:cpu_dma_latency:=1000000"])
    out, end = "", time.monotonic() + 30.0
    try:
        # the bridge holds it (root) or says it was refused: either way it is the bridge's value
        while not re.search(r"\[bridge\].*(held at 1000000 µs|cpu_dma_latency 1000000)", out):
            assert time.monotonic() < end and proc.poll() is None, out
            if select.select([proc.stdout], [], [], 0.5)[0]:
                out += proc.stdout.readline()
    finally:
        assert stop_node(proc) == 0
    assert "[drive_emulator]: ['cpu_dma_latency'] are bridge's, [1000000]: one loop runs" in out, out


def test_a_silent_drive_on_a_device_clock_is_not_published_as_fresh(in_process):
    """An interface whose frame timestamps are a device's clock (not this host's): the bridge
    stamps joint_states with the newest feedback's arrival, so silent drives' last sample ages."""
    a = in_process("mit")
    node = a.start()
    node._pub = Published()
    poll = node.drives.poll

    def device_clock(now):
        poll(now)
        node.drives.stamp = 1234.5 if math.isfinite(node.drives.stamp) else node.drives.stamp  # s since power-up

    node.drives.poll = device_clock
    a.run(0.1)
    stamp = node._pub.sent[-1].header.stamp
    assert abs(time.time() - (stamp.sec + 1e-9 * stamp.nanosec)) < 0.05
    a._stop.set()                          # the drives fall silent
    a._thread.join(2.0)
    a.run(0.3)
    stamp = node._pub.sent[-1].header.stamp
    assert time.time() - (stamp.sec + 1e-9 * stamp.nanosec) > 0.25


def test_motor_feedback_publishes_the_estimate_and_what_was_measured(in_process):
    """feedback: motor: joint_states carry the link angle estimated, motor_states the drives'
    motor angle, apart by the cable's deflection under the torque; the diagnostics say so. With
    link feedback there is no motor_states publisher."""
    assert in_process("mit").start()._pub_motor is None
    a = in_process("mit", feedback="motor")
    node = a.start()
    node._pub, node._pub_motor, node._pub_diag = Published(), Published(), Published()
    a.enable()
    a.run(0.5, tau=[1.5, 0.8])
    js, ms = node._pub.sent[-1], node._pub_motor.sent[-1]
    assert js.header.stamp == ms.header.stamp and list(js.effort) == list(ms.effort)
    deflection, plant = np.subtract(ms.position, js.position), a.emu.plant
    assert deflection[0] > 5e-4                                                       # mrad under 1.5 N m
    np.testing.assert_allclose(deflection, plant.th - plant.q, atol=1e-3)            # the cable's
    np.testing.assert_array_equal(ms.position, node.bridge.sample.th)                # what the drives measured
    np.testing.assert_array_equal(js.position, node.bridge.sample.q)
    node._diagnostics()
    values = {kv.key: kv.value for kv in node._pub_diag.sent[-1].status[0].values}
    assert values["feedback"] == "motor" and "Ks [800.0, 500.0]" in values["link_estimate"], values
    assert values["deflection_mrad"] == str([round(1e3 * x, 3) for x in node.bridge.sample.th - node.bridge.sample.q])


def test_a_link_encoder_beside_the_motors_publishes_both_as_measured(in_process):
    """feedback: both (CiA 402 drives that read a link encoder too): joint_states carry the
    link encoder's angle, motor_states the motor's, nothing estimated; the diagnostics give the
    deflection measured. MIT replies carry one angle: refused, naming why."""
    a = in_process("cia402", emulator_feedback="both", feedback="both")
    node = a.start()
    node._pub, node._pub_motor, node._pub_diag = Published(), Published(), Published()
    a.enable()
    a.run(0.5, tau=[1.5, 0.8])
    js, ms = node._pub.sent[-1], node._pub_motor.sent[-1]
    assert js.header.stamp == ms.header.stamp and node.bridge.estimator is None
    np.testing.assert_array_equal(js.position, node.bridge.sample.q)                 # the link encoder's
    np.testing.assert_array_equal(ms.position, node.bridge.sample.th)                # the motor encoder's
    deflection, plant = np.subtract(ms.position, js.position), a.emu.plant
    assert deflection[0] > 5e-4                                                       # mrad under 1.5 N m
    np.testing.assert_allclose(deflection, plant.th - plant.q, atol=1e-3)
    node._diagnostics()
    values = {kv.key: kv.value for kv in node._pub_diag.sent[-1].status[0].values}
    assert values["feedback"] == "both" and "link_estimate" not in values, values
    assert values["deflection_mrad"] == str([round(1e3 * x, 3) for x in node.bridge.sample.th - node.bridge.sample.q])
    with pytest.raises(ValueError, match="MIT replies carry one angle"):
        in_process("mit", feedback="both").start()
