"""MIT-mode motors (mini-cheetah firmware) as the bridge sees them on the bus.

A motor replies to every frame it receives and, in motor mode, applies
``kp (p_des - p) + kd (v_des - v) + t_ff`` within its torque range. Its watchdog applies zero
torque when no frame came within ``can_timeout`` (the motors' own CAN-timeout setting; the
protocol cannot set it) until the next one. A fault (:attr:`Faults.fault_at`; MIT has no fault
report) leaves motor mode and makes the motor deaf and mute.
"""

from __future__ import annotations

import math

import can
import numpy as np

from ..can import mit
from .emulator import DriveEmulator, Faults


class MitEmulator(DriveEmulator):
    protocol = "mit"

    def __init__(self, bus: can.BusABC, node_ids, transmission, plant, q0=(-math.pi / 2, 0.0),
                 rate_hz: float = 1000.0, faults: Faults = Faults(), feedback: str = "motor", *,
                 ranges=None, reply_id: int = 0, can_timeout: float = 0.0):
        """``ranges``: one :class:`mit.MitRanges` per motor (default the AK80-6's); ``reply_id``:
        the arbitration id of the replies; ``can_timeout``: s, 0 = no watchdog."""
        if feedback == "both":
            raise ValueError("feedback both: an MIT reply carries one angle, no link encoder beside the motor's")
        super().__init__(bus, node_ids, transmission, plant, q0, rate_hz, faults, feedback)
        n = len(self.ids)
        self.ranges = list(ranges or [mit.MitRanges()] * n)
        self.reply_id = reply_id
        self._deadline = [float(can_timeout)] * n
        self._zero = np.zeros(n)          # set-zero offsets, rad motor side
        self._motor_mode = [False] * n
        self._cmd = [(0.0, 0.0, 0.0, 0.0, 0.0)] * n
        self.start()

    def start(self) -> None:
        super().start()
        self._dead: set[int] = set()    # motors that faulted: deaf and mute

    def _feedback_id(self, i: int) -> int:
        return self.reply_id

    def _raise_fault(self, i: int) -> None:
        self._motor_mode[i] = False
        self.tau_motor[i] = 0.0
        self._dead.add(i)

    def _timed_out(self, i: int) -> bool:
        if self._motor_mode[i] and self.tau_motor[i] != 0.0:
            self.tau_motor[i] = 0.0
            return True
        return False

    def _on_frame(self, msg: can.Message) -> None:
        i = self._index.get(msg.arbitration_id)
        if i is None or msg.dlc != 8 or i in self._dead:
            return
        self._cmd_at[i] = self.now()
        data = bytes(msg.data)
        if data == mit.ENTER_MOTOR_MODE:
            self._motor_mode[i] = True
        elif data == mit.EXIT_MOTOR_MODE:
            self._motor_mode[i] = False
        elif data == mit.SET_ZERO:
            if not self._motor_mode[i]:
                self._zero[i] = self.motor_state(i)[0]
        else:
            self._cmd[i] = mit.unpack_command(self.ranges[i], data)
        self.advance(self.now())
        p, v = self.motor_state(i)
        p -= self._zero[i]
        if self._motor_mode[i]:
            p_des, v_des, kp, kd, t_ff = self._cmd[i]
            lo, hi = self.ranges[i].torque
            self.tau_motor[i] = min(max(kp * (p_des - p) + kd * (v_des - v) + t_ff, lo), hi)
        else:
            self.tau_motor[i] = 0.0
        if self._rng.random() >= self.faults.drop_fraction:
            self._reply(self.reply_id, mit.pack_reply(self.ranges[i], self.ids[i], p, v, self.tau_motor[i]))
