"""``sim_plant`` node: the cable-driven arm standing in for the robot (our reference arm, or
the arm of a scenario file, ``plant_file``, with payload and scales on top).

On a steady timer at ``rate_hz`` it applies the newest ``motor_torque_cmd`` (sensor_msgs/
JointState, ``effort`` in N m, joints matched by name) if it is fresh, finite and complete,
else zero torque (also while two nodes publish commands, or one not in ``commanders``:
:mod:`.access`); steps the plant model; and publishes ``joint_states`` (position from the link
encoder model, velocity as a drive reports it, effort the torque applied) and ``motor_states``
(the same from a motor encoder: the motor angle ``th`` at the joint, i.e. over the transmission
ratio). ``~/reset`` (std_srvs/Trigger, for ``operators`` only) puts the arm back at rest at
``initial_q``. Diagnostics on /diagnostics.
"""

from __future__ import annotations

import math
import time

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.node import Node
from rclpy.time import Time
from sensor_msgs.msg import JointState
from std_srvs.srv import Trigger

from ..plant import Actuator, Encoder
from ..runtime.checks import JointMap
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
from .plant_parameters import declare_arm
from .recording import start_recording

MAX_CATCH_UP_S = 0.25  # s of plant time one late tick steps at most (93 us per step here)


class SimPlantNode(Node):
    def __init__(self, **kwargs):
        super().__init__("sim_plant", **kwargs)
        p = self.declare_parameter
        ro = dict(read_only=True)
        declare_loop_parameters(self)
        self.joints = list(p("joints", ["joint1", "joint2"], descriptor("joint names", **ro)).value)
        if len(self.joints) != 2:
            raise ValueError(f"parameter 'joints': the reference arm has 2 joints, got {self.joints}")
        self.rate_hz = p("rate_hz", 1000.0, descriptor("plant rate, Hz", 100.0, 10000.0, **ro)).value
        self.timeout = p("command_timeout", 0.02, descriptor("oldest usable command, s", 0.001, 1.0)).value
        limit = p("torque_limit", [20.0, 10.0], descriptor("actuator limit, N m", **ro)).value
        self.q0 = np.asarray(p("initial_q", [-math.pi / 2, 0.0],
                               descriptor("rest pose at start and reset, rad", **ro)).value)
        res = p("encoder_resolution_deg", 0.009, descriptor("encoder step, degrees", 0.0, 10.0, **ro)).value
        noise = p("noise_std_deg", 0.0, descriptor("encoder noise, degrees RMS", 0.0, 10.0, **ro)).value
        seed = p("seed", 0, descriptor("noise seed", **ro)).value
        motor_res = p("motor_encoder_resolution_deg", 0.009,
                      descriptor("motor encoder step at the joint (motor side / ratio), degrees", 0.0, 10.0, **ro)).value
        if len(limit) != 2 or not all(x > 0 and math.isfinite(x) for x in limit):
            raise ValueError(f"parameter 'torque_limit' = {list(limit)}: needs 2 positive values, N m")
        if self.q0.shape != (2,) or not np.isfinite(self.q0).all():
            raise ValueError(f"parameter 'initial_q' = {self.q0.tolist()}: needs 2 finite angles, rad")
        self.commanders = declare_commanders(self, "motor_torque_cmd")
        self.guard = Guard(self, declare_operators(self))

        self.dt = 1.0 / self.rate_hz
        self._step_ns = self.dt * 1e9
        self._most = max(1, int(MAX_CATCH_UP_S * self.rate_hz))  # periods one late tick steps at most
        self.plant = declare_arm(self)
        self.actuator = Actuator(limit)
        self.encoder = Encoder(2, math.radians(res), math.radians(noise), seed)
        self.motor_encoder = Encoder(2, math.radians(motor_res), math.radians(noise), seed + 1)
        self._jmap = JointMap(self.joints, strict=True)  # commands: every name must be a joint
        self._cmd: JointState | None = None
        self._zero = np.zeros(2)
        self._cause = "no command yet"
        self._stats = LoopStats(self.dt)
        self._zero_ticks = 0
        self._commanders = 0
        self._reset()

        self.add_post_set_parameters_callback(self._after_set)
        self._sub_cmd = self.create_subscription(JointState, "motor_torque_cmd", self._on_cmd, STREAM_SUB)
        self._pub = self.create_publisher(JointState, "joint_states", STREAM_PUB)
        self._pub_motor = self.create_publisher(JointState, "motor_states", STREAM_PUB)
        self._pub_diag = self.create_publisher(DiagnosticArray, "/diagnostics", 10)
        self._count_commanders()
        self.guard.service(Trigger, "~/reset", self._on_reset)
        self._msg = JointState(name=self.joints)
        self._motor_msg = JointState(name=self.joints)
        self.create_timer(self.dt, self._tick, clock=STEADY)
        self.create_timer(1.0, self._diagnostics, clock=STEADY)
        start_recording(self, ["joint_states", "motor_states", "motor_torque_cmd", "diagnostics"])
        self.create_timer(0.1, self._count_commanders, clock=STEADY)
        self.get_logger().info(f"reference arm on {self.joints} at {self.rate_hz:g} Hz")

    def _after_set(self, params) -> None:
        self.timeout = self.get_parameter("command_timeout").value  # the only one not read-only

    def _reset(self) -> None:
        self.plant.reset(self.q0)
        self.encoder.reset()
        self.motor_encoder.reset()
        self.actuator.reset()
        self._applied = np.zeros(2)
        self._t0, self._steps, self._dropped = time.perf_counter(), 0, 0
        self._ros_t0 = self.get_clock().now().nanoseconds

    def _on_reset(self, request, response):
        self._reset()
        response.success, response.message = True, f"at rest at {self.q0.tolist()}"
        return response

    def _count_commanders(self) -> None:
        self._commanders = len(check_publishers(self, self._sub_cmd, self.commanders))

    def _on_cmd(self, msg: JointState) -> None:
        if self.commanders.admit(self._sub_cmd.get_publisher_count()):
            self._cmd = msg

    def _command(self) -> tuple[np.ndarray, int]:
        """The newest command as joint torques and the ROS time (ns) it counts until, its stamp
        plus ``command_timeout``; zero torque and 0 if there is none or it is bad. ``_cause``
        says why, or that it is past that time now (its torque still counts before then)."""
        msg = self._cmd
        try:
            if self._commanders > 1:
                raise ValueError(f"{self._commanders} publishers on {self._sub_cmd.topic_name} (two commanders)")
            if not self.commanders.trusted(self._sub_cmd.get_publisher_count()):
                if self.commanders.check_due(time.monotonic()):
                    self._count_commanders()
                raise ValueError(self.commanders.issue)
            if msg is None:
                raise ValueError("no command yet")
            if len(msg.effort) != len(msg.name):
                raise ValueError(f"{len(msg.name)} names but {len(msg.effort)} efforts")
            stamp = msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec
            age = (self.get_clock().now().nanoseconds - stamp) * 1e-9
            if age < -self.timeout:  # a clock or stamping fault: it would be held for ever
                raise ValueError(f"command stamped {-age * 1e3:.1f} ms in the future (limit {self.timeout * 1e3:.0f} ms)")
            tau = np.asarray(msg.effort, float)[self._jmap.index(msg.name)]
            if not np.isfinite(tau).all():
                raise ValueError(f"non-finite command {tau.tolist()}")
        except ValueError as exc:
            self._cause = str(exc)
            return np.zeros(2), 0
        self._cause = f"command {age * 1e3:.1f} ms old (limit {self.timeout * 1e3:.0f} ms)" if age > self.timeout else ""
        return tau, stamp + int(self.timeout * 1e9)

    def _tick(self) -> None:
        """Advance the plant to the wall clock: the real arm does not wait for a late tick, so
        a late tick steps as many periods as are due (up to ``MAX_CATCH_UP_S`` of them; the rest
        of a longer lag is dropped), each with the newest command while it counts at that step's
        time and zero after, and a tick that comes early does nothing."""
        start = time.perf_counter()
        due = int((start - self._t0) / self.dt) - self._steps
        if due <= 0:
            return
        if due > self._most:
            self._dropped += due - self._most
            self._steps += due - self._most
            due = self._most
        tau, until = self._command()
        self._zero_ticks += bool(self._cause)
        for k in range(1, due + 1):
            held = self._ros_t0 + (self._steps + k) * self._step_ns <= until
            self._applied = self.actuator.apply(tau if held else self._zero, self.dt)
            self.plant.step(self._applied, self.dt)
        self._steps += due
        x = self.plant.state
        q = self.encoder.measure(np.array(x[0:2]), due * self.dt)
        th = self.motor_encoder.measure(np.array(x[4:6]), due * self.dt)
        m, mm = self._msg, self._motor_msg
        # stamped with the time the sample stands for (plant time on the ROS clock), as a
        # drive stamps its sample, not when the callback happened to run
        m.header.stamp = mm.header.stamp = Time(nanoseconds=self._ros_t0 + int(self._steps * self.dt * 1e9)).to_msg()
        m.position, m.velocity, m.effort = q.tolist(), self.encoder.velocity().tolist(), self._applied.tolist()
        mm.position, mm.velocity, mm.effort = th.tolist(), self.motor_encoder.velocity().tolist(), m.effort
        ready = time.perf_counter()
        self._pub.publish(m)
        self._pub_motor.publish(mm)
        self._stats.tick(start, ready, time.perf_counter())

    def _diagnostics(self) -> None:
        s = self._stats.summary()
        level = "warn" if self._cause else "ok"
        values = dict(target_rate_hz=f"{self.rate_hz:g}", **loop_values(s),
                      plant_steps=self._steps, steps_dropped=self._dropped, zero_torque_ticks=self._zero_ticks,
                      command=self._cause or "fresh", **diagnostics(self.commanders, self.guard),
                      saturated=bool(np.any(np.abs(self._applied) >= self.actuator.limit)))
        publish_diagnostics(self, self._pub_diag, [status(self, "plant", level, self._cause or "tracking commands", values)])

    def safe_stop(self) -> None:
        pass


def main(args=None) -> int:
    return run(SimPlantNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
