"""MIT-mode motors (mini-cheetah firmware, CubeMars AK series) on a python-can bus.

A motor answers every frame it receives with one reply (its position, velocity, torque), so a
cycle sends one command per motor and takes the replies in the next cycle's poll. Commands
carry kp = kd = 0 and the torque as feed-forward. Outside motor mode a motor ignores the
torque but still answers, so the bridge keeps polling with zero-torque commands while it is
disabled. The reply's arbitration id is the master id (``reply_id``, 0 on most firmwares);
its first byte names the motor.
"""

from __future__ import annotations

import can
import numpy as np

from ..can import mit
from .drives import Drives

# modes of one motor as the bridge tracks them
REST, ENTERING, MOTOR = "rest", "entering motor mode", "motor mode"


class MitDrives(Drives):
    protocol = "mit"
    can_set_zero = True

    def __init__(self, bus: can.BusABC, node_ids, ranges, torque_limit, reply_id: int = 0):
        """``ranges``: one :class:`mit.MitRanges` per motor; ``torque_limit``: N m per motor
        (motor side), no torque code sent decodes to a magnitude above it."""
        super().__init__(bus, node_ids)
        self.ranges = list(ranges)
        self.torque_limit = np.asarray(torque_limit, float)
        if len(self.ranges) != len(self.ids) or self.torque_limit.shape != (len(self.ids),):
            raise ValueError(f"need one MIT range set and torque limit per motor, got {len(self.ranges)} "
                             f"and {self.torque_limit.tolist()} for {len(self.ids)}")
        self.reply_id = int(reply_id)
        self._index = {m: i for i, m in enumerate(self.ids)}
        self._mode = [REST] * len(self.ids)
        self.clamped = 0   # commands the range or the limit clamped (should stay 0: the bridge limits first)

    @classmethod
    def from_config(cls, bus, config, torque_limit, rate_hz, feedback="link"):
        if feedback == "both":
            raise ValueError("feedback: both needs a link encoder read by the drive; MIT replies carry one angle")
        return cls(bus, config.node_ids, [config.mit_ranges] * len(config.node_ids), torque_limit,
                   config.mit_reply_id)

    def _on_frame(self, msg: can.Message, now: float) -> None:
        if msg.arbitration_id != self.reply_id or len(msg.data) != 6:
            self._unexpected(msg, f"an MIT reply has id 0x{self.reply_id:03X} and 6 data bytes")
            return
        i = self._index.get(msg.data[0])
        if i is None:
            self._unexpected(msg, f"no motor {msg.data[0]} here")
            return
        _, p, v, t = mit.unpack_reply(self.ranges[i], msg.data)
        self._feedback(i, p, v, t, msg, now)
        if self._mode[i] == ENTERING:
            self._mode[i] = MOTOR  # the motor answered the enter command

    def send(self, torque: np.ndarray, enable: bool) -> None:
        for i, motor in enumerate(self.ids):
            # a mode changes only once its frame went out: an EXIT that python-can could not
            # send is sent again next cycle, as long as the motors are to be disabled
            if enable and self._mode[i] == REST:
                if self._send(motor, mit.ENTER_MOTOR_MODE):
                    self._mode[i] = ENTERING
            elif not enable and self._mode[i] != REST:
                self._send(motor, mit.pack_torque(self.ranges[i], 0.0)[0])
                if self._send(motor, mit.EXIT_MOTOR_MODE):
                    self._mode[i] = REST
            else:
                t = float(torque[i]) if enable and self._mode[i] == MOTOR else 0.0
                data, clamped = mit.pack_torque(self.ranges[i], t, self.torque_limit[i])
                self.clamped += clamped
                self._send(motor, data)

    def check_limits(self, tr, torque_limit, velocity_limit, lower, upper) -> None:
        """Each motor's MIT ranges (motor side) must carry the joint limits (joint side, through
        ``tr``): the soft limits strictly inside the position range and the velocity limit
        strictly inside the velocity range (a reading saturates at a range's end, so a limit
        there or beyond could never trip), the torque limit within the torque range."""
        motor_lower, motor_upper = tr.position_to_motor(np.asarray(lower)), tr.position_to_motor(np.asarray(upper))
        for i, (r, m) in enumerate(zip(self.ranges, self.ids)):
            checks = (("position_lower", lower[i], "rad", motor_lower[i], "position", True),
                      ("position_upper", upper[i], "rad", motor_upper[i], "position", True),
                      ("velocity_limit", velocity_limit[i], "rad/s", velocity_limit[i] * tr.ratio[i], "velocity", True),
                      ("torque_limit", torque_limit[i], "N m", torque_limit[i] / tr.ratio[i], "torque", False))
            for name, value, unit, at_motor, field, strict in checks:
                lo, hi = getattr(r, field)
                values = (at_motor,) if field == "position" else (-at_motor, at_motor)
                inside = all(lo < v < hi if strict else lo <= v <= hi for v in values)
                if not inside:
                    raise ValueError(f"parameter '{name}' = {value:g} {unit} for motor {m}: {at_motor:g} at the motor, "
                                     f"outside its MIT {field} range [{lo:g}, {hi:g}] (mit.{field}_range, ratio, offset)")

    def enabled(self) -> list[bool]:
        return [m == MOTOR for m in self._mode]

    def state(self, i: int) -> str:
        return self._mode[i]

    def set_zero(self) -> str:
        """Make the present position each motor's zero; only outside motor mode. Returns the
        motors whose frame python-can could not send (their zero is unchanged), or ''."""
        if any(m != REST for m in self._mode):
            return "set_zero needs every motor out of motor mode (disable first)"
        failed = [motor for motor in self.ids if not self._send(motor, mit.SET_ZERO)]
        return f"set_zero not sent to MIT motor(s) {failed}, their zero is unchanged ({self.bus_error})" if failed else ""

    def stop(self) -> str:
        self.send(np.zeros(len(self.ids)), enable=False)
        left = [m for m, mode in zip(self.ids, self._mode) if mode != REST]
        return f"MIT motor(s) {left} may stay in motor mode: exit not sent ({self.bus_error})" if left else ""
