"""``recorder`` node: the package's topics into a crash-safe rosbag2 bag (MCAP), see
:mod:`cfontsm_ros.records.bag_writer`. Parameters: ``path`` (the bag directory, must not exist),
``topics`` (names from :data:`TYPES`, recorded as ``/<name>`` after the node's remap rules),
``split_s``, ``parent_pid``. Subscriptions are raw (no deserialising)
and reliable with deep queues, so a message that reaches this process is kept. SIGINT closes
the last file; after a SIGKILL the bag holds all but the last ``split_s``.
"""

from __future__ import annotations

import ctypes
import os
import signal
import time

from diagnostic_msgs.msg import DiagnosticArray
from rclpy.node import Node
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from ..records.bag_writer import BagWriter
from .common import declare_loop_parameters, descriptor, run

TYPES = {  # by name without the leading slash
    "joint_states": JointState, "motor_states": JointState, "motor_torque_cmd": JointState,
    "controller/reference": JointState,
    "controller/state": Float64MultiArray, "drive_emulator/plant_state": JointState,
    "diagnostics": DiagnosticArray,
}
DEFAULT_TOPICS = ["joint_states", "motor_torque_cmd", "controller/reference", "controller/state", "diagnostics"]
QOS = QoSProfile(depth=2000, reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST)


def type_name(cls) -> str:
    module = cls.__module__.split(".")[0]
    return f"{module}/msg/{cls.__name__}"


class RecorderNode(Node):
    def __init__(self):
        super().__init__("recorder")
        declare_loop_parameters(self)
        path = self.declare_parameter("path", "", descriptor("bag directory (must not exist)", read_only=True)).value
        topics = list(self.declare_parameter("topics", DEFAULT_TOPICS, descriptor(
            "topics to record", read_only=True, constraints=f"from {sorted(TYPES)}")).value)
        split_s = self.declare_parameter("split_s", 1.0, descriptor("seconds per file", 0.1, 60.0, read_only=True)).value
        parent = self.declare_parameter("parent_pid", 0, descriptor(
            "stop (as on SIGINT) when this process ends, even killed; 0: no parent", read_only=True)).value
        if parent:
            # PR_SET_PDEATHSIG, here rather than in a preexec_fn: Python between fork and exec
            # in a process with DDS threads can deadlock. The parent may have died before it.
            ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGINT)
            if os.getppid() != parent:
                raise ValueError(f"parameter 'parent_pid' = {parent}: that process has already ended")
        if not path:
            raise ValueError("parameter 'path': the bag directory to write")
        unknown = [t for t in topics if t.lstrip("/") not in TYPES]
        if unknown:
            raise ValueError(f"parameter 'topics': unknown {unknown}; known: {sorted(TYPES)}")
        # each under the name its subscription gets (remapped), as ros2 bag names them
        names = {t.lstrip("/"): self.resolve_topic_name("/" + t.lstrip("/")) for t in topics}
        self.bag = BagWriter(path, {n: type_name(TYPES[t]) for t, n in names.items()}, split_s)
        for t, n in names.items():
            self.create_subscription(TYPES[t], "/" + t, self._writer(n), QOS, raw=True)
        self.get_logger().info(f"recording {list(names.values())} into {path}")

    def _writer(self, name: str):
        def write(raw: bytes) -> None:
            self.bag.write(name, time.time_ns(), raw)
        return write

    def safe_stop(self) -> None:
        self.bag.close()


def main(args=None) -> int:
    return run(RecorderNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
