"""Emulated drives on a python-can bus, backed by the cable-driven plant model: the part every
protocol shares (time, plant, fault injection, delayed replies, the drives' watchdogs).

The emulator answers the way the drives do, so bridge + emulator closes the loop the way the
arm does; each protocol is a subclass (:mod:`.mit_emulator`, :mod:`.cia402_emulator`), found
by name in :data:`EMULATORS`, as python-can finds its interfaces. With ``feedback="motor"`` the
drives measure what a motor encoder sees, the plant's motor angle ``th`` through the
transmission; with ``feedback="link"`` they report a joint-side encoder (as a dual-loop drive
does), the link angle ``q`` scaled the same way, so one transmission setting serves both;
with ``feedback="both"`` (CiA 402 only) the motor encoder as with ``motor`` and a link encoder
beside it, read by the drive on its second input.

Each drive keeps its own watchdog on the master, as a drive on the arm should (see each
protocol), so a stalled master leaves no torque held.

Faults are injected by :class:`Faults`. Times are seconds since :meth:`DriveEmulator.start`.
"""

from __future__ import annotations

import heapq
import importlib
import math
import random
import time
from dataclasses import dataclass

import can
import numpy as np

from ..hardware.transmission import Transmission
from ..plant import CableDrivenArm

FEEDBACK = ("motor", "link", "both")
MAX_CATCH_UP_S = 0.25  # s of plant time one step to now catches up after a stall (about 25 ms of work at 1 kHz)


@dataclass(frozen=True)
class Faults:
    drop_fraction: float = 0.0      # replies (MIT) or TPDO pairs (CiA 402) dropped at random
    latency: float = 0.0            # s added to every reply
    silent_at: float = math.inf     # s: every drive stops answering, heartbeat included
    fault_at: float = math.inf      # s: drive `fault_drive` faults (CiA 402: fault state + EMCY;
                                    #    MIT, which has no fault report: leaves motor mode, silent)
    fault_drive: int = 0
    emcy_code: int = 0x2310         # continuous over-current
    malformed_hz: float = 0.0       # frames with a wrong length or an unknown id, per second
    seed: int = 0

    def __post_init__(self):
        if not 0.0 <= self.drop_fraction <= 1.0:
            raise ValueError(f"drop_fraction = {self.drop_fraction}: must be in [0, 1]")
        if self.latency < 0 or self.malformed_hz < 0:
            raise ValueError("latency and malformed_hz must be >= 0")


class DriveEmulator:
    """N drives of one protocol; a subclass handles the frames (:meth:`_on_frame`)."""

    protocol = ""

    def __init__(self, bus: can.BusABC, node_ids, transmission: Transmission, plant: CableDrivenArm,
                 q0=(-math.pi / 2, 0.0), rate_hz: float = 1000.0, faults: Faults = Faults(),
                 feedback: str = "motor"):
        if feedback not in FEEDBACK:
            raise ValueError(f"feedback {feedback!r}: one of {FEEDBACK}")
        self.feedback = feedback
        self.bus, self.ids = bus, [int(i) for i in node_ids]
        n = len(self.ids)
        self.tr, self.plant, self.q0, self.dt = transmission, plant, q0, 1.0 / rate_hz
        self.faults = faults
        self._rng = random.Random(faults.seed)
        self._index = {m: i for i, m in enumerate(self.ids)}
        self.tau_motor = np.zeros(n)      # N m, motor side, applied now
        self._queue: list = []            # (due, seq, arbitration id, data) of delayed replies
        self._seq = 0
        self.frames_in = self.frames_out = 0
        self._deadline = [0.0] * n        # s per drive without a command before its watchdog trips, 0: none
        self._cmd_at = [0.0] * n          # now() of the newest command per drive
        self.timeouts = 0                 # times a drive's watchdog removed torque
        self.timeout_after = math.nan     # s from that drive's newest command to the latest of them

    # -- time and plant -----------------------------------------------------------------------
    def start(self) -> None:
        """Back to rest at ``q0``, the clock at zero, no fault injected yet."""
        self.plant.reset(self.q0)
        self._t0 = time.monotonic()
        self._t_plant = 0.0
        self.time_lost = 0.0             # s of plant time skipped after stalls
        self._faulted = False
        self._next_malformed = 0.0

    def now(self) -> float:
        return time.monotonic() - self._t0

    @property
    def silent(self) -> bool:
        return self.now() >= self.faults.silent_at

    def advance(self, t: float) -> None:
        """Step the plant to time t exactly, in steps of at most one period, so a reply
        carries the state at the moment it is sent, as a drive samples it; after a stall the
        arm moves on as the real one would, up to ``MAX_CATCH_UP_S`` (the rest is counted in
        ``time_lost``)."""
        lag = t - self._t_plant
        if lag > MAX_CATCH_UP_S:
            self.time_lost += lag - MAX_CATCH_UP_S
            self._t_plant = t - MAX_CATCH_UP_S
        u = self.tr.torque_to_joint(self.tau_motor)
        while t - self._t_plant > 1e-5:
            h = min(t - self._t_plant, self.dt)
            self.plant.step(u, h)
            self._t_plant += h

    def motor_state(self, i: int) -> tuple[float, float]:
        """Position and velocity a drive reports (rad, rad/s, motor side)."""
        x, at = self.plant.state, 0 if self.feedback == "link" else 4  # q or th in the state
        th, dth = x[at + i], x[at + 2 + i]
        k = self.tr.direction[i] * self.tr.ratio[i]
        return k * th + self.tr.offset[i], k * dth

    # -- the loop -------------------------------------------------------------------------------
    def process(self, timeout: float = 0.0) -> None:
        """Handle every received frame (waiting up to ``timeout`` for the first), inject the
        timed faults, send what is due, and step the plant to now."""
        t = self.now()
        if t >= self.faults.fault_at and not self._faulted:
            self._faulted = True
            self._raise_fault(self.faults.fault_drive)
        msg = self.bus.recv(timeout)
        while msg is not None:
            self.frames_in += 1
            if not (msg.is_error_frame or msg.is_remote_frame or self.silent):
                self._on_frame(msg)
            msg = self.bus.recv(0.0)
        t = self.now()
        self._watchdogs(t)
        self._periodic(t)
        self._malformed(t)
        while self._queue and self._queue[0][0] <= t:
            _, _, cob, data = heapq.heappop(self._queue)
            self._send(cob, data)
        self.advance(t)

    def run(self, duration: float = math.inf, should_stop=lambda: False) -> None:
        end = self.now() + duration
        while self.now() < end and not should_stop():
            self.process(timeout=min(self.dt, 0.01))

    def _send(self, cob: int, data: bytes) -> None:
        if self.silent:
            return
        try:
            self.bus.send(can.Message(arbitration_id=cob, data=data, is_extended_id=False))
            self.frames_out += 1
        except can.CanError:
            pass  # a drive does not stop over a lost frame

    def _reply(self, cob: int, data: bytes) -> None:
        if self.faults.latency > 0:
            self._seq += 1
            heapq.heappush(self._queue, (self.now() + self.faults.latency, self._seq, cob, data))
        else:
            self._send(cob, data)

    def _malformed(self, t: float) -> None:
        if self.faults.malformed_hz <= 0 or t < self._next_malformed:
            return
        self._next_malformed = t + 1.0 / self.faults.malformed_hz
        if self._rng.random() < 0.5:  # a known id with the wrong length
            self._send(self._feedback_id(0), bytes([self.ids[0], 1, 2]))
        else:                          # an id no drive uses
            self._send(0x7F0, bytes(8))

    def _watchdogs(self, t: float) -> None:
        """Each drive's deadline on the master's commands: past it, :meth:`_timed_out`."""
        for i, deadline in enumerate(self._deadline):
            if 0 < deadline < t - self._cmd_at[i] and self._timed_out(i):
                self.timeouts, self.timeout_after = self.timeouts + 1, t - self._cmd_at[i]

    # -- what a protocol provides -------------------------------------------------------------
    def _on_frame(self, msg: can.Message) -> None:
        raise NotImplementedError

    def _raise_fault(self, i: int) -> None:
        """Drive ``i`` faults (:attr:`Faults.fault_at`) as drives of this protocol do."""
        raise NotImplementedError

    def _timed_out(self, i: int) -> bool:
        """Drive ``i`` got no command within its deadline: react; True if it removed torque."""
        raise NotImplementedError

    def _feedback_id(self, i: int) -> int:
        """The arbitration id drive ``i`` sends its feedback with."""
        raise NotImplementedError

    def _periodic(self, t: float) -> None:
        """What a drive sends on its own (heartbeats), at time ``t``."""


# name -> (module, class), imported when first asked for, as python-can's BACKENDS
EMULATORS = {"mit": (".mit_emulator", "MitEmulator"), "cia402": (".cia402_emulator", "Cia402Emulator")}


def emulator_class(protocol: str) -> type[DriveEmulator]:
    """The emulator of ``protocol`` (a key of :data:`EMULATORS`); ValueError naming the known ones."""
    try:
        module, name = EMULATORS[protocol]
    except KeyError:
        raise ValueError(f"protocol {protocol!r}: one of {list(EMULATORS)}") from None
    return getattr(importlib.import_module(module, __package__), name)
