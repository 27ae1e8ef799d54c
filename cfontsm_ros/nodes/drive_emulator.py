"""``drive_emulator``: N drives of either protocol on a python-can bus, backed by the plant
(the reference arm, or a scenario file's: ``plant_file``, with ``payload`` and scales on top).

It reads the same hardware parameters as ``bridge`` (protocol, bus, node ids, transmission),
refuses a bus other than python-can ``virtual``, ``remote`` or a ``vcan*`` channel unless
``allow_real_bus`` is true (the hardware files name the arm's ``can0``), plays the drives in a
thread of its own (replies go out as soon as a frame arrives), and
publishes ``~/plant_state`` (sensor_msgs/JointState: link angles, rad, and rates, the ground
truth the drives cannot see) and /diagnostics. Fault injection by parameter (``fault.*``, times
in s since start; a negative time means never). With ``serve_port`` > 0 and a ``virtual``
bus it also serves that bus over a loopback websocket (python-can-remote), so a ``bridge`` in
another process connects with ``can.interface: remote``, ``can.channel: ws://127.0.0.1:PORT/``
and its frames reach the drives in one hop.
"""

from __future__ import annotations

import math
import threading

from diagnostic_msgs.msg import DiagnosticArray
from rclpy.node import Node
from sensor_msgs.msg import JointState

from ..emulation.emulator import Faults, emulator_class
from .common import STEADY, STREAM_PUB, declare_loop_parameters, descriptor, publish_diagnostics, run, status
from .hardware import declare_hardware
from .plant_parameters import declare_arm


class DriveEmulatorNode(Node):
    def __init__(self, **kwargs):
        super().__init__("drive_emulator", **kwargs)
        declare_loop_parameters(self)
        hw = self.hw = declare_hardware(self)
        n = len(hw.joints)
        if n != 2:
            raise ValueError(f"parameter 'joints': the reference arm has 2 joints, got {hw.joints}")

        def p(name, value, doc, low=None, high=None):
            return self.declare_parameter(name, value, descriptor(doc, low, high, read_only=True)).value

        q0 = p("initial_q", [-math.pi / 2, 0.0], "rest pose at start, rad")
        plant = declare_arm(self)
        feedback = p("feedback", "motor", "what the drives' encoders see: motor (th), link (q, dual loop) or both "
                     "(CiA 402: th, and q on a link encoder read as 0x60E4:01)")
        rated = p("cia402.rated_torque_mnm", [2000] * n, "motor rated torque 0x6076 the drives report, mN m")
        never = lambda t: math.inf if t < 0 else t  # noqa: E731
        faults = Faults(
            drop_fraction=p("fault.drop_fraction", 0.0, "replies dropped at random", 0.0, 1.0),
            latency=p("fault.latency", 0.0, "s added to every reply", 0.0, 1.0),
            silent_at=never(p("fault.silent_at", -1.0, "s: every drive goes silent")),
            fault_at=never(p("fault.fault_at", -1.0, "s: a drive faults (CiA 402: EMCY; MIT: silent)")),
            fault_drive=p("fault.drive", 0, "index of the drive that faults"),
            malformed_hz=p("fault.malformed_hz", 0.0, "malformed frames per second", 0.0, 10000.0),
            seed=p("fault.seed", 0, "random seed"))
        port = p("serve_port", 0, "serve the virtual bus on this loopback port (0: no)", 0, 65535)
        if not p("allow_real_bus", False, "play the drives on a bus other than virtual or vcan*"
                 " (the hardware files name the arm's can0)") and not hw.is_test_bus():
            raise ValueError(f"parameter 'allow_real_bus' = false: drive_emulator would answer as drives "
                             f"{hw.node_ids} on {hw.interface}:{hw.channel}, where real drives may be; use "
                             "can.interface virtual or a vcan* channel, or allow_real_bus true "
                             "on a bus with no drives")
        self.bus = hw.open_bus()
        self._server = None
        if port:
            if hw.interface != "virtual":
                raise ValueError(f"parameter 'serve_port' = {port}: needs can.interface virtual, not {hw.interface!r}")
            from can_remote.server import RemoteServer
            self._server = RemoteServer("127.0.0.1", port, interface="virtual", channel=hw.channel)
            threading.Thread(target=self._server.serve_forever, daemon=True).start()
        protocol = dict(mit=dict(ranges=[hw.mit_ranges] * n, reply_id=hw.mit_reply_id,
                                 can_timeout=hw.drive_timeout_ms * 1e-3),
                        cia402=dict(rated_torque_mnm=rated, counts_per_rev=hw.counts_per_rev,
                                    velocity_factor=hw.velocity_factor,
                                    link_counts_per_rev=hw.link_counts_per_rev))[hw.protocol]
        self.emu = emulator_class(hw.protocol)(self.bus, hw.node_ids, hw.transmission, plant,
                                               q0, faults=faults, feedback=feedback, **protocol)
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self.emu.run, kwargs=dict(should_stop=self._stop.is_set),
                                        daemon=True)
        self._thread.start()
        self._pub = self.create_publisher(JointState, "~/plant_state", STREAM_PUB)
        self._pub_diag = self.create_publisher(DiagnosticArray, "/diagnostics", 10)
        self._msg = JointState(name=hw.joints)
        self.create_timer(0.01, self._publish, clock=STEADY)
        self.create_timer(1.0, self._diagnostics, clock=STEADY)
        self.get_logger().info(f"{n} {hw.protocol} drives {hw.node_ids} on {hw.interface}:{hw.channel}")

    def _publish(self) -> None:
        self._msg.header.stamp = self.get_clock().now().to_msg()
        self._msg.position = self.emu.plant.q.tolist()
        self._msg.velocity = self.emu.plant.dq.tolist()
        self._msg.effort = self.emu.tr.torque_to_joint(self.emu.tau_motor).tolist()
        self._pub.publish(self._msg)

    def _diagnostics(self) -> None:
        e = self.emu
        values = dict(protocol=self.hw.protocol, frames_in=e.frames_in, frames_out=e.frames_out,
                      silent=e.silent, plant_time_s=f"{e.plant.t:.3f}", running=self._thread.is_alive(),
                      plant_time_lost_s=f"{e.time_lost:.3f}", watchdog_timeouts=e.timeouts,
                      watchdog_after_ms=f"{e.timeout_after * 1e3:.1f}")
        level = "ok" if self._thread.is_alive() else "error"
        publish_diagnostics(self, self._pub_diag, [status(self, "drives", level, "emulating", values)])

    def safe_stop(self) -> None:
        self._stop.set()
        self._thread.join(1.0)
        if self._server is not None:
            self._server.shutdown()
        self.bus.shutdown()


def main(args=None) -> int:
    return run(DriveEmulatorNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
