"""``controller`` node: the TDE-CFONTSM loop (or a baseline) on a steady wall timer.

Subscribes ``joint_states`` (sensor_msgs/JointState), publishes ``motor_torque_cmd``
(sensor_msgs/JointState: ``name`` and ``effort`` in N m, joint side), ``~/reference``
(JointState: position q_d, velocity dq_d, effort ddq_d), ``~/state`` (Float64MultiArray, rows
e (rad), s (rad/s), N_hat (N m), labelled in its layout) and ``/diagnostics``. Services:
``~/enable`` (std_srvs/SetBool). Topic ``~/joint_trajectory`` (trajectory_msgs/JointTrajectory)
replaces the built-in reference while running. Parameters: see the README.
"""

from __future__ import annotations

import math
import time

import numpy as np
from builtin_interfaces.msg import Time
from rcl_interfaces.msg import SetParametersResult
from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray, MultiArrayDimension
from std_srvs.srv import SetBool
from diagnostic_msgs.msg import DiagnosticArray
from trajectory_msgs.msg import JointTrajectory

from ..config import controller_gains
from ..control import CONTROLLERS, ControlError, ParameterError, make_controller
from ..control.gains import validate
from ..supervisor import JointMap, LoopStats, Mode, check_limit, check_state
from ..trajectory import BlendIn, Sinusoids, Spline
from .common import (STEADY, declare_loop_parameters, STREAM_PUB, STREAM_SUB, descriptor, loop_values,
                     publish_diagnostics, run, status)
from .recorder import start_recording

SIGNALS = ("e", "s", "N_hat")
TDE_TORQUE = ("effort", "command")
# An effort over this many times torque_limit is a fault: the drives cannot have applied it
EFFORT_MARGIN = 2.0


def _stamp(msg) -> float:
    return msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec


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
        p("tde_torque", "effort", descriptor(
            "torque the TDE takes as applied: effort (the joint state's, when it has one) or command "
            "(this node's own clamped output)", constraints=f"one of {list(TDE_TORQUE)}"))
        declare_loop_parameters(self)
        p("autostart", False, descriptor("enable at start-up (else call ~/enable)", read_only=True))
        p("reference.amplitude", [0.5, 0.4][: self.n], descriptor("built-in reference amplitude, rad"))
        p("reference.frequency_hz", [0.25, 0.4][: self.n], descriptor("built-in reference frequency, Hz"))
        p("reference.phase", [0.0] * self.n, descriptor("built-in reference phase, rad"))
        p("reference.offset", [-1.0, 0.3][: self.n], descriptor("built-in reference centre, rad"))
        p("reference.ramp_s", 2.0, descriptor("blend from the measured pose onto the reference, s", 0.0, 60.0))
        p("trajectory.max_velocity", 3.0, descriptor(
            "largest |dq_d| a ~/joint_trajectory may ask of any joint, else it is rejected, rad/s", 0.01, 100.0))
        p("trajectory.max_acceleration", 30.0, descriptor(
            "largest |ddq_d| a ~/joint_trajectory may ask of any joint, else it is rejected, rad/s^2", 0.1, 1e4))
        p("trajectory.max_points", 200, descriptor(
            "most points a ~/joint_trajectory may have, else it is rejected (it is checked between two "
            "ticks: about 10 µs per point here)", constraints=">= 1"))
        for kind, cls in CONTROLLERS.items():
            defaults = controller_gains(kind)
            for spec in cls.GAINS:
                value = [float(x) for x in np.broadcast_to(np.asarray(defaults[spec.name], float), (self.n,))]
                p(f"{kind}.{spec.name}", value,
                  descriptor(f"{spec.doc} [{spec.unit}] per joint".replace(" []", ""),
                             constraints=spec.allowed()))
        self._check_all(self._values())  # a bad parameter file stops the node here
        self._kind = self.get_parameter("controller_type").value
        self._ctrl = self._make(self._kind, self._values())
        self._apply_loop_settings(self._values())
        self.add_on_set_parameters_callback(self._on_set)
        self.add_post_set_parameters_callback(self._after_set)

        self._jmap = JointMap(self.joints)
        self._trajectory_joints = JointMap(self.joints, strict=True)  # a trajectory names no other joint
        self._latest: JointState | None = None
        self._last_stamp: float | None = None
        self._sec0 = 0  # s, the law's time base (see _measure)
        self._received = -math.inf  # perf_counter() when the newest joint state arrived
        self._mode, self._cause = Mode.DISABLED, ""
        self._reference = None
        self._t_enable = 0.0
        self._zero = [0.0] * self.n
        self._stats = LoopStats(1.0 / self.rate_hz)
        self._saturated_ticks = 0
        self._updates = 0  # law updates run, catch-up steps included
        self._age = math.inf

        self.create_subscription(JointState, "joint_states", self._on_state, STREAM_SUB)
        self.create_subscription(JointTrajectory, "~/joint_trajectory", self._on_trajectory, 10)
        self._pub_cmd = self.create_publisher(JointState, "motor_torque_cmd", STREAM_PUB)
        self._pub_ref = self.create_publisher(JointState, "~/reference", STREAM_PUB)
        self._pub_state = self.create_publisher(Float64MultiArray, "~/state", STREAM_PUB)
        self._pub_diag = self.create_publisher(DiagnosticArray, "/diagnostics", 10)
        self.create_service(SetBool, "~/enable", self._on_enable)
        self._cmd = JointState(name=self.joints)
        self._ref = JointState(name=self.joints)
        self._stamp = self._cmd.header.stamp = self._ref.header.stamp = Time()  # set per tick
        self._state = Float64MultiArray()
        self._state.layout.dim = [
            MultiArrayDimension(label="signal:" + ",".join(SIGNALS), size=len(SIGNALS), stride=len(SIGNALS) * self.n),
            MultiArrayDimension(label="joint:" + ",".join(self.joints), size=self.n, stride=self.n)]
        self.create_timer(1.0 / self.rate_hz, self._tick, clock=STEADY)
        self.create_timer(1.0, self._diagnostics, clock=STEADY)
        start_recording(self, ["joint_states", "motor_torque_cmd", "controller/reference", "controller/state", "diagnostics"])
        self._autostart = self.get_parameter("autostart").value
        self.get_logger().info(f"{self._kind} on {self.joints} at {self.rate_hz:g} Hz; "
                               f"{'autostart' if self._autostart else 'disabled until ~/enable'}")

    # Parameters -------------------------------------------------------------------------
    def _values(self, changes=()) -> dict:
        values = {name: self.get_parameter(name).value for name in self._names}
        values.update((prm.name, prm.value) for prm in changes)
        return values

    def _make(self, kind: str, values: dict):
        return make_controller(kind, self._gains(kind, values), self.n, 1.0 / self.rate_hz)

    def _gains(self, kind: str, values: dict) -> dict:
        prefix = kind + "."
        return {k[len(prefix):]: v for k, v in values.items() if k.startswith(prefix)}

    def _check_all(self, values: dict, kinds=CONTROLLERS) -> None:
        """Raise ValueError naming the first bad parameter of the whole set (of the gains, those
        of ``kinds``: the others were checked when they were set)."""
        if values["controller_type"] not in CONTROLLERS:
            raise ValueError(f"controller_type '{values['controller_type']}': one of {list(CONTROLLERS)}")
        for kind in kinds:
            cls = CONTROLLERS[kind]
            try:
                validate(cls.GAINS, self._gains(kind, values), self.n)
            except ParameterError as exc:
                raise ValueError(f"parameter '{kind}.{exc.name}' = {exc.value!r}: {exc.allowed}") from None
        for key in ("reference.amplitude", "reference.frequency_hz", "reference.phase", "reference.offset"):
            v = np.asarray(values[key], float)
            if v.shape != (self.n,) or not np.isfinite(v).all():
                raise ValueError(f"parameter '{key}' = {list(values[key])}: needs {self.n} finite values")
        if not values["state_timeout"] > 0:
            raise ValueError(f"parameter 'state_timeout' = {values['state_timeout']}: must be > 0 s")
        if not values["trajectory.max_points"] >= 1:
            raise ValueError(f"parameter 'trajectory.max_points' = {values['trajectory.max_points']}: must be >= 1")
        self._check_reference(values)
        if values["tde_torque"] not in TDE_TORQUE:
            raise ValueError(f"parameter 'tde_torque' = {values['tde_torque']!r}: one of {list(TDE_TORQUE)}")

    def _check_reference(self, values: dict) -> None:
        """The built-in sinusoid within the trajectory limits: ``A w`` and ``A w^2`` are the
        peaks of ``A sin(w t + phase)``'s velocity and acceleration (the blend-in onto it at
        enable is not checked)."""
        w = 2.0 * np.pi * np.abs(np.asarray(values["reference.frequency_hz"], float))
        a = np.abs(np.asarray(values["reference.amplitude"], float))
        try:
            self._check_peaks(a * w, a * w**2, values)
        except ValueError as exc:
            raise ValueError(f"parameters 'reference.amplitude' and 'reference.frequency_hz': the reference "
                             f"{exc}") from None

    def _check_peaks(self, velocity, acceleration, values: dict) -> None:
        """ValueError naming the joint if the peak ``|dq_d|`` (rad/s) or ``|ddq_d|`` (rad/s^2),
        one per joint, goes over ``trajectory.max_velocity`` or ``trajectory.max_acceleration``."""
        for what, peak, name, unit in (("velocity", velocity, "max_velocity", "rad/s"),
                                       ("acceleration", acceleration, "max_acceleration", "rad/s^2")):
            limit = values[f"trajectory.{name}"]
            j = int(np.argmax(peak / limit))
            if not peak[j] <= limit:
                raise ValueError(f"asks {what} {peak[j]:.3g} {unit} of {self.joints[j]}, over trajectory.{name} "
                                 f"{limit:g} {unit}")

    def _check_law(self, changed: set, values: dict) -> None:
        """Raise ValueError if the law the set would run cannot be built, or if the set
        changes a gain that is not live (GainSpec.live) while the law runs."""
        kind = values["controller_type"]
        if "controller_type" not in changed and not any(n.startswith(kind + ".") for n in changed):
            return
        try:
            trial = self._make(kind, values)
        except ValueError as exc:  # e.g. an operator that cannot be built for these orders
            raise ValueError(f"{kind} gains: {exc}") from None
        self._trial = trial  # a switch of controller_type takes it as it is
        if self._mode == Mode.RUNNING and kind == self._kind:
            for spec in trial.GAINS:
                if not spec.live and not np.array_equal(trial.gains[spec.name], self._ctrl.gains[spec.name]):
                    raise ValueError(f"parameter '{kind}.{spec.name}': changing it while running steps the "
                                     "torque (the fractional memory holds sig(e)^b of the old value); "
                                     "disable, set, enable")

    def _on_set(self, params) -> SetParametersResult:
        values = self._values(params)
        changed = {prm.name for prm in params}
        try:
            touched = {name.partition(".")[0] for name in changed}
            self._check_all(values, [kind for kind in CONTROLLERS if kind in touched])
            self._check_law(changed, values)
        except ValueError as exc:
            return SetParametersResult(successful=False, reason=str(exc))
        if "controller_type" in changed and values["controller_type"] != self._kind and self._mode == Mode.RUNNING:
            return SetParametersResult(successful=False,
                                       reason="controller_type: disable the controller before switching")
        return SetParametersResult(successful=True)

    def _after_set(self, params) -> None:
        """Apply an accepted set at once (callbacks never run inside a tick)."""
        values = self._values()
        if values["controller_type"] != self._kind:
            self._kind, self._ctrl = values["controller_type"], self._trial
        elif any(prm.name.startswith(self._kind + ".") for prm in params):
            self._ctrl.set_gains(self._gains(self._kind, values))
        self._apply_loop_settings(values)

    def _apply_loop_settings(self, values: dict) -> None:
        self._timeout = values["state_timeout"]
        self._error_limits = [values["tracking_error_limit"]] * self.n
        self._velocity_limits = [values["velocity_limit"]] * self.n
        self._effort_limits = (EFFORT_MARGIN * self._ctrl.gains["torque_limit"]).tolist()
        self._use_effort = values["tde_torque"] == "effort"
        self._sim_time = self.get_parameter("use_sim_time").value  # rclpy's TimeSource follows it too

    # Inputs -----------------------------------------------------------------------------
    def _on_state(self, msg: JointState) -> None:
        self._latest, self._received = msg, time.perf_counter()
        if self._autostart and self._mode == Mode.DISABLED:
            self._autostart = not self._enable()[0]

    def _measure(self, now: float, steady: float):
        """The newest joint state, checked, at ROS time ``now`` and ``perf_counter()`` time
        ``steady`` (s): ``(stamp, t, q, dq, effort)``. ``t`` is the stamp from the whole second
        of the one at the last enable, for the law's differences (as one float, a stamp near
        1.8e9 s is only good to 238 ns: 0.02 % of a period). The effort is returned (and
        checked) only if the TDE takes it."""
        msg = self._latest
        if msg is None:
            raise ValueError("no joint_states received")
        stamp = _stamp(msg)
        self._age = now - stamp
        q, dq, effort = check_state(self._jmap, msg.name, msg.position, msg.velocity, stamp, now,
                                    self._timeout, self._last_stamp, msg.effort if self._use_effort else ())
        silent = steady - self._received  # stamps alone miss a frozen ROS clock (use_sim_time)
        if silent > self._timeout:
            raise ValueError(f"no joint_states received for {silent * 1e3:.1f} ms (limit "
                             f"{self._timeout * 1e3:.0f} ms), though stamped {self._age * 1e3:.1f} ms ago")
        if effort is not None:  # what the drives cannot have applied: a glitch or another convention
            check_limit(self.joints, effort, self._effort_limits, "effort", f"{EFFORT_MARGIN:g} x torque_limit", "N m")
        self._last_stamp = stamp
        return stamp, (msg.header.stamp.sec - self._sec0) + 1e-9 * msg.header.stamp.nanosec, q, dq, effort

    def _enable(self) -> tuple[bool, str]:
        if not self._pub_cmd.get_subscription_count():  # torque to nobody: the following error would fault
            return False, "not enabled: nothing subscribes to motor_torque_cmd yet"
        self._last_stamp = None  # a restarted publisher's stamps may start earlier
        if self._latest is not None:
            self._sec0 = self._latest.header.stamp.sec  # the law restarts: its time base may too
        try:
            q = self._measure(self._now_ns() * 1e-9, time.perf_counter())[2]
        except ValueError as exc:
            return False, f"not enabled: {exc}"
        values = self._values()
        ref = Sinusoids([dict(amplitude=values["reference.amplitude"], frequency_hz=values["reference.frequency_hz"],
                              phase=values["reference.phase"])], values["reference.offset"], self.n)
        self._t_enable = time.perf_counter()  # the reference's time base (steady)
        self._reference = BlendIn(ref, q, 0.0, values["reference.ramp_s"])
        self._ctrl.reset()
        self._periods = 0
        self._mode, self._cause = Mode.RUNNING, ""
        self.get_logger().info(f"enabled ({self._kind}) at q = {np.round(q, 4).tolist()}")
        return True, "running"

    def _on_enable(self, request, response):
        self._autostart = False  # the operator's word, either way, ends a pending autostart
        if request.data and self._mode == Mode.RUNNING:  # no reset of the law mid-motion
            response.success, response.message = True, "already running"
        elif request.data:
            response.success, response.message = self._enable()
        else:
            self._mode, self._cause = Mode.DISABLED, ""
            response.success, response.message = True, "disabled"
            self.get_logger().info("disabled")
        return response

    def _on_trajectory(self, msg: JointTrajectory) -> None:
        if self._mode != Mode.RUNNING:
            self.get_logger().warning("joint_trajectory ignored: the controller is not running")
            return
        try:
            idx = self._trajectory_joints.index(msg.joint_names)
            most = self.get_parameter("trajectory.max_points").value
            if len(msg.points) > most:
                raise ValueError(f"{len(msg.points)} points, over trajectory.max_points {most}")
            t_now = time.perf_counter() - self._t_enable
            rel = [p.time_from_start.sec + 1e-9 * p.time_from_start.nanosec for p in msg.points]
            if not rel or rel[0] <= 0.0 or any(b <= a for a, b in zip(rel, rel[1:])):
                raise ValueError(f"time_from_start must be > 0 s and increasing, got {rel} (the "
                                 "spline starts from the reference now)")
            if any(len(p.positions) != len(msg.joint_names) for p in msg.points):
                raise ValueError(f"every point needs {len(msg.joint_names)} positions, one per joint name")
            pos = np.array([p.positions for p in msg.points], float)[:, idx]
            if not np.isfinite(pos).all():
                raise ValueError("needs finite positions")
            times = [t_now + r for r in rel]
            q, dq, ddq = self._reference.sample(t_now)
            spline = Spline([t_now] + times, np.vstack([q, pos]), dq, ddq)
            try:
                limits = {k: self.get_parameter(k).value for k in ("trajectory.max_velocity", "trajectory.max_acceleration")}
                self._check_peaks(*spline.peaks(), limits)
            except ValueError as exc:
                raise ValueError(f"it {exc}") from None
            spline.at(t_now)  # builds at()'s tables here, not in the next tick
            self._reference = spline
        except ValueError as exc:
            self.get_logger().error(f"joint_trajectory rejected: {exc}")

    # The loop ---------------------------------------------------------------------------
    def _fault(self, cause: str) -> None:
        self._mode, self._cause = Mode.FAULT, cause
        self.get_logger().error(f"FAULT, zero torque until ~/enable: {cause}")

    def _now_ns(self) -> int:
        """ROS time (ns): the system clock's (2 µs sooner than rclpy's Clock.now) unless
        ``use_sim_time`` made it ROS time."""
        return self.get_clock().now().nanoseconds if self._sim_time else time.time_ns()

    def _tick(self) -> None:
        start = time.perf_counter()
        now_ns = self._now_ns()
        tau, latency = self._zero, math.nan
        ctrl = self._ctrl
        if self._mode == Mode.RUNNING:
            try:
                # applied: the torque the drives report for the sample, TDE's tau(t - L) (None: our own)
                stamp, t_sample, q, dq, applied = self._measure(now_ns * 1e-9, start)
                t = start - self._t_enable
                q_d, dq_d, ddq_d = self._reference.at(t)  # lists: no numpy in update
                # The law's memories count periods: after a late tick, advance them over the
                # periods that passed (inputs held, up to 5), so controller time stays wall time.
                due = int(t * self.rate_hz) + 1 - self._periods  # ticks due by now, this one included
                steps = min(max(due, 1), 5)
                for _ in range(steps - 1):
                    ctrl.update_list(t_sample, q, q_d, dq_d, ddq_d, dq=dq, tau_applied=applied)
                self._periods += steps if due <= 5 else due  # a longer lag is dropped
                self._updates += steps
                tau = ctrl.update_list(t_sample, q, q_d, dq_d, ddq_d, dq=dq, tau_applied=applied)
                sig = ctrl.signals
                check_limit(self.joints, sig["e"], self._error_limits, "tracking error", "tracking_error_limit", "rad")
                if self._velocity_limits[0]:  # the law's dq: measured, else dq_d - de
                    check_limit(self.joints, dq or [a - b for a, b in zip(dq_d, sig["de"])], self._velocity_limits,
                                "velocity", "velocity_limit", "rad/s")
                latency = now_ns * 1e-9 - stamp  # from the plant's sample to this command
            except (ValueError, ControlError) as exc:
                self._fault(str(exc))
                tau = self._zero
            except ArithmeticError as exc:  # not expected of checked inputs: a bug, ended safely
                self._fault(f"internal error, {type(exc).__name__}: {exc}")
                tau = self._zero
        ready = time.perf_counter()
        self._stamp.sec, self._stamp.nanosec = divmod(now_ns, 1_000_000_000)
        self._cmd.effort = tau
        self._pub_cmd.publish(self._cmd)
        if tau is not self._zero:  # the command has left: the period's other outputs, the next one's sums
            self._saturated_ticks += any(ctrl.saturated)
            self._ref.position, self._ref.velocity, self._ref.effort = q_d, dq_d, ddq_d
            self._state.data = [x for k in SIGNALS for x in sig.get(k, self._zero)]
            self._pub_ref.publish(self._ref)
            self._pub_state.publish(self._state)
            ctrl.advance()
        self._stats.tick(start, ready, time.perf_counter(), latency)

    def _diagnostics(self) -> None:
        s = self._stats.summary()
        level = {Mode.RUNNING: "ok", Mode.DISABLED: "ok", Mode.FAULT: "error"}[self._mode]
        if self._mode == Mode.RUNNING and s["rate_hz"] < 0.9 * self.rate_hz:
            level = "warn"
        values = dict(mode=self._mode.value, cause=self._cause, controller_type=self._kind,
                      target_rate_hz=f"{self.rate_hz:g}",
                      **loop_values(s),
                      steady_time_s=f"{time.perf_counter():.6f}",  # when ticks were counted
                      input_age_ms=f"{self._age * 1e3:.2f}", saturated_ticks=self._saturated_ticks,
                      law_updates=self._updates)
        message = self._mode.value + (f": {self._cause}" if self._cause else "")
        publish_diagnostics(self, self._pub_diag, [status(self, "loop", level, message, values)])

    def safe_stop(self) -> None:
        """Last words: zero-torque commands, five in 50 ms (a subscriber may be best-effort)."""
        self._mode = Mode.DISABLED
        self._cmd.effort = self._zero
        for _ in range(5):
            self._stamp.sec, self._stamp.nanosec = divmod(self._now_ns(), 1_000_000_000)
            self._pub_cmd.publish(self._cmd)
            time.sleep(0.01)  # the last one leaves before the context goes


def main(args=None) -> int:
    return run(ControllerNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
