"""A ROS node that watches a running stack from outside: it records the 1 kHz topics raw,
keeps the newest diagnostics, and calls the nodes' services (for the demo, benchmarks, tests)."""

from __future__ import annotations

import contextlib
import signal
import sys
import time

from ..runtime.commanders import CALL_AGAIN

_STOP: list = []  # signals seen under stop_on_signals()


@contextlib.contextmanager
def stop_on_signals():
    """SIGINT and SIGTERM only note the signal; :meth:`Observer.spin_for` then raises
    KeyboardInterrupt in plain Python (a raise from the handler itself could land inside rclpy
    and come out as another error). A second signal changes nothing, so clean-up goes on."""
    old = {s: signal.signal(s, lambda signum, frame: _STOP.append(signum)) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for s, handler in old.items():
            signal.signal(s, handler)
        _STOP.clear()


class Observer:
    """A node that records the stack's topics (stamps in s) and talks to its nodes."""

    def __init__(self, record: bool = True):
        import rclpy
        from diagnostic_msgs.msg import DiagnosticArray
        from rclpy.node import Node
        from rclpy.signals import SignalHandlerOptions
        from sensor_msgs.msg import JointState
        from std_srvs.srv import SetBool

        from ..nodes.common import STREAM_SUB

        rclpy.init(signal_handler_options=SignalHandlerOptions.NO)  # signals: see stop_on_signals
        self.rclpy = rclpy
        self.node = Node("cfontsm_demo")
        self.data = {"joint_states": [], "motor_torque_cmd": [], "reference": []}
        self.diagnostics = {}

        self.raw = {k: [] for k in self.data}
        self.applied = None

        def keep(topic):
            def cb(raw: bytes):  # serialized: deserialising 3 kHz of messages costs a core
                self.raw[topic].append((time.monotonic(), raw))
            return cb

        if record:  # the 1 kHz topics; without them only diagnostics are read
            for topic in ("joint_states", "motor_torque_cmd", "controller/reference"):
                self.node.create_subscription(JointState, topic, keep(topic.split("/")[-1]), STREAM_SUB,
                                              raw=True)
        self.JointState = JointState
        self.node.create_subscription(DiagnosticArray, "/diagnostics", self._on_diag, 10)
        self._clients = {}
        self.SetBool = SetBool

    def decode(self) -> dict:
        """Turn what arrived since the last call into ``data[topic]``: (stamp s, receipt s, values)."""
        from rclpy.serialization import deserialize_message

        field = {"joint_states": "position", "motor_torque_cmd": "effort", "reference": "position"}
        for topic, raws in self.raw.items():
            for t_rx, raw in raws:
                m = deserialize_message(raw, self.JointState)
                st = m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec
                self.data[topic].append((st, t_rx, list(getattr(m, field[topic]))))
                if topic == "joint_states":
                    self.applied = list(m.effort)  # the newest torque the plant applied
            raws.clear()
        return self.data

    def _on_diag(self, msg):
        for s in msg.status:
            level = int.from_bytes(s.level, "little") if isinstance(s.level, bytes) else int(s.level)
            self.diagnostics[s.name] = {"level": level,
                                        "message": s.message, **{kv.key: kv.value for kv in s.values}}

    def spin_for(self, seconds: float, until=None) -> bool:
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            if _STOP:
                raise KeyboardInterrupt
            self.rclpy.spin_once(self.node, timeout_sec=0.05)
            if until is not None and until():
                return True
        return until is None

    def call(self, service: str, srv_type, request, timeout: float = 30.0) -> tuple[bool, str]:
        """Call a service whose response has success and message (SetBool, Trigger). A refusal
        that asks to call again (the server's graph does not name a client's node yet) is
        retried every 0.2 s within ``timeout``."""
        client = self._clients.get(service)
        if client is None:
            client = self._clients[service] = self.node.create_client(srv_type, service)
        end = time.monotonic() + timeout
        if not client.wait_for_service(timeout_sec=timeout):
            return False, f"{service} not available"
        last = "no answer"
        while True:
            fut = client.call_async(request)
            self.spin_for(max(end - time.monotonic(), 0.1), until=fut.done)
            res = fut.result()
            if res is None:
                client.remove_pending_request(fut)
                return False, last
            if res.success or not res.message.endswith(CALL_AGAIN) or time.monotonic() > end:
                return res.success, res.message
            last = res.message
            self.spin_for(0.2)

    def enable(self, on: bool = True, timeout: float = 30.0, node: str = "controller") -> tuple[bool, str]:
        return self.call(f"{node}/enable", self.SetBool, self.SetBool.Request(data=on), timeout)

    def close(self):
        self.node.destroy_node()
        self.rclpy.try_shutdown()


STALLS = ("no feedback", "no heartbeat")  # the bridge's fault causes of a stalled peer
PLANT_STATUS = {"sim": "sim_plant: plant", "can": "bridge: bus"}  # what takes the commands, per stack


def wait_heard(rec: Observer, status: str, timeout: float = 30.0, check=lambda: None) -> None:
    """Wait until the diagnostics ``status`` of what takes the commands (``sim_plant: plant``,
    ``bridge: bus``) says they arrive fresh. Enabled before then, the controller runs its law
    against an arm that does not get its torque: the reference blends in, the arm stays, and
    the following error faults it (the commands were heard 0.7-2.9 s after the joint states)."""
    rec.diagnostics.pop(status, None)  # an earlier process's word does not count
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        check()
        if rec.spin_for(1.0, until=lambda: rec.diagnostics.get(status, {}).get("command") == "fresh"):
            return
    raise RuntimeError(f"{status}: the controller's commands not heard within {timeout:g} s "
                       f"({rec.diagnostics.get(status, {}).get('command', 'no diagnostics')})")


def enable_nodes(rec: Observer, nodes, tries: int = 20, check=lambda: None, heard_by: str | None = None,
                 started: bool = False) -> None:
    """Call ``<node>/enable`` for each node in order, retrying: a node may not have matched
    its inputs yet. ``check`` runs before each try (raise to give up). With ``heard_by``, the
    controller is enabled only once that status says its commands arrive (:func:`wait_heard`).
    With ``started`` (the caller started the bridge and drives itself, just now), a stall fault
    the bridge latched before its first enable (no feedback or no heartbeat for its timeout, as
    when the processes start on a busy machine) is reset, at most twice, and printed: it came
    before any torque. Any other fault is left to the user, and so is every fault of a bridge
    someone else started, which may be the arm's."""
    for node in nodes:
        if node == "controller" and heard_by:
            wait_heard(rec, heard_by, check=check)
        resets = 2 if started and node == "bridge" else 0
        for _ in range(tries):
            check()
            ok, why = rec.enable(True, node=node, timeout=5.0)
            if ok:
                break
            if resets and why.startswith("in fault") and any(k in why for k in STALLS):
                resets -= 1
                print(f"{node} faulted before its first enable, resetting: {why}", file=sys.stderr)
                from std_srvs.srv import Trigger
                rec.call(f"{node}/reset_fault", Trigger, Trigger.Request(), timeout=5.0)
                continue
            rec.spin_for(0.5)
        else:
            raise RuntimeError(f"{node} did not enable: {why}")
