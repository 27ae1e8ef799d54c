"""``bridge`` node: motor drivers over CAN (python-can), MIT mode or CiA 402 CST.

Each cycle of a steady timer at ``rate_hz`` it takes the feedback that arrived, publishes
``joint_states`` (joint side: rad, rad/s, N m; stamped with the bus time of the newest
feedback), takes the newest ``motor_torque_cmd`` if it is fresh, finite and names only known
joints, limits it and sends it; only ``commanders`` may command (:mod:`.access`), and more
than a few commands while a foreign publisher is there are a fault. Services ``~/enable``
(SetBool), ``~/reset_fault`` and, for MIT motors, ``~/set_zero`` (Trigger), answered for
``operators`` only. Safety logic: :mod:`cfontsm_ros.hardware.bridge`.
With ``feedback: motor`` (the drives' encoders see the motors, as MIT actuators' do) the link
angle on ``joint_states`` is estimated from the motor angle and torque
(:mod:`cfontsm_ros.control.link_estimate`, ``link_estimate.*``), and what was measured goes out
on ``motor_states`` (the motor angle over the ratio, rad, rad/s, N m). With ``feedback: both``
(CiA 402 drives reading a link encoder on their second input, ``cia402.link_counts_per_rev``)
``joint_states`` carries the link encoder's angle and ``motor_states`` the motor's.
"""

from __future__ import annotations

import math
import time
import traceback

from diagnostic_msgs.msg import DiagnosticArray
from rcl_interfaces.msg import SetParametersResult
from rclpy.duration import Duration
from rclpy.node import Node
from rclpy.time import Time
from sensor_msgs.msg import JointState
from std_srvs.srv import SetBool, Trigger

from ..control.link_estimate import LinkEstimator
from ..hardware.bridge import Bridge
from ..hardware.drives import drives_class
from ..runtime.checks import Mode
from ..runtime.stats import LoopStats
from .access import Guard, check_publishers, declare_commanders, declare_operators, diagnostics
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
from .hardware import declare_hardware
from .recording import start_recording

# command stamps are compared with the node's clock: under use_sim_time a paused /clock would
# keep the last command fresh for ever
SIM_TIME = ("parameter 'use_sim_time' = true: the bridge ages commands by the system clock and "
            "drives real motors; run it with use_sim_time false")


def _stamp(msg) -> float:
    return msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec


class BridgeNode(Node):
    def __init__(self, **kwargs):
        super().__init__("bridge", **kwargs)
        declare_loop_parameters(self)
        hw = self.hw = declare_hardware(self)
        n = len(hw.joints)
        if self.get_parameter("use_sim_time").value:
            raise ValueError(SIM_TIME)

        def p(name, value, doc, low=None, high=None, read_only=True):
            return self.declare_parameter(name, value, descriptor(doc, low, high, read_only=read_only)).value

        self.rate_hz = p("rate_hz", 1000.0, "cycle rate, Hz", 10.0, 5000.0)
        limits = dict(torque_limit=p("torque_limit", [1.0] * n, "joint torque limit, N m"),
                      velocity_limit=p("velocity_limit", [6.0] * n, "joint velocity that cuts torque, rad/s"),
                      position_lower=p("position_lower", [-math.pi] * n, "joint soft limit, rad"),
                      position_upper=p("position_upper", [math.pi] * n, "joint soft limit, rad"))
        timeouts = dict(
            command_timeout=p("command_timeout", 0.02, "oldest usable command, s", 0.001, 1.0, read_only=False),
            feedback_timeout=p("feedback_timeout", 0.02, "longest silence of a drive, s", 0.001, 1.0),
            enable_timeout=p("enable_timeout", 1.0, "time the drives get to enable, s", 0.01, 10.0),
            # On one host a stamp is never in the future. Across hosts it is the clocks' offset:
            # NTP / chrony on a LAN keeps it well under 1 ms, PTP to microseconds; 5 ms leaves
            # margin and stays a quarter of the default command_timeout (an offset is an error
            # of the stamp's age as large, so a larger one wants a better clock sync).
            clock_skew=p("clock_skew", 0.005, "how far a command's stamp may be ahead of this host's clock, s",
                         0.0, 0.1))
        self.feedback = p("feedback", "link", "what the drives' encoders see: link (a joint encoder, dual loop), "
                          "motor (the link angle is then estimated, link_estimate.*) or both (CiA 402: a link "
                          "encoder read as 0x60E4:01 beside the motor's; motor_states carries the motor's)")
        if self.feedback not in ("link", "motor", "both"):
            raise ValueError(f"parameter 'feedback' = {self.feedback!r}: link, motor or both")
        self.estimate = dict(
            J=p("link_estimate.J", [0.02, 0.015], "motor and reducer inertia at the joint, kg m^2 (cfontsm identify)"),
            Dm=p("link_estimate.Dm", [0.2, 0.15], "motor damping at the joint, N m s/rad"),
            Ks=p("link_estimate.Ks", [800.0, 500.0], "cable stiffness, N m/rad"),
            Ds=p("link_estimate.Ds", [2.0, 1.2], "cable damping, N m s/rad"),
            cutoff_hz=p("link_estimate.cutoff_hz", 50.0, "low-pass of the deflection estimate, Hz", 1.0, 200.0))
        self._link_estimator = self._estimator(n)
        if 0 < hw.drive_timeout_ms < 5e3 / self.rate_hz:
            raise ValueError(f"parameter 'drive_timeout_ms' = {hw.drive_timeout_ms}: 0 or at least 5 cycles "
                             f"({5e3 / self.rate_hz:g} ms at {self.rate_hz:g} Hz)")
        self.commanders = declare_commanders(self, "motor_torque_cmd")
        self.guard = Guard(self, declare_operators(self))
        self.add_on_set_parameters_callback(self._on_set)
        self.add_post_set_parameters_callback(self._after_set)

        self.bridge = None
        self.bus = hw.open_bus()
        try:
            self._start(hw, limits, timeouts)
        except Exception:
            try:         # whatever failed, the drives configured so far are left safe
                self.safe_stop()
            except Exception as exc:  # noqa: BLE001 -- the start-up error is the one to raise
                self.get_logger().error(f"safe stop after the failed start-up: {exc!r}")
            raise

    def _start(self, hw, limits, timeouts) -> None:
        """Drives and bridge (configuring the drives, blocking), then the node's interfaces."""
        motor_limit = abs(hw.transmission.torque_to_motor(limits["torque_limit"])).tolist()  # N m, motor side
        self.drives = drives = drives_class(hw.protocol).from_config(self.bus, hw, motor_limit, self.rate_hz,
                                                                     self.feedback)
        self.bridge = Bridge(drives, hw.joints, hw.transmission, drive_timeout=hw.drive_timeout_ms * 1e-3,
                             **timeouts, **limits, estimator=self._link_estimator)
        self.bridge.start()
        self._cmd: JointState | None = None
        self._cmd_at = -math.inf                # time.monotonic() when it arrived
        self.internal_errors = 0                # cycles that raised
        self._unexpected_logged = (0, -math.inf)   # unexpected frames counted at the last log line, when
        self._stats = LoopStats(1.0 / self.rate_hz)
        self._logged_mode = Mode.DISABLED
        self._last_bits, self._last_diag = 0, time.monotonic()

        self._sub_cmd = self.create_subscription(JointState, "motor_torque_cmd", self._on_cmd, STREAM_SUB)
        self._pub = self.create_publisher(JointState, "joint_states", STREAM_PUB)
        self._pub_motor = (self.create_publisher(JointState, "motor_states", STREAM_PUB) if self.feedback != "link"
                           else None)
        self._pub_diag = self.create_publisher(DiagnosticArray, "/diagnostics", 10)
        self._check_commanders()
        self.guard.service(SetBool, "~/enable", self._on_enable)
        self.guard.service(Trigger, "~/reset_fault", self._on_reset_fault)
        if drives.can_set_zero:
            self.guard.service(Trigger, "~/set_zero", self._on_set_zero)
        self._msg = JointState(name=hw.joints)
        self._motor_msg = JointState(name=hw.joints)
        self.create_timer(1.0 / self.rate_hz, self._cycle, clock=STEADY)
        self.create_timer(0.1, self._check_commanders, clock=STEADY)
        self.create_timer(1.0, self._diagnostics, clock=STEADY)
        start_recording(self, ["joint_states", *(["motor_states"] if self._pub_motor else []), "motor_torque_cmd",
                               "diagnostics"])
        self.get_logger().info(f"{hw.protocol} drives {hw.node_ids} for {hw.joints} on "
                               f"{hw.interface}:{hw.channel} at {self.rate_hz:g} Hz; disabled until ~/enable")
        if not hw.drive_timeout_ms:
            self.get_logger().warning("drive_timeout_ms is 0: if this process stalls, the drives keep the last torque")

    def _estimator(self, n: int) -> LinkEstimator | None:
        """With ``feedback: motor``, the link-angle estimator from ``link_estimate.*``."""
        if self.feedback != "motor":
            return None
        e = self.estimate
        for k in ("J", "Dm", "Ks", "Ds"):
            if len(e[k]) != n:
                raise ValueError(f"parameter 'link_estimate.{k}' = {list(e[k])}: needs one value per joint ({n})")
        try:
            return LinkEstimator(e["J"], e["Dm"], e["Ks"], e["Ds"], e["cutoff_hz"])
        except ValueError as exc:
            raise ValueError(f"parameters 'link_estimate.*': {exc}") from None

    def _on_set(self, params) -> SetParametersResult:
        """Validate the whole set; :meth:`_after_set` applies it only once it is accepted."""
        for prm in params:
            if prm.name == "use_sim_time" and prm.value:
                return SetParametersResult(successful=False, reason=SIM_TIME)
            if prm.name == "command_timeout" and not 0 < prm.value <= 1.0:
                return SetParametersResult(successful=False, reason=f"command_timeout = {prm.value}: in (0, 1] s")
        return SetParametersResult(successful=True)

    def _after_set(self, params) -> None:
        self.bridge.command_timeout = self.get_parameter("command_timeout").value

    # -- inputs and services -----------------------------------------------------------------
    def _on_cmd(self, msg: JointState) -> None:
        c = self.commanders
        if c.admit(self._sub_cmd.get_publisher_count()):
            self._cmd, self._cmd_at = msg, time.monotonic()
        elif c.fault:
            self.bridge.fault(c.fault)

    def _check_commanders(self) -> None:
        topic = self._sub_cmd.topic_name  # as remapped: graph queries take a name as it is
        who = check_publishers(self, self._sub_cmd, self.commanders)
        # a publisher not named yet (its commands are dropped meanwhile) is named in the cause first
        if len(who) > 1 and None not in who and self.bridge.mode is not Mode.FAULT:
            self.bridge.fault(f"{len(who)} publishers on {topic} (two commanders): {sorted(set(who))}")

    def _on_enable(self, request, response):
        response.success, response.message = self.bridge.enable(request.data, time.monotonic())
        self.get_logger().info(f"enable({request.data}): {response.message}")
        return response

    def _on_reset_fault(self, request, response):
        response.success, response.message = self.bridge.reset_fault()
        self.commanders.forgive()
        self._logged_mode = self.bridge.mode
        self.get_logger().info(f"reset_fault: {response.message}")
        return response

    def _on_set_zero(self, request, response):
        response.success, response.message = self.bridge.set_zero()
        self.get_logger().info(f"set_zero: {response.message}")
        return response

    # -- the cycle ---------------------------------------------------------------------------
    def _cycle(self) -> None:
        start = time.perf_counter()
        now = time.monotonic()
        b = self.bridge
        ros_now = self.get_clock().now()
        try:
            s = b.cycle(now, self._command(now, ros_now))
        except Exception as exc:  # noqa: BLE001 -- whatever it was, the drives must get zero
            self._internal_error(exc)
            return
        ready = time.perf_counter()
        if b.mode is not self._logged_mode:
            if b.mode is Mode.FAULT:
                self.get_logger().error(f"FAULT, zero torque until ~/reset_fault and ~/enable: {b.cause}")
            self._logged_mode = b.mode
        if math.isfinite(s.stamp):
            m = self._msg
            # the bus time of the sample when it is plausible (the same clock), else when the
            # newest feedback arrived (a device clock): never now, or a silent drive's last
            # sample would go out as fresh
            m.header.stamp = (Time(nanoseconds=int(s.stamp * 1e9)) if abs(time.time() - s.stamp) < 0.5 else
                              ros_now - Duration(seconds=now - float(self.drives.received_at.max()))).to_msg()
            m.position, m.velocity, m.effort = s.q.tolist(), s.dq.tolist(), s.tau.tolist()
            self._pub.publish(m)
            if self._pub_motor is not None:
                mm = self._motor_msg
                mm.header.stamp = m.header.stamp
                mm.position, mm.velocity, mm.effort = s.th.tolist(), s.dth.tolist(), m.effort
                self._pub_motor.publish(mm)
        self._stats.tick(start, ready, time.perf_counter())

    def _command(self, now: float, ros_now):
        """The newest command's joint torques if it is usable and the bridge runs, else None
        (zero torque). ``now``: time.monotonic(); ``ros_now``: the node's clock (the system
        clock). Checked in every mode, so the diagnostics' ``command`` says whether usable
        commands arrive before an enable too, and after a run whether they still do."""
        b = self.bridge
        if not self.commanders.trusted(self._sub_cmd.get_publisher_count()):
            b.command_issue, tau = self.commanders.issue, None
            if self.commanders.check_due(now):
                self._check_commanders()
        elif self._cmd is None:
            b.command_issue = "no command yet"
            return None
        else:
            c = self._cmd
            tau = b.check_command(c.name, c.effort, _stamp(c), ros_now.nanoseconds * 1e-9, now - self._cmd_at)
        if b.mode is not Mode.RUNNING:
            return None
        if tau is None:
            self.get_logger().warning(f"zero torque: {b.command_issue}", throttle_duration_sec=1.0)
        return tau

    def _internal_error(self, exc: Exception) -> None:
        """A cycle raised (a bug, or input nothing checked): latch a fault naming it, log it
        with its traceback the first time, and send zero torque / disable all the same."""
        b = self.bridge
        self.internal_errors += 1
        b.fault(f"internal error: {exc!r}")
        if self.internal_errors == 1:
            self.get_logger().error(f"internal error in the cycle, zero torque from now on:\n{traceback.format_exc()}")
        try:
            b.send_zero()
        except Exception as again:  # noqa: BLE001
            self.get_logger().error(f"cannot send zero torque either: {again!r}", throttle_duration_sec=1.0)

    def _diagnostics(self) -> None:
        b, d = self.bridge, self.drives
        now = time.monotonic()
        count, since = self._unexpected_logged
        if d.unexpected_frames > count and now - since >= 10.0:  # at most one line per 10 s
            self.get_logger().warning(f"{d.unexpected_frames - count} more unexpected CAN frame(s) ignored, "
                                      f"the newest: {d.last_unexpected}")
            self._unexpected_logged = (d.unexpected_frames, now)
        load = (d.bits - self._last_bits) / (now - self._last_diag) / self.hw.bitrate
        self._last_bits, self._last_diag = d.bits, now
        level = {Mode.RUNNING: "ok", Mode.DISABLED: "ok", Mode.FAULT: "error"}[b.mode]
        # running, but the arm gets zero torque: no usable command, or a drive not enabled yet
        bus_level = "warn" if b.mode is Mode.RUNNING and b.command_issue else level
        s = self._stats.summary()
        values = dict(mode=b.mode.value, cause=b.cause, command=b.command_issue or "fresh",
                      bus_load=f"{load:.3f}", bus_error=d.bus_error or "none",
                      unexpected_frames=d.unexpected_frames, last_unexpected_frame=d.last_unexpected or "none",
                      internal_errors=self.internal_errors, zero_torque_cycles=b.zero_cycles,
                      saturated_cycles=b.saturated_cycles, feedback=self.feedback,
                      **diagnostics(self.commanders, self.guard), **loop_values(s))
        if b.estimator is not None:
            values["link_estimate"] = (f"Ks {list(self.estimate['Ks'])} N m/rad, J {list(self.estimate['J'])} kg m^2, "
                                       f"cutoff {self.estimate['cutoff_hz']:g} Hz")
        if b.sample.th is not None:  # the cable's deflection: estimated (motor) or measured (both)
            values["deflection_mrad"] = str([round(1e3 * x, 3) for x in (b.sample.th - b.sample.q)])
        why = b.cause or (f"zero torque, {b.command_issue}" if bus_level != level else "")
        statuses = [status(self, "bus", bus_level, b.mode.value + (f": {why}" if why else ""), values)]
        for i, nid in enumerate(d.ids):
            age = now - d.received_at[i]
            fault = d.faults[i]
            extra = d.diagnostics(i)
            statuses.append(status(self, f"drive {nid} ({self.hw.joints[i]})", "error" if fault else level,
                                   fault or d.state(i), dict(state=d.state(i), fault=fault or "none",
                                   frames_in=int(d.frames_in[i]), cycles_missed=int(b.missed[i]),
                                   feedback_age_ms=f"{age * 1e3:.1f}", **extra)))
        publish_diagnostics(self, self._pub_diag, statuses)

    def safe_stop(self) -> None:
        """Zero torque, leave motor mode or disable operation, then close the bus."""
        try:
            if self.bridge is not None and (why := self.bridge.stop()):
                self.get_logger().error(f"stop: {why}")
        finally:
            time.sleep(0.01)
            self.bus.shutdown()


def main(args=None) -> int:
    return run(BridgeNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
