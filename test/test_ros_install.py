"""The no-ROS install path: ROS 2 Jazzy from PyPI wheels (extra ``ros``) talks on loopback.

Skipped where rclpy is not installed, unless CFONTSM_REQUIRE_ROS=1 (as in CI).
"""

import os
import time

import pytest

pytestmark = pytest.mark.ros


def test_joint_state_round_trip_on_loopback():
    import rclpy
    from rclpy.node import Node
    from sensor_msgs.msg import JointState

    assert os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "LOCALHOST"
    rclpy.init()
    try:
        node = Node("cfontsm_install_check")
        got = []
        node.create_subscription(JointState, "install_check", got.append, 10)
        pub = node.create_publisher(JointState, "install_check", 10)
        deadline = time.monotonic() + 20.0
        while not got and time.monotonic() < deadline:
            pub.publish(JointState(name=["joint1"], position=[0.25]))
            rclpy.spin_once(node, timeout_sec=0.1)
        assert got and got[0].position[0] == 0.25
        node.destroy_node()
    finally:
        rclpy.shutdown()
