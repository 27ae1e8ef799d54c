"""``controller`` node: the TDE-CFONTSM loop (or a baseline) on a steady wall timer.

Subscribes ``joint_states`` (sensor_msgs/JointState), publishes ``motor_torque_cmd``
(sensor_msgs/JointState: ``name`` and ``effort`` in N m, joint side), ``~/reference``
(JointState: position q_d, velocity dq_d, effort ddq_d), ``~/state`` (Float64MultiArray, rows
e (rad), s (rad/s), N_hat (N m), labelled in its layout) and ``/diagnostics``. Services:
``~/enable`` (std_srvs/SetBool), answered for ``operators`` only (:mod:`.access`). The reference
is a built-in sinusoid (``reference.*``) or a scenario file's ``reference:`` (``reference.file``);
topic ``~/joint_trajectory`` (trajectory_msgs/JointTrajectory) replaces it while running.
Parameters: docs/nodes.md.
"""

from __future__ import annotations

import time

import numpy as np
from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray
from rcl_interfaces.msg import SetParametersResult
from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray, MultiArrayDimension
from std_srvs.srv import SetBool
from trajectory_msgs.msg import JointTrajectory

from ..config import controller_gains
from ..control import CONTROLLERS
from ..offline.scenario import Scenario
from ..runtime.checks import Mode
from ..runtime.controller_loop import SIGNALS, TDE_TORQUE, ControllerLoop, JointSample
from ..runtime.stats import LoopStats
from .access import Guard, declare_operators, diagnostics
from .common import (
    STEADY,
    STREAM_PUB,
    STREAM_SUB,
    declare_loop_parameters,
    descriptor,
    loop_values,
    publish_diagnostics,
    run,
    status,
)
from .recording import start_recording


class ControllerNode(Node):
    def __init__(self):
        super().__init__("controller")
        self._names = []

        def p(name, value, desc):
            self._names.append(name)
            return self.declare_parameter(name, value, desc)

        p("controller_type", "cfontsm", descriptor(
            "which law runs", constraints=f"one of {list(CONTROLLERS)}; change while disabled"))
        self.joints = list(p("joints", ["joint1", "joint2"],
                             descriptor("joint names, matched by name", read_only=True)).value)
        self.n = len(self.joints)
        self.rate_hz = p("rate_hz", 1000.0, descriptor("control rate, Hz", 10.0, 5000.0, read_only=True)).value
        p("state_timeout", 0.02, descriptor("oldest usable joint state, s", 0.001, 1.0))
        p("tracking_error_limit", 0.25, descriptor(
            "largest |q_d - q| on any joint while running (following error), rad; 0 = none", 0.0, 10.0))
        p("velocity_limit", 10.0, descriptor(
            "largest |dq| on any joint while running (measured, else from the positions), rad/s; 0 = none",
            0.0, 1000.0))
        p("tde_torque", "command", descriptor(
            "torque the TDE takes as applied: command (this node's own clamped output, as the shipped "
            "gains were tuned) or effort (the joint state's, when it has one)", constraints=f"one of {list(TDE_TORQUE)}"))
        declare_loop_parameters(self)
        self.guard = Guard(self, declare_operators(self))
        p("autostart", False, descriptor("enable at start-up (else call ~/enable)", read_only=True))
        p("reference.amplitude", [0.5, 0.4][: self.n], descriptor("built-in reference amplitude, rad"))
        p("reference.frequency_hz", [0.25, 0.4][: self.n], descriptor("built-in reference frequency, Hz"))
        p("reference.phase", [0.0] * self.n, descriptor("built-in reference phase, rad"))
        p("reference.offset", [-1.0, 0.3][: self.n], descriptor("built-in reference centre, rad"))
        p("reference.ramp_s", 2.0, descriptor("blend from the measured pose onto the reference, s", 0.0, 60.0))
        path = p("reference.file", "", descriptor(
            "scenario file whose reference: replaces the built-in sinusoid (e.g. an identification "
            "experiment's excitation); empty: the sinusoid", read_only=True)).value
        p("trajectory.max_velocity", 3.0, descriptor(
            "largest |dq_d| a ~/joint_trajectory may ask of any joint, else it is rejected, rad/s", 0.01, 100.0))
        p("trajectory.max_acceleration", 30.0, descriptor(
            "largest |ddq_d| a ~/joint_trajectory may ask of any joint, else it is rejected, rad/s^2", 0.1, 1e4))
        p("trajectory.max_points", 200, descriptor(
            "most points a ~/joint_trajectory may have, else it is rejected (it is checked between two "
            "ticks: about 10 µs per point)", constraints=">= 1"))
        for kind, cls in CONTROLLERS.items():
            defaults = controller_gains(kind, rate_hz=self.rate_hz)
            for spec in cls.GAINS:
                value = [float(x) for x in np.broadcast_to(np.asarray(defaults[spec.name], float), (self.n,))]
                p(f"{kind}.{spec.name}", value,
                  descriptor(f"{spec.doc} [{spec.unit}] per joint".replace(" []", ""),
                             constraints=spec.allowed()))
        reference = None
        if path:
            try:
                reference = Scenario.load(path).make_reference()
            except ValueError as exc:
                raise ValueError(f"parameter 'reference.file': {exc}") from None
        # a bad parameter file or reference stops here
        self.loop = ControllerLoop(self.joints, self.rate_hz, self._values(), self._log, reference)
        self._sim_time = self.get_parameter("use_sim_time").value  # rclpy's TimeSource follows it too
        self.add_on_set_parameters_callback(self._on_set)
        self.add_post_set_parameters_callback(self._after_set)
        self._stats = LoopStats(1.0 / self.rate_hz)

        self.create_subscription(JointState, "joint_states", self._on_state, STREAM_SUB)
        self.create_subscription(JointTrajectory, "~/joint_trajectory", self._on_trajectory, 10)
        self._pub_cmd = self.create_publisher(JointState, "motor_torque_cmd", STREAM_PUB)
        self._pub_ref = self.create_publisher(JointState, "~/reference", STREAM_PUB)
        self._pub_state = self.create_publisher(Float64MultiArray, "~/state", STREAM_PUB)
        self._pub_diag = self.create_publisher(DiagnosticArray, "/diagnostics", 10)
        self.guard.service(SetBool, "~/enable", self._on_enable)
        self._cmd = JointState(name=self.joints)
        self._ref = JointState(name=self.joints)
        self._stamp = self._cmd.header.stamp = self._ref.header.stamp = Time()  # set per tick
        self._state = Float64MultiArray()
        self._state.layout.dim = [
            MultiArrayDimension(label="signal:" + ",".join(SIGNALS), size=len(SIGNALS), stride=len(SIGNALS) * self.n),
            MultiArrayDimension(label="joint:" + ",".join(self.joints), size=self.n, stride=self.n)]
        self.create_timer(1.0 / self.rate_hz, self._tick, clock=STEADY)
        self.create_timer(1.0, self._diagnostics, clock=STEADY)
        start_recording(self, ["joint_states", "motor_torque_cmd", "controller/reference", "controller/state",
                               "diagnostics"])
        self._autostart = self.get_parameter("autostart").value
        self.get_logger().info(f"{self.loop.kind} on {self.joints} at {self.rate_hz:g} Hz; "
                               f"{'autostart' if self._autostart else 'disabled until ~/enable'}")

    def _log(self, level: str, text: str) -> None:
        log = self.get_logger()  # one call site per severity: rclpy holds a site to its first
        if level == "error":
            log.error(text)
        elif level == "warning":
            log.warning(text)
        else:
            log.info(text)

    # Parameters -------------------------------------------------------------------------
    def _values(self, changes=()) -> dict:
        values = {name: self.get_parameter(name).value for name in self._names}
        values.update((prm.name, prm.value) for prm in changes)
        return values

    def _on_set(self, params) -> SetParametersResult:
        try:
            self.loop.check_change({prm.name for prm in params}, self._values(params))
        except ValueError as exc:
            return SetParametersResult(successful=False, reason=str(exc))
        return SetParametersResult(successful=True)

    def _after_set(self, params) -> None:
        """Apply an accepted set at once (callbacks never run inside a tick)."""
        self.loop.apply(self._values(), {prm.name for prm in params})
        self._sim_time = self.get_parameter("use_sim_time").value

    # Inputs -----------------------------------------------------------------------------
    def _on_state(self, msg: JointState) -> None:
        st = msg.header.stamp
        self.loop.on_state(JointSample(msg.name, msg.position, msg.velocity, msg.effort, st.sec, st.nanosec,
                                       time.perf_counter()))
        if self._autostart and self.loop.mode == Mode.DISABLED:
            self._autostart = not self._enable()[0]

    def _enable(self) -> tuple[bool, str]:
        # torque to nobody: the following error would fault
        if self.loop.mode != Mode.RUNNING and not self._pub_cmd.get_subscription_count():
            return False, "not enabled: nothing subscribes to motor_torque_cmd yet"
        return self.loop.enable(self._now_ns() * 1e-9, time.perf_counter())

    def _on_enable(self, request, response):
        self._autostart = False  # the operator's word, either way, ends a pending autostart
        if request.data:
            response.success, response.message = self._enable()
        else:
            self.loop.disable()
            response.success, response.message = True, "disabled"
        return response

    def _on_trajectory(self, msg: JointTrajectory) -> None:
        try:
            self.loop.set_trajectory(msg.joint_names,
                                     [p.time_from_start.sec + 1e-9 * p.time_from_start.nanosec for p in msg.points],
                                     [p.positions for p in msg.points], time.perf_counter())
        except ValueError as exc:
            self.get_logger().error(f"joint_trajectory rejected: {exc}")

    # The loop ---------------------------------------------------------------------------
    def _now_ns(self) -> int:
        """ROS time (ns): the system clock's (2 µs sooner than rclpy's Clock.now) unless
        ``use_sim_time`` made it ROS time."""
        return self.get_clock().now().nanoseconds if self._sim_time else time.time_ns()

    def _tick(self) -> None:
        start = time.perf_counter()
        now_ns = self._now_ns()
        out = self.loop.tick(now_ns * 1e-9, start)
        ready = time.perf_counter()
        self._stamp.sec, self._stamp.nanosec = divmod(now_ns, 1_000_000_000)
        self._cmd.effort = out.tau
        self._pub_cmd.publish(self._cmd)
        if out.running:  # the command has left: the period's other outputs, the next one's sums
            self._ref.position, self._ref.velocity, self._ref.effort = out.q_d, out.dq_d, out.ddq_d
            self._state.data = out.signals
            self._pub_ref.publish(self._ref)
            self._pub_state.publish(self._state)
            self.loop.after_output()
        self._stats.tick(start, ready, time.perf_counter(), out.latency)

    def _diagnostics(self) -> None:
        s = self._stats.summary()
        level, message, values = self.loop.status(s["rate_hz"])
        values.update(loop_values(s), **diagnostics(None, self.guard),
                      steady_time_s=f"{time.perf_counter():.6f}")  # when ticks were counted
        publish_diagnostics(self, self._pub_diag, [status(self, "loop", level, message, values)])

    def safe_stop(self) -> None:
        """Last words: zero-torque commands, five in 50 ms (a subscriber may be best-effort)."""
        self.loop.mode = Mode.DISABLED
        self._cmd.effort = [0.0] * self.n
        for _ in range(5):
            self._stamp.sec, self._stamp.nanosec = divmod(self._now_ns(), 1_000_000_000)
            self._pub_cmd.publish(self._cmd)
            time.sleep(0.01)  # the last one leaves before the context goes


def main(args=None) -> int:
    return run(ControllerNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
