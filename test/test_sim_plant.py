"""The sim_plant node's tick called directly, in this process: how a late tick moves the arm
(the topic-level tests are in test_nodes.py and test_fault_matrix.py)."""

import math

import numpy as np
import pytest
from nodehelp import CFG

pytestmark = pytest.mark.ros


@pytest.fixture
def plant():
    """``plant(*overrides)``: a SimPlantNode on sim_plant.yaml and ``name:=value`` overrides."""
    import rclpy

    from cfontsm_ros.nodes.sim_plant import SimPlantNode
    made = []

    def make(*overrides):
        rclpy.init(args=["--ros-args", "--params-file", str(CFG / "sim_plant.yaml")]
                   + [x for o in overrides for x in ("-p", o)])
        made.append(SimPlantNode())
        return made[-1]
    yield make
    for node in made:
        node.destroy_node()
    rclpy.try_shutdown()


def late(node, seconds: float, command=None, stamped_at: float = 0.0) -> None:
    """Make the next tick ``seconds`` late (the plant at rest since then), with ``command``
    (N m per joint) the newest, stamped ``stamped_at`` s after the tick was due."""
    import time

    from rclpy.time import Time
    from sensor_msgs.msg import JointState
    node._t0 = time.perf_counter() - seconds
    node._ros_t0 = node.get_clock().now().nanoseconds - int(seconds * 1e9)
    if command is not None:
        stamp = Time(nanoseconds=node._ros_t0 + int(stamped_at * 1e9)).to_msg()
        node._cmd = JointState(name=node.joints, effort=list(command))
        node._cmd.header.stamp = stamp


def test_a_late_tick_moves_the_arm_as_the_real_one_would_have_moved(plant):
    """A tick 100 ms late at 500 Hz steps the plant 50 times, as the arm moved meanwhile: with
    the newest command while it counted (stamped 31 ms into the wait, command_timeout 40 ms:
    35 steps), zero torque after; the sample is stamped with the plant's time, 100 ms on. The
    same steps offline give the same state to 1e-12."""
    from cfontsm_ros.offline.scenario import plant_arm
    from cfontsm_ros.plant import Actuator, CableDrivenArm
    node = plant("rate_hz:=500.0", "command_timeout:=0.04")
    late(node, 0.101, command=[2.0, 1.0], stamped_at=0.031)  # 0.101: half a period from a rounding edge
    node._tick()
    assert node._steps == 50 and node._dropped == 0
    assert node._cause.endswith("ms old (limit 40 ms)"), node._cause
    assert node._applied.tolist() == [0.0, 0.0]
    stamp = node._msg.header.stamp
    assert stamp.sec * 10**9 + stamp.nanosec == node._ros_t0 + 100_000_000

    arm, actuator = CableDrivenArm(*plant_arm({})), Actuator([20.0, 10.0])
    arm.reset(node.q0)
    for k in range(50):
        arm.step(actuator.apply(np.array([2.0, 1.0]) if k < 35 else np.zeros(2), 1 / 500), 1 / 500)
    np.testing.assert_allclose(node.plant.state, arm.state, rtol=0, atol=1e-12)
    assert np.abs(arm.state[:2] - node.q0).max() > 1e-4  # it moved: the test can tell a frozen arm


def test_a_tick_later_than_a_quarter_second_drops_the_rest(plant):
    """A tick 1 s late steps the plant 0.25 s (MAX_CATCH_UP_S) and counts the rest as dropped."""
    from cfontsm_ros.nodes.sim_plant import MAX_CATCH_UP_S
    node = plant("rate_hz:=500.0")
    late(node, 1.001)
    node._tick()
    assert node._steps == 500 and node._dropped == 500 - math.floor(MAX_CATCH_UP_S * 500)
    assert node._cause == "no command yet"
