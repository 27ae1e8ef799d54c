"""The controller node's callbacks called directly, in this process: what enable, joint
states, trajectories and parameter sets do to its mode and its commands. No other node runs;
the command publisher is replaced by a list (the topic-level tests are in test_nodes.py)."""

import re
import time

import pytest
from nodehelp import CFG

pytestmark = pytest.mark.ros


class Commands:
    """Stands in for the motor_torque_cmd publisher: keeps what was published."""

    def __init__(self):
        self.subscribers, self.sent = 1, []

    def get_subscription_count(self):
        return self.subscribers

    def publish(self, msg):
        self.sent.append(list(msg.effort))


@pytest.fixture
def controller():
    """``controller(*overrides)``: a ControllerNode on controller.yaml and ``name:=value``
    overrides, state_timeout 1 s (a stall of a loaded host is no fault here)."""
    import rclpy

    from cfontsm_ros.nodes.controller import ControllerNode
    made = []

    def make(*overrides):
        args = ["--ros-args", "--params-file", str(CFG / "controller.yaml"), "-p", "state_timeout:=1.0"]
        rclpy.init(args=args + [x for o in overrides for x in ("-p", o)])
        node = ControllerNode()
        node._pub_cmd = Commands()
        made.append(node)
        return node
    yield make
    for node in made:
        node.destroy_node()
    rclpy.try_shutdown()


def state(q=(-1.5708, 0.0), dq=(0.0, 0.0), effort=(0.0, 0.0), stamp_ns=None):
    from sensor_msgs.msg import JointState
    msg = JointState(name=["joint1", "joint2"], position=list(q), velocity=list(dq), effort=list(effort))
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(stamp_ns or time.time_ns(), 1_000_000_000)
    return msg


def enable(node, on=True):
    from std_srvs.srv import SetBool
    return node._on_enable(SetBool.Request(data=on), SetBool.Response())


def run(node, ticks, **kw):
    """``ticks`` periods, each with a new joint state; the commands published."""
    for _ in range(ticks):
        node._on_state(state(**kw))
        time.sleep(0.001)
        node._tick()
    return node._pub_cmd.sent[-ticks:]


def running(controller, *overrides):
    node = controller(*overrides)
    node._on_state(state())
    assert enable(node).success
    run(node, 20)
    return node


def test_disable_ends_a_pending_autostart(controller):
    node = controller("autostart:=true")
    node._pub_cmd.subscribers = 0  # nothing hears the commands yet: autostart waits
    node._on_state(state())
    assert node.loop.mode.value == "disabled"
    assert enable(node, False).success
    node._pub_cmd.subscribers = 1
    run(node, 5)
    assert node.loop.mode.value == "disabled"
    assert all(c == [0.0, 0.0] for c in node._pub_cmd.sent)


def test_enable_while_running_keeps_the_law_as_it_is(controller):
    node = running(controller)
    t_enable = node.loop.t_enable
    r = enable(node)
    assert r.success and r.message == "already running"
    assert node.loop.t_enable == t_enable and node.loop.mode.value == "running"


@pytest.mark.parametrize("glitch,cause", [
    ({"dq": (1e3, 0.0)}, "velocity +1000.000 rad/s on joint1 over velocity_limit 10 rad/s"),
    ({"effort": (0.0, -1e6)}, "effort -1000000.000 N m on joint2 over 2 x torque_limit 20 N m"),
])
def test_an_implausible_velocity_or_effort_is_a_fault_not_a_torque(controller, glitch, cause):
    node = running(controller, "tde_torque:=effort")  # the effort is checked where the TDE takes it
    assert run(node, 1, **glitch) == [[0.0, 0.0]]
    assert node.loop.mode.value == "fault" and cause in node.loop.cause, node.loop.cause
    assert run(node, 5) == [[0.0, 0.0]] * 5  # until ~/enable


def test_a_position_jump_is_a_velocity_fault_without_measured_velocities(controller):
    node = running(controller)
    run(node, 5, dq=())  # the law differences the positions
    assert node.loop.mode.value == "running"
    assert run(node, 1, q=(-1.5708 + 0.1, 0.0), dq=()) == [[0.0, 0.0]]  # 0.1 rad in a period
    assert "velocity" in node.loop.cause and "velocity_limit" in node.loop.cause, node.loop.cause


def test_states_that_stopped_for_longer_than_state_timeout_are_a_fault_though_the_newest_is_fresh(controller):
    """A tick held through the gap (inside a publish to a frozen sim_plant: 3 of 40 SIGSTOPs of
    100 ms held it for all of them) sees only a fresh state afterwards; the gap is still a fault."""
    node = running(controller, "state_timeout:=0.05")
    node._on_state(state())
    time.sleep(0.1)  # no tick: the loop was held
    assert run(node, 1) == [[0.0, 0.0]]
    assert node.loop.mode.value == "fault", node.loop.cause
    # and the cause says the loop itself was held (100 periods at 1 kHz), not only the states
    assert re.fullmatch(r"joint state is stale: none arrived for \d+\.\d ms before this one \(limit 50 ms\) "
                        r"\((\d+) periods passed without a tick before this one\)", node.loop.cause), node.loop.cause
    node._on_state(state())
    time.sleep(0.1)  # a wait while disabled is none of the next enable's business
    node._on_state(state())
    assert enable(node).success and run(node, 20)[-1] != [0.0, 0.0]


def test_the_law_differences_stamps_to_the_nanosecond(controller):
    """Stamps 1 ms apart reach the differentiator as 1 ms apart (as one float near 1.8e9 s a
    stamp is good to 238 ns only)."""
    node = running(controller)
    t0 = time.time_ns() + 5_000_000
    for k in range(5):
        node._on_state(state(stamp_ns=t0 + k * 1_000_000))
        time.sleep(0.001)
        node._tick()
    assert node.loop.mode.value == "running"
    assert abs(node.loop.ctrl._diff.spacing - 1e-3) < 1e-12, node.loop.ctrl._diff.spacing


def test_a_built_in_reference_over_the_trajectory_limits_is_rejected(controller):
    from rclpy.parameter import Parameter
    node = controller()
    for f in (5.0, -5.0):  # 15.7 rad/s either way
        r = node.set_parameters([Parameter("reference.frequency_hz", value=[f, 0.4])])[0]
        assert not r.successful and "reference.amplitude" in r.reason and "max_velocity" in r.reason, r.reason
    r = node.set_parameters([Parameter("trajectory.max_acceleration", value=1.0)])[0]  # the default asks 2.5
    assert not r.successful and "acceleration 2.53 rad/s^2 of joint2" in r.reason, r.reason
    assert node.set_parameters([Parameter("reference.frequency_hz", value=[0.5, 0.4])])[0].successful


def trajectory(names, points, dt=0.5):
    from builtin_interfaces.msg import Duration
    from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint
    return JointTrajectory(joint_names=names, points=[
        JointTrajectoryPoint(positions=p, time_from_start=Duration(sec=int(dt * k), nanosec=int(dt * k % 1 * 1e9)))
        for k, p in enumerate(points, start=1)])


def test_trajectories_with_unknown_joints_or_too_many_points_are_rejected(controller):
    from cfontsm_ros.control.trajectory import Spline
    node = running(controller, "trajectory.max_points:=10")
    before = node.loop.reference
    for msg in (trajectory(["joint1", "joint2", "wrist"], [[-1.5, 0.1, 0.0]]),
                trajectory(["joint1", "joint2"], [[-1.5, 0.1]] * 11),
                trajectory(["joint1", "joint2"], [[-1.5, 0.1, 0.0]])):  # a point with 3 positions
        node._on_trajectory(msg)
        assert node.loop.reference is before
    node._on_trajectory(trajectory(["joint2", "joint1"], [[0.1, -1.5]] * 10))
    assert isinstance(node.loop.reference, Spline)


@pytest.mark.parametrize("body,name", [
    ("state_timeout: soon", "state_timeout"),              # wrong type
    ("cfontsm:\n      k1: [-5.0, 1.0]", "cfontsm.k1"),      # out of range
    ("thread_priority: 100", "thread_priority"),           # out of range
])
def test_a_bad_parameter_file_stops_the_node_before_anything_is_published(tmp_path, monkeypatch, body, name):
    """What test_fault_matrix checks over the topic, where a short-lived publisher may go
    unheard: here every publish of the process is seen."""
    import rclpy
    from rclpy.publisher import Publisher

    from cfontsm_ros.nodes.controller import ControllerNode
    sent = []
    monkeypatch.setattr(Publisher, "publish", lambda self, msg: sent.append(self.topic_name))
    f = tmp_path / "bad.yaml"
    f.write_text(f"controller:\n  ros__parameters:\n    autostart: true\n    {body}\n")
    rclpy.init(args=["--ros-args", "--params-file", str(f)])  # alone: see the README on two files
    try:
        with pytest.raises(Exception, match=re.escape(name)):
            ControllerNode()
    finally:
        rclpy.try_shutdown()
    assert "/motor_torque_cmd" not in sent, sent
