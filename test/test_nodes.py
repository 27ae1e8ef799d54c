"""Topic-level integration tests: controller and sim_plant as separate processes on loopback.

Each test starts the nodes it needs with ``python -m cfontsm_ros.nodes.<name> --ros-args``
(what ``ros2 run`` starts) in this run's own ROS_DOMAIN_ID, and talks to them from a test node.
Bounds are generous: the machine has 2 cores and is shared.
"""

import math
import os
import signal
import time

import numpy as np
import pytest
from nodehelp import CFG, clear, diag, enable, last_cmd, rate_args, set_params, stack_rate, start_loop, wait_for

from cfontsm_ros.records.analysis import analyse
from cfontsm_ros.tools.processes import start_node, stop_node

pytestmark = [pytest.mark.ros, pytest.mark.process, pytest.mark.slow]


def test_closed_loop_tracks_and_keeps_rate(rec, nodes):
    start_loop(rec, nodes)  # 0.5 s state timeout: about tracking, a stall's fault is other tests' (CI saw 50.8 ms)
    clear(rec)
    rec.spin_for(8.0)
    res = analyse(rec.decode(), t_from=4.0)
    assert max(res["rmse"]) < 0.02, res["rmse"]            # rad; the reference swings 0.5 rad
    d = diag(rec)
    assert d["mode"] == "running" and d["level"] in (0, 1), d
    # the loop's rate by its own count; the recorder (best effort, depth 1, three 1 kHz topics in
    # Python) drops messages under load, so what it received is only a sanity check
    rate = stack_rate()
    assert 0.5 * rate < float(d["rate_hz"]) < 1.1 * rate, d
    assert res["command_rate_hz"] > 0.2 * rate, res["command_rate_hz"]
    cmds = np.array([c[2] for c in rec.decode()["motor_torque_cmd"]])
    assert np.isfinite(cmds).all() and np.abs(cmds).max() > 0.1


def test_plant_stopped_then_continued_faults_and_recovers(rec, nodes):
    plant, _ = start_loop(rec, nodes, state_timeout=0.05)
    rec.spin_for(1.0)
    rec.decode()
    os.kill(plant.pid, signal.SIGSTOP)
    t_stop = time.time()  # ROS (system) time, as the stamps; read after the stop, never before it
    wait_for(rec, lambda: last_cmd(rec) == [0.0, 0.0] and rec.data["motor_torque_cmd"][-1][0] > t_stop, 5.0,
             "zero torque after SIGSTOP")  # stamped after t_stop: a stall before it can fault sooner
    after = [(s - t_stop, v) for s, _, v in rec.data["motor_torque_cmd"] if s > t_stop]
    # No torque from a state older than state_timeout (50 ms): the plant's last state is
    # stamped before t_stop (its stamps never run ahead of the clock), so every command
    # stamped 50 ms after t_stop is zero.
    assert all(v == [0.0, 0.0] for t, v in after if t > 0.05), after[-5:]
    # The first zero command normally comes at 50 ms. A frozen plant can also hold the
    # controller inside its publish (Fast DDS shared-memory health check, see
    # bench/frozen_peer.py: about 1 s a check, 3 s seen on a loaded host); then the first
    # command after that is zero (above). Nothing is published meanwhile, the plant's own
    # command timeout holds, and the wait above bounds the hold at 5 s, as for a killed plant.
    wait_for(rec, lambda: rec.diagnostics.get("controller: loop", {}).get("mode") == "fault", 5.0, "fault")
    d = rec.diagnostics["controller: loop"]
    assert "stale" in d["cause"] and d["level"] == 2, d
    os.kill(plant.pid, signal.SIGCONT)
    rec.spin_for(1.0)
    assert diag(rec)["mode"] == "fault"  # stays in fault until enabled again
    # what follows is the recovery, not the 50 ms: a stall of a loaded host must not fault it
    assert set_params(rec, {"state_timeout": 0.5})[0][0].successful
    enable(rec)
    rec.spin_for(1.0)
    assert diag(rec)["mode"] == "running"
    assert max(abs(x) for x in last_cmd(rec)) > 0.0


def test_plant_killed_gives_zero_torque(rec, nodes):
    plant, _ = start_loop(rec, nodes)
    rec.spin_for(1.0)
    plant.kill()
    # 5 s, as for SIGSTOP: a plant killed while it holds its shared-memory port's lock holds
    # the controller inside publish until Fast DDS's health check gives up (1 s each; README, "Safety")
    wait_for(rec, lambda: last_cmd(rec) == [0.0, 0.0], 5.0, "zero torque after the plant died")
    d = diag(rec)
    assert d["mode"] == "fault", d


@pytest.mark.parametrize("bad,cause", [
    (dict(position=[math.nan, 0.0]), "non-finite"),
    (dict(position=[0.1]), "inconsistent lengths"),
    (dict(name=["joint1", "elbow"]), "missing"),
    (dict(position=[math.inf, 0.0]), "non-finite"),
])
def test_bad_joint_state_faults_without_non_finite_command(rec, nodes, bad, cause):
    from sensor_msgs.msg import JointState

    from cfontsm_ros.nodes.common import STREAM_PUB

    # A test publisher in Python on a loaded machine cannot promise 20 ms freshness.
    nodes("controller", [CFG / "controller.yaml"], ["state_timeout:=0.5"])
    pub = rec.node.create_publisher(JointState, "joint_states", STREAM_PUB)
    good = dict(name=["joint1", "joint2"], position=[-1.0, 0.3], velocity=[0.0, 0.0])

    def send(fields):
        msg = JointState(**fields)
        msg.header.stamp = rec.node.get_clock().now().to_msg()
        pub.publish(msg)

    try:
        clear(rec)
        end = time.monotonic() + 20
        ok = False
        while time.monotonic() < end and not ok:  # enable on good states
            send(good)
            rec.spin_for(0.01)
            if len(rec.decode()["motor_torque_cmd"]) > 5:
                ok, _ = rec.enable(True, timeout=2.0)
        assert ok
        for _ in range(30):
            send(good)
            rec.spin_for(0.005)
        for _ in range(20):
            send({**good, **bad})
            rec.spin_for(0.005)
        wait_for(rec, lambda: last_cmd(rec) == [0.0, 0.0], 2.0, "zero torque")
        d = diag(rec)
        assert d["mode"] == "fault" and cause in d["cause"], d
        cmds = np.array([c[2] for c in rec.decode()["motor_torque_cmd"]])
        assert np.isfinite(cmds).all()
    finally:
        rec.node.destroy_publisher(pub)


def test_parameter_sets_like_ros2_param_set(rec, nodes):
    nodes("controller", [CFG / "controller.yaml"])
    results, values = set_params(rec, {"cfontsm.lambda1": [1.5, 0.5]})
    assert not results[0].successful and "cfontsm.lambda1[0]" in results[0].reason, results[0].reason
    assert values[0] != [1.5, 0.5]
    results, values = set_params(rec, {"cfontsm.k1": [42.0, 43.0]})
    assert results[0].successful, results[0].reason
    assert values[0] == [42.0, 43.0]
    results, _ = set_params(rec, {"controller_type": "lqr"})
    assert not results[0].successful and "controller_type" in results[0].reason
    results, _ = set_params(rec, {"pid.kp": [-1.0, 1.0]})  # a law that is not running is checked too
    assert not results[0].successful and "pid.kp[0]" in results[0].reason, results[0].reason


def test_running_refuses_a_b_change_and_faults_on_the_following_error(rec, nodes):
    start_loop(rec, nodes)
    results, _ = set_params(rec, {"cfontsm.b2": [0.5, 0.5]})
    assert not results[0].successful and "'cfontsm.b2'" in results[0].reason, results[0].reason
    results, _ = set_params(rec, {"tde_torque": "effort"})
    assert results[0].successful, results[0].reason
    rec.spin_for(0.5)
    assert diag(rec)["mode"] == "running"
    results, _ = set_params(rec, {"tracking_error_limit": 1e-5})
    assert results[0].successful, results[0].reason
    wait_for(rec, lambda: diag(rec)["mode"] == "fault", 5.0, "fault")
    assert "tracking error" in diag(rec)["cause"]
    results, values = set_params(rec, {"cfontsm.b2": [0.5, 0.5]})  # not running: taken
    assert results[0].successful and values[0] == [0.5, 0.5], results[0].reason


NOBODY_LISTENS = """
import time, rclpy
from sensor_msgs.msg import JointState
from cfontsm_ros.nodes.controller import ControllerNode
rclpy.init(args=[])
node = ControllerNode()
msg = JointState(name=["joint1", "joint2"], position=[-0.9, 0.35], velocity=[0.0, 0.0])
def fresh():
    msg.header.stamp = node.get_clock().now().to_msg()
    node._on_state(msg)
fresh()
print(node._enable())
other = rclpy.create_node("listener")
other.create_subscription(JointState, "motor_torque_cmd", lambda m: None, 1)
end = time.monotonic() + 20
while not node._pub_cmd.get_subscription_count() and time.monotonic() < end:
    rclpy.spin_once(node, timeout_sec=0.02)
fresh()
print(node._enable())
"""


def test_no_enable_while_nothing_subscribes_to_the_commands():
    """In a domain of its own, so the test recorder's subscription does not count."""
    import subprocess
    import sys

    from cfontsm_ros.tools.processes import ros_env

    env = ros_env() | {"ROS_DOMAIN_ID": str((int(os.environ["ROS_DOMAIN_ID"]) + 50) % 100 + 1)}
    p = subprocess.run([sys.executable, "-c", NOBODY_LISTENS], env=env, capture_output=True, text=True, timeout=60)
    lines = [ln for ln in p.stdout.splitlines() if ln.startswith("(")]
    assert lines == ["(False, 'not enabled: nothing subscribes to motor_torque_cmd yet')", "(True, 'running')"], p


SIM_TIME = """
import time, rclpy
from rclpy.parameter import Parameter
from cfontsm_ros.nodes.controller import ControllerNode
rclpy.init(args=[])
node = ControllerNode()
for sim in (False, True, False):
    ok = node.set_parameters([Parameter("use_sim_time", value=sim)])[0].successful
    print(sim, ok, abs(node._now_ns() - time.time_ns()) < 1e9,
          abs(node._now_ns() - node.get_clock().now().nanoseconds) < 1e9)
"""


def test_the_tick_clock_follows_use_sim_time():
    """The tick reads the system clock, or the ROS clock (no /clock here: 0) once use_sim_time
    is set at run time, and the system clock again when it is cleared."""
    import subprocess
    import sys

    from cfontsm_ros.tools.processes import ros_env

    env = ros_env() | {"ROS_DOMAIN_ID": str((int(os.environ["ROS_DOMAIN_ID"]) + 51) % 100 + 1)}
    p = subprocess.run([sys.executable, "-c", SIM_TIME], env=env, capture_output=True, text=True, timeout=60)
    assert p.stdout.split("\n")[:3] == ["False True True True", "True True False True", "False True True True"], p


def test_bad_parameter_file_refuses_to_start(tmp_path):
    import subprocess
    import sys
    from pathlib import Path

    from cfontsm_ros.tools.processes import ros_env

    f = tmp_path / "bad.yaml"
    f.write_text("controller:\n  ros__parameters:\n    cfontsm:\n      gamma: [1.5, 0.5]\n")
    exe = Path(sys.executable).with_name("controller")  # the pip-installed console script
    cmd = [str(exe)] if exe.exists() else [sys.executable, "-m", "cfontsm_ros.nodes.controller"]
    p = subprocess.run(cmd + ["--ros-args", "--params-file", str(f), "-p", "autostart:=true"],
                       env=ros_env(), capture_output=True, text=True, timeout=60)
    assert p.returncode == 1 and "cfontsm.gamma[0]" in p.stderr, p.stderr
    f.write_text("controller:\n  ros__parameters:\n    rate_hz: fast\n")
    p = start_node("controller", [f])
    out, _ = p.communicate(timeout=60)
    assert p.returncode != 0 and "rate_hz" in out, out
    p = subprocess.run(cmd + ["--ros-args", "--params-file", str(tmp_path / "missing.yaml")],
                       env=ros_env(), capture_output=True, text=True, timeout=60)
    assert p.returncode == 1 and "cannot start" in p.stderr and "Traceback" not in p.stderr, p.stderr


def test_enable_disable_and_clean_shutdown(rec, nodes):
    _, ctrl = start_loop(rec, nodes, run=False)
    rec.spin_for(0.5)
    assert last_cmd(rec) == [0.0, 0.0] and diag(rec)["mode"] == "disabled"  # starts disabled
    enable(rec)
    rec.spin_for(1.0)
    assert max(abs(x) for x in last_cmd(rec)) > 0.0
    ok, _ = rec.enable(False)
    assert ok
    rec.spin_for(0.3)
    assert last_cmd(rec) == [0.0, 0.0]
    enable(rec)
    rec.spin_for(0.5)
    clear(rec)
    assert stop_node(ctrl) == 0
    rec.spin_for(0.5)
    assert last_cmd(rec) == [0.0, 0.0]  # its last word was zero torque


def test_joint_trajectory_is_followed(rec, nodes):
    from builtin_interfaces.msg import Duration
    from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

    _, ctrl = start_loop(rec, nodes)
    pub = rec.node.create_publisher(JointTrajectory, "controller/joint_trajectory", 10)
    try:
        rec.spin_for(1.0)
        goal = [-0.8, 0.5]
        msg = JointTrajectory(joint_names=["joint2", "joint1"], points=[  # by name, not order
            JointTrajectoryPoint(positions=[goal[1], goal[0]], time_from_start=Duration(sec=1))])
        for _ in range(5):  # the subscription may take a moment to match
            pub.publish(msg)
            rec.spin_for(0.1)
        rec.spin_for(2.0)
        ref = rec.decode()["reference"][-1][2]
        if not np.allclose(ref, goal, atol=1e-9):  # say what the controller said, not only the numbers
            stop_node(ctrl)
            pytest.fail(f"reference {ref}, not {goal}; diagnostics {rec.diagnostics.get('controller: loop')}; "
                        f"controller log: {ctrl.stdout.read()[-3000:]}")
        clear(rec)
        rec.spin_for(1.0)
        q = np.array(rec.decode()["joint_states"][-1][2])
        assert np.max(np.abs(q - goal)) < 0.02, q
    finally:
        rec.node.destroy_publisher(pub)


def test_bad_joint_trajectories_are_rejected_and_the_reference_goes_on(rec, nodes):
    from builtin_interfaces.msg import Duration
    from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

    _, ctrl = start_loop(rec, nodes)
    pub = rec.node.create_publisher(JointTrajectory, "controller/joint_trajectory", 10)
    bad = [(["joint1", "joint2"], [math.nan, 0.0], Duration(sec=1)),     # non-finite position
           (["joint1", "joint2"], [-0.8, 0.5], Duration(sec=0)),         # no time to get there
           (["joint1", "wrist"], [-0.8, 0.5], Duration(sec=1)),          # a joint it does not have
           (["joint1", "joint2"], [1.5, 0.3], Duration(nanosec=200_000_000))]  # ~2.5 rad in 0.2 s
    try:
        rec.spin_for(1.0)
        clear(rec)
        for _ in range(5):  # the subscription may take a moment to match
            for names, pos, t in bad:
                pub.publish(JointTrajectory(joint_names=names, points=[
                    JointTrajectoryPoint(positions=pos, time_from_start=t)]))
            rec.spin_for(0.1)
        rec.spin_for(0.5)
        d = diag(rec)
        assert d["mode"] == "running", d
        data = rec.decode()
        ref = np.array([r[2] for r in data["reference"]])
        stamps = np.array([r[0] for r in data["reference"]])
        cmds = np.array([c[2] for c in data["motor_torque_cmd"]])
        assert np.isfinite(ref).all() and np.isfinite(cmds).all()
        # still the smooth built-in reference (under 1.1 rad/s; the fast one would be 23 rad/s),
        # by stamps over 10 samples: the recorder may miss samples, and a tick preempted between
        # its two clock reads puts its stamp a period off (a sample-to-sample speed is not robust)
        speed = np.abs(ref[10:] - ref[:-10]).max(axis=1) / (stamps[10:] - stamps[:-10])
        assert speed.max() < 2.0, speed.max()
    finally:
        rec.node.destroy_publisher(pub)
    assert stop_node(ctrl) == 0
    out = ctrl.stdout.read()
    for words in ("needs finite positions", "time_from_start must be > 0 s", "missing",
                  "of joint1, over trajectory.max_velocity 3 rad/s"):
        assert "joint_trajectory rejected: " in out and words in out, out[-2000:]


def test_sim_plant_zeroes_bad_or_stale_commands(rec, nodes):
    from rclpy.duration import Duration
    from sensor_msgs.msg import JointState

    from cfontsm_ros.nodes.common import STREAM_PUB

    # 0.5 s: the test's commands come from Python beside a loaded plant; a good one must not go
    # stale between the last send and the joint state read. It commands the plant itself.
    nodes("sim_plant", [CFG / "sim_plant.yaml"], ["command_timeout:=0.5", "commanders:=[/cfontsm_demo]"])
    pub = rec.node.create_publisher(JointState, "motor_torque_cmd", STREAM_PUB)

    def applied_after(cmd, age=0.0, why=""):
        """Send ``cmd`` for 0.4 s, and on until the plant's diagnostics came, which must give
        ``why`` as the command's issue (the plant saw it; a command it dropped unseen would leave
        the last good one, which goes stale too); the torque the plant reports applied then.
        Diagnostics that say the plant's graph does not name this node's publisher yet (its
        commands dropped until it does: a second or more on a loaded host) do not count."""
        rec.diagnostics.pop("sim_plant: plant", None)
        end = time.monotonic() + 10.0
        for i in range(1000):
            if time.monotonic() > end:
                break
            if i >= 40 and "sim_plant: plant" in rec.diagnostics:
                if "does not name yet" not in rec.diagnostics["sim_plant: plant"].get("command", ""):
                    break
                rec.diagnostics.pop("sim_plant: plant")
            msg = JointState(**cmd)
            msg.header.stamp = (rec.node.get_clock().now() - Duration(nanoseconds=int(age * 1e9))).to_msg()
            pub.publish(msg)
            rec.spin_for(0.01)
        assert why in rec.diagnostics.get("sim_plant: plant", {}).get("command", "no diagnostics"), (cmd, why)
        rec.decode()
        return rec.applied

    try:
        clear(rec)  # joint states of an earlier test's plant must not count as this one's
        wait_for(rec, lambda: len(rec.decode()["joint_states"]) > 50, 30, "joint_states")
        # a node of an earlier test still shutting down must not command this plant
        wait_for(rec, lambda: rec.node.count_publishers("motor_torque_cmd") == 1, 15, "only this test commanding")
        good = dict(name=["joint2", "joint1"], effort=[0.5, 1.0])
        assert applied_after(good, why="fresh") == [1.0, 0.5]  # matched by name
        for bad, why in ((dict(good, effort=[math.nan, 1.0]), "non-finite command"),
                         (dict(good, name=["joint2", "wrist"]), "joint(s) ['joint1'] missing"),
                         (dict(good, effort=[1.0]), "2 names but 1 efforts"),
                         (dict(name=["joint2", "joint1", "wrist"], effort=[0.5, 1.0, 2.0]), "unknown joint(s) ['wrist']")):
            assert applied_after(bad, why=why) == [0.0, 0.0], bad
        assert applied_after(good, age=1.0, why="ms old") == [0.0, 0.0]  # 1 s old: stale
        assert applied_after(good, age=-30.0, why="in the future") == [0.0, 0.0]  # 30 s ahead: never stale, refused
    finally:
        rec.node.destroy_publisher(pub)


def _sched(pid: int, tid: int) -> tuple[int, int]:
    """(policy, rt priority) of one thread, from /proc (fields 41 and 18, after the name)."""
    with open(f"/proc/{pid}/task/{tid}/stat") as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return int(fields[38]), -1 - int(fields[15])


def test_thread_and_middleware_priority_run_under_sched_fifo(rec, nodes):
    import subprocess
    import sys
    allowed = subprocess.run([sys.executable, "-c", "import os; os.sched_setscheduler(0, os.SCHED_FIFO, "
                              "os.sched_param(20))"], capture_output=True).returncode == 0
    nodes("sim_plant", [CFG / "sim_plant.yaml"], rate_args())
    # 0.5 s: about the priorities, not stalls (a loaded host stalls a normal-priority node for tens of ms)
    ctrl = nodes("controller", [CFG / "controller.yaml"],
                 ["state_timeout:=0.5", "thread_priority:=20", "middleware_priority:=10", *rate_args()])
    clear(rec)
    wait_for(rec, lambda: len(rec.decode()["joint_states"]) > 50, 30, "joint_states")
    enable(rec)
    rec.spin_for(1.0)
    d = diag(rec)
    assert d["mode"] == "running" and max(abs(x) for x in last_cmd(rec)) > 0.0, d
    main = _sched(ctrl.pid, ctrl.pid)
    dds = [_sched(ctrl.pid, int(t)) for t in os.listdir(f"/proc/{ctrl.pid}/task")
           if open(f"/proc/{ctrl.pid}/task/{t}/comm").read().startswith("dds.")]
    assert stop_node(ctrl) == 0
    out = ctrl.stdout.read()
    if allowed:
        assert main == (os.SCHED_FIFO, 20) and "SCHED_FIFO priority 20" in out, (main, out)
        assert dds and all(d == (os.SCHED_FIFO, 10) for d in dds), dds
    else:
        assert main[0] == os.SCHED_OTHER and "SCHED_FIFO refused" in out, (main, out)
        assert "middleware_priority 10: SCHED_FIFO refused" in out, out


def test_cpu_affinity_pins_every_thread_cpu_dma_latency_holds_and_a_bad_one_refuses_to_start(rec, nodes):
    if os.cpu_count() < 2:
        pytest.skip("on one CPU, pinning is the default")
    cpu = max(os.sched_getaffinity(0))
    may_hold = os.access("/dev/cpu_dma_latency", os.W_OK)
    plant = nodes("sim_plant", [CFG / "sim_plant.yaml"], [f"cpu_affinity:=[{cpu}]", "cpu_dma_latency:=0"])
    clear(rec)
    wait_for(rec, lambda: len(rec.decode()["joint_states"]) > 50, 30, "joint_states")
    tasks = os.listdir(f"/proc/{plant.pid}/task")
    pinned = {t: os.sched_getaffinity(int(t)) for t in tasks}
    held = [fd for fd in os.listdir(f"/proc/{plant.pid}/fd")
            if os.readlink(f"/proc/{plant.pid}/fd/{fd}") == "/dev/cpu_dma_latency"]
    assert len(tasks) > 3 and all(c == {cpu} for c in pinned.values()), pinned  # DDS threads too
    assert stop_node(plant) == 0
    out = plant.stdout.read()
    assert f"all threads on CPUs [{cpu}]" in out, out
    if may_hold:  # the request lasts while the file is open
        assert len(held) == 1 and "CPU wake-up latency held at 0 µs" in out, (held, out)
    else:
        assert not held and "cpu_dma_latency 0: /dev/cpu_dma_latency refused it" in out, (held, out)
    bad = start_node("sim_plant", [CFG / "sim_plant.yaml"], ["cpu_affinity:=[4096]"])
    out, _ = bad.communicate(timeout=60)
    assert bad.returncode == 1 and "cpu_affinity" in out and "[4096]" in out, out


class _LoggingNode:
    def __init__(self):
        self.said = []

    def get_logger(self):
        class Log:
            warning = info = self.said.append
        return Log()


def test_thread_priority_refused_is_a_warning(monkeypatch):
    from cfontsm_ros.nodes import common

    def refuse(*args):
        raise PermissionError(1, "Operation not permitted")

    monkeypatch.setattr(common.os, "sched_setscheduler", refuse)
    node = _LoggingNode()
    common.set_thread_priority(node, 50)
    assert "thread_priority 50: SCHED_FIFO refused (Operation not permitted)" in node.said[0]
    common.set_thread_priority(node, 0)  # 0: not even tried
    assert len(node.said) == 1


def test_cpu_affinity_refused_is_a_warning_and_the_default_is_not_tried(monkeypatch):
    from cfontsm_ros.nodes import common

    if os.cpu_count() < 2:
        pytest.skip("on one CPU, [0] is the default")
    tried = []

    def refuse(tid, cpus):
        tried.append(cpus)
        raise OSError(22, "Invalid argument")

    monkeypatch.setattr(common.os, "sched_setaffinity", refuse)
    node = _LoggingNode()
    common.set_cpu_affinity(node, range(os.cpu_count()))  # the default: left as started
    assert tried == [] and node.said == []
    common.set_cpu_affinity(node, [0])
    assert tried == [{0}] and "cpu_affinity [0] refused (Invalid argument)" in node.said[0], node.said


def test_cpu_dma_latency_writes_an_s32_and_keeps_the_file_open_and_refused_is_a_warning(tmp_path):
    import struct

    from cfontsm_ros.nodes import common

    node, f = _LoggingNode(), tmp_path / "cpu_dma_latency"
    f.write_bytes(b"")
    fd = common.hold_cpu_dma_latency(node, 25, str(f))
    try:
        assert struct.unpack("=i", f.read_bytes()) == (25,) and os.fstat(fd).st_ino == f.stat().st_ino
    finally:
        os.close(fd)
    assert "held at 25 µs" in node.said[0]
    assert common.hold_cpu_dma_latency(node, -1, str(tmp_path / "never")) is None  # -1: not asked
    assert len(node.said) == 1 and not (tmp_path / "never").exists()
    assert common.hold_cpu_dma_latency(node, 0, str(tmp_path / "missing" / "file")) is None
    assert "cpu_dma_latency 0:" in node.said[1] and "refused it (No such file or directory)" in node.said[1]

