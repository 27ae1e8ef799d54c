"""A bridge and emulated drives on one python-can virtual bus, in one process: the emulator
answers in a thread of its own, the caller cycles the bridge. For tests and benchmarks of the
CAN path without ROS or hardware."""

from __future__ import annotations

import math
import threading
import uuid

import can

from ..can import mit
from ..hardware.bridge import Bridge
from ..hardware.config import HardwareConfig
from ..hardware.drives import drives_class
from ..hardware.transmission import Transmission
from ..plant import reference_arm
from .emulator import Faults, emulator_class

NODE_IDS = (3, 7)
RATED_MNM = (5000, 3000)
COUNTS_PER_REV = (16384, 8192)


class VirtualArm:
    """Two drives of ``protocol`` behind a :class:`Bridge` (joints ``joint1``, ``joint2``;
    direction +1/-1, ratio 2/3, offset 0.1/-0.2 rad so every conversion shows);
    ``drive_timeout_ms``: the drives' own watchdog on the master (0: none); ``heartbeat_ms``: the
    CiA 402 drives' heartbeat period (three missed are a fault)."""

    def __init__(self, protocol: str, faults: Faults = Faults(), rate_hz: float = 1000.0,
                 feedback: str = "motor", drive_timeout_ms: int = 0, heartbeat_ms: int = 100, **limits):
        self.channel = uuid.uuid4().hex
        self.buses = [can.Bus(interface="virtual", channel=self.channel) for _ in range(2)]
        self.tr = Transmission([1, -1], [2.0, 3.0], [0.1, -0.2])
        cfg = HardwareConfig(protocol, "virtual", self.channel, 1_000_000, ["joint1", "joint2"], list(NODE_IDS),
                             self.tr, mit.MitRanges(), 0, list(COUNTS_PER_REV), [2 * math.pi / 60] * 2, heartbeat_ms, "",
                             drive_timeout_ms, [2 ** 19, -(2 ** 18)])
        extra = dict(mit=dict(can_timeout=drive_timeout_ms * 1e-3),
                     cia402=dict(rated_torque_mnm=list(RATED_MNM), counts_per_rev=list(COUNTS_PER_REV),
                                 link_counts_per_rev=cfg.link_counts_per_rev))[protocol]
        self.emulator = emulator_class(protocol)(self.buses[1], NODE_IDS, self.tr, reference_arm(), rate_hz=rate_hz,
                                                 faults=faults, feedback=feedback, **extra)
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self.emulator.run, kwargs=dict(should_stop=self._stop.is_set),
                                        daemon=True)
        self._thread.start()
        kw = dict(torque_limit=[20.0, 10.0], velocity_limit=[10.0, 10.0], position_lower=[-3.0, -3.0],
                  position_upper=[3.0, 3.0], feedback_timeout=0.05, drive_timeout=drive_timeout_ms * 1e-3)
        kw.update(limits)
        motor_limit = abs(self.tr.torque_to_motor(kw["torque_limit"]))
        self.drives = drives_class(protocol).from_config(self.buses[0], cfg, motor_limit, rate_hz, feedback)
        try:
            self.bridge = Bridge(self.drives, ["joint1", "joint2"], self.tr, **kw)
            self.bridge.start()
        except Exception:
            self._shutdown()
            raise

    def inject(self, msg: can.Message) -> None:
        """Put a frame on the bus from a third node (error frames, intruders)."""
        with can.Bus(interface="virtual", channel=self.channel) as bus:
            bus.send(msg)

    def close(self) -> None:
        self.bridge.stop()
        self._shutdown()

    def _shutdown(self) -> None:
        self._stop.set()
        self._thread.join(2.0)
        for b in self.buses:
            b.shutdown()
