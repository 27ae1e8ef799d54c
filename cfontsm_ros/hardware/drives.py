"""What the bridge needs of a set of drives on one python-can bus, whatever the protocol.

A ``Drives`` object keeps the newest feedback of each drive (motor side: rad, rad/s, N m),
when it arrived, and what went wrong: a drive-reported fault per drive, the last bus error.
Each cycle the bridge calls :meth:`poll` (take every frame that has arrived, never block) and
:meth:`send` (one cycle's commands). Protocols subclass it and are found by name in
:data:`PROTOCOLS`, as python-can's interfaces subclass ``BusABC`` and are found in ``BACKENDS``.
"""

from __future__ import annotations

import abc
import importlib
import math

import can
import numpy as np

from ..can.bus_load import frame_bits

# SocketCAN error classes (linux/can/error.h), in the error frame's arbitration id
_ERROR_CLASSES = ((0x001, "TX timeout"), (0x002, "lost arbitration"), (0x004, "controller problem"),
                  (0x008, "protocol violation"), (0x010, "transceiver problem"), (0x020, "no ACK"),
                  (0x040, "bus-off"), (0x080, "bus error"), (0x100, "controller restarted"))


def describe_error_frame(msg: can.Message) -> str:
    classes = [name for bit, name in _ERROR_CLASSES if msg.arbitration_id & bit]
    return f"CAN error frame ({', '.join(classes) or 'unclassified'}, data {msg.data.hex(' ')})"


class Drives(abc.ABC):
    """N drives, indexed 0..N-1 in the order of ``node_ids``."""

    protocol = ""
    can_set_zero = False   # whether set_zero() is supported (the bridge offers ~/set_zero then)

    def __init__(self, bus: can.BusABC, node_ids):
        self.bus = bus
        self.ids = [int(i) for i in node_ids]
        if len(set(self.ids)) != len(self.ids):
            raise ValueError(f"node ids must be distinct, got {self.ids}")
        n = len(self.ids)
        self.position = np.zeros(n)           # rad, motor side
        self.velocity = np.zeros(n)           # rad/s, motor side
        self.torque = np.zeros(n)             # N m, motor side, as the drive reports it
        self.link_position = None             # rad, joint side, where a link encoder is read too (feedback: both)
        self.link_stamp = None                # python-can timestamp of each drive's newest sample with it, s
        self.received_at = np.full(n, -math.inf)  # time.monotonic() of the newest feedback
        self.stamp = math.nan                 # python-can timestamp of the newest feedback, s
        self.frames_in = np.zeros(n, dtype=np.int64)
        self.faults = [""] * n                # drive-reported fault, until reset_faults()
        self.bus_error = ""                   # newest bus error, until reset_faults()
        self.unexpected_frames = 0            # unknown or extended ids, remote frames, wrong lengths: ignored
        self.last_unexpected = ""             # the newest of them: id, length, data, why
        self.bits = 0                         # bits on the wire sent and received, worst-case stuffing
        self.frames_out = 0

    # -- what a protocol provides ---------------------------------------------------------
    @classmethod
    @abc.abstractmethod
    def from_config(cls, bus: can.BusABC, config, torque_limit, rate_hz: float, feedback: str = "link") -> "Drives":
        """The drives a :class:`~cfontsm_ros.hardware.config.HardwareConfig` describes, with
        ``torque_limit`` (N m per drive, motor side) and the bridge's cycle ``rate_hz``;
        ``feedback``: what their encoders see (``link``, ``motor``, or ``both``: a link encoder
        beside the motor's, where the protocol carries one); ValueError if it cannot."""

    def start(self) -> None:  # noqa: B027 -- a hook: drives that need no configuring do nothing
        """Configure the drives (may block, at start-up only); raise with the reason."""

    @abc.abstractmethod
    def _on_frame(self, msg: can.Message, now: float) -> None:
        """Decode one received data frame (11-bit id) taken by :meth:`poll`."""

    @abc.abstractmethod
    def send(self, torque: np.ndarray, enable: bool) -> None:
        """One cycle's commands: motor torques (N m, finite, already limited) applied only
        where the drive is enabled; ``enable`` moves the drives towards enabled, or off."""

    @abc.abstractmethod
    def enabled(self) -> list[bool]:
        """Which drives apply torque now (motor mode, or operation enabled)."""

    @abc.abstractmethod
    def state(self, i: int) -> str:
        """Drive ``i``'s state in words (for diagnostics)."""

    def check_limits(self, tr, torque_limit, velocity_limit, lower, upper) -> None:  # noqa: B027 -- a hook
        """Raise ValueError naming the parameter when the joint-side limits (N m, rad/s, rad)
        do not fit what the protocol carries; by default there is nothing to check."""

    @abc.abstractmethod
    def stop(self) -> str:
        """Zero torque and leave the enabled state, at shutdown; returns what could not be
        done (which drives, why), or an empty string."""

    def diagnostics(self, i: int) -> dict:
        """What the protocol adds to drive ``i``'s diagnostics (key: value as text)."""
        return {}

    def set_zero(self) -> str:
        """Make the present positions the drives' zero; returns why not, or an empty string.
        Only protocols with :attr:`can_set_zero` do."""
        return f"{self.protocol} drives have no set_zero"

    # -- shared ---------------------------------------------------------------------------
    def poll(self, now: float) -> None:
        """Take every frame that has arrived, without blocking. ``now`` is time.monotonic().
        The drives send data frames with 11-bit ids: an extended-id or a remote frame is no
        reply, whatever its id, and is counted as unexpected."""
        try:
            while (msg := self.bus.recv(0.0)) is not None:
                self.bits += frame_bits(min(msg.dlc, 8))
                if msg.is_error_frame:
                    self.bus_error = describe_error_frame(msg)
                elif msg.is_extended_id or msg.is_remote_frame:
                    self._unexpected(msg, "an extended (29-bit) id" if msg.is_extended_id else "a remote frame")
                else:
                    self._on_frame(msg, now)
        except can.CanError as exc:
            self.bus_error = f"python-can receive error: {exc}"

    def _send(self, arbitration_id: int, data: bytes) -> bool:
        """Send one frame; False (and ``bus_error``) when python-can could not."""
        try:
            self.bus.send(can.Message(arbitration_id=arbitration_id, data=data, is_extended_id=False))
        except can.CanError as exc:
            self.bus_error = f"python-can send error on 0x{arbitration_id:03X}: {exc}"
            return False
        self.bits += frame_bits(len(data))
        self.frames_out += 1
        return True

    def _unexpected(self, msg: can.Message, why: str) -> None:
        """Count and describe a frame that is ignored."""
        self.unexpected_frames += 1
        self.last_unexpected = f"0x{msg.arbitration_id:03X} [{len(msg.data)}] {msg.data.hex(' ')}: {why}"

    def _feedback(self, i: int, position: float, velocity: float, torque: float,
                  msg: can.Message, now: float) -> None:
        self.position[i], self.velocity[i], self.torque[i] = position, velocity, torque
        self.received_at[i] = now
        self.stamp = msg.timestamp
        self.frames_in[i] += 1

    def reset_faults(self) -> None:
        self.faults = [""] * len(self.ids)
        self.bus_error = ""


# name -> (module, class), imported when first asked for, as python-can's BACKENDS
PROTOCOLS = {"mit": (".mit_drives", "MitDrives"), "cia402": (".cia402_drives", "Cia402Drives")}


def drives_class(protocol: str) -> type[Drives]:
    """The :class:`Drives` of ``protocol`` (a key of :data:`PROTOCOLS`); ValueError naming the known ones."""
    try:
        module, name = PROTOCOLS[protocol]
    except KeyError:
        raise ValueError(f"protocol {protocol!r}: one of {list(PROTOCOLS)}") from None
    return getattr(importlib.import_module(module, __package__), name)
