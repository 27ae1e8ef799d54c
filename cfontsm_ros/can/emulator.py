"""N drives of either protocol on a python-can bus, backed by the cable-driven plant model.

The emulator answers the way the drives do, so bridge + emulator closes the loop the way the
arm does: MIT motors reply to every frame and apply ``kp (p_des - p) + kd (v_des - v) + t_ff``
in motor mode; CiA 402 drives answer SDOs (a ``canopen.LocalNode`` each), follow NMT and the
402 state machine, apply the target torque in operation enabled, and send their TPDOs on every
SYNC and a heartbeat. With ``feedback="motor"`` the drives measure what a motor encoder sees,
the plant's motor angle ``th`` through the transmission; with ``feedback="link"`` they report
a joint-side encoder (as a dual-loop drive does), the link angle ``q`` scaled the same way,
so one transmission setting serves both.

Each drive keeps its own watchdog on the master, as a drive on the arm should: a CiA 402 drive
in NMT operational faults (EMCY 0x8250, torque off) when no RPDO came within RPDO1's event
timer 0x1400:05 (which the master writes), an MIT motor applies zero torque when no frame came
within ``mit_can_timeout`` (the motors' own CAN-timeout setting; the protocol cannot set it)
until the next one. So a stalled master leaves no torque held.

Faults are injected by :class:`Faults`. Times are seconds since :meth:`DriveEmulator.start`.
"""

from __future__ import annotations

import heapq
import math
import random
import time
from dataclasses import dataclass

import can
import canopen
import numpy as np

from ..plant import CableDrivenArm
from . import cia402, mit
from .cia402 import State
from .cia402_drives import EMCY_RPDO_TIMEOUT, RPDO1, RPDO1_COM, SYNC_ID, TPDO1, TPDO2, object_dictionary
from .transmission import Transmission

NMT_CODE = {"OPERATIONAL": 5, "PRE-OPERATIONAL": 127, "STOPPED": 4, "INITIALISING": 0}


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
    def __init__(self, bus: can.BusABC, protocol: str, node_ids, transmission: Transmission,
                 plant: CableDrivenArm, q0=(-math.pi / 2, 0.0), rate_hz: float = 1000.0,
                 mit_ranges=None, mit_reply_id: int = 0, rated_torque_mnm=None,
                 counts_per_rev=None, velocity_factor=None, faults: Faults = Faults(),
                 feedback: str = "motor", mit_can_timeout: float = 0.0):
        if protocol not in ("mit", "cia402"):
            raise ValueError(f"protocol {protocol!r}: one of 'mit', 'cia402'")
        if feedback not in ("motor", "link"):
            raise ValueError(f"feedback {feedback!r}: one of 'motor', 'link'")
        self._fb = 4 if feedback == "motor" else 0   # index of th or q in the plant state
        self.bus, self.protocol, self.ids = bus, protocol, [int(i) for i in node_ids]
        n = len(self.ids)
        self.tr, self.plant, self.q0, self.dt = transmission, plant, q0, 1.0 / rate_hz
        self.faults = faults
        self._rng = random.Random(faults.seed)
        self._index = {m: i for i, m in enumerate(self.ids)}
        self.tau_motor = np.zeros(n)      # N m, motor side, applied now
        self._zero = np.zeros(n)          # MIT set-zero offsets, rad motor side
        self._queue: list = []            # (due, seq, arbitration id, data) of delayed replies
        self._seq = 0
        self.frames_in = self.frames_out = 0
        # s per drive, 0: none; CiA 402: as the master writes 0x1400:05 (see _on_write)
        self._deadline = [float(mit_can_timeout) if protocol == "mit" else 0.0] * n
        self._cmd_at = [0.0] * n          # now() of the newest command per drive
        self.timeouts = 0                 # times a drive's watchdog removed torque
        self.timeout_after = math.nan     # s from that drive's newest command to the latest of them
        if protocol == "mit":
            self.ranges = list(mit_ranges or [mit.MitRanges()] * n)
            self.reply_id = mit_reply_id
            self._motor_mode = [False] * n
            self._cmd = [(0.0, 0.0, 0.0, 0.0, 0.0)] * n
        else:
            self.rated = list(rated_torque_mnm or [1000] * n)
            self.rad_per_count = 2 * math.pi / np.asarray(counts_per_rev or [4096] * n, float)
            self.velocity_factor = np.asarray(velocity_factor or [2 * math.pi / 60] * n, float)
            self.network = canopen.Network(bus)
            self.nodes = []
            for i, nid in enumerate(self.ids):
                node = canopen.LocalNode(nid, object_dictionary(nid))
                node._write_callbacks.remove(node.nmt.on_write)  # the emulator beats itself
                node.add_write_callback(lambda index, subindex, od, data, i=i: self._on_write(i, index, subindex, data))
                self.network.add_node(node)
                node.sdo[cia402.RATED_TORQUE].raw = self.rated[i]
                self.nodes.append(node)
                self.network.subscribe(0x200 + nid, self._on_rpdo)
            self.network.subscribe(SYNC_ID, self._on_sync)
            self._state = [State.SWITCH_ON_DISABLED] * n
            self._cw = [0] * n
            self._target = [0] * n
            self._beat_at = [0.0] * n
        self.start()

    # -- time and plant -----------------------------------------------------------------------
    def start(self) -> None:
        self.plant.reset(self.q0)
        self._t0 = time.monotonic()
        self._t_plant = 0.0
        self.time_lost = 0.0             # s of plant time skipped after stalls
        self._faulted = False
        self._dead: set[int] = set()    # MIT motors that faulted: deaf and mute
        self._next_malformed = 0.0
        if self.protocol == "cia402":
            for node in self.nodes:
                node.nmt.state = "PRE-OPERATIONAL"   # boot-up, as after power-on

    def now(self) -> float:
        return time.monotonic() - self._t0

    @property
    def silent(self) -> bool:
        return self.now() >= self.faults.silent_at

    def advance(self, t: float) -> None:
        """Step the plant to time t exactly, in steps of at most one period, so a reply
        carries the state at the moment it is sent, as a drive samples it. A stall longer
        than 50 ms is not caught up (counted in ``time_lost``)."""
        lag = t - self._t_plant
        if lag > 0.05:
            self.time_lost += lag - 0.05
            self._t_plant = t - 0.05
        u = self.tr.torque_to_joint(self.tau_motor)
        while t - self._t_plant > 1e-5:
            h = min(t - self._t_plant, self.dt)
            self.plant.step(u, h)
            self._t_plant += h

    def motor_state(self, i: int) -> tuple[float, float]:
        """Position and velocity a drive reports (rad, rad/s, motor side)."""
        th, dth = self.plant._x[self._fb + i], self.plant._x[self._fb + 2 + i]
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
        if self.protocol == "cia402":
            self._heartbeats(t)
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
        nid = self.ids[0]
        if self._rng.random() < 0.5:  # a known id with the wrong length
            cob = self.reply_id if self.protocol == "mit" else 0x180 + nid
            self._send(cob, bytes([nid, 1, 2]))
        else:                          # an id no drive uses
            self._send(0x7F0, bytes(8))

    def _raise_fault(self, i: int) -> None:
        if self.protocol == "mit":
            self._motor_mode[i] = False
            self.tau_motor[i] = 0.0
            self._dead.add(i)
        else:
            self._state[i] = State.FAULT
            self.tau_motor[i] = 0.0
            self.nodes[i].emcy.send(self.faults.emcy_code, 0x03)

    def _watchdogs(self, t: float) -> None:
        """Each drive's deadline on the master's commands (see the module docstring)."""
        for i, deadline in enumerate(self._deadline):
            if not 0 < deadline < t - self._cmd_at[i]:
                continue
            if self.protocol == "mit":
                if self._motor_mode[i] and self.tau_motor[i] != 0.0:
                    self.timeouts, self.timeout_after = self.timeouts + 1, t - self._cmd_at[i]
                    self.tau_motor[i] = 0.0
            # only in operation enabled; in NMT pre-operational PDOs and their deadline do not apply
            elif self._state[i] is State.OPERATION_ENABLED and self.nmt(i) == "OPERATIONAL":
                self.timeouts, self.timeout_after = self.timeouts + 1, t - self._cmd_at[i]
                self._state[i] = State.FAULT
                self.tau_motor[i] = 0.0
                if not self.silent:  # a drive cut off the bus faults all the same, unheard
                    self.nodes[i].emcy.send(EMCY_RPDO_TIMEOUT, 0x11)  # communication error

    def _on_write(self, i: int, index: int, subindex: int, data: bytes) -> None:
        """An SDO write from the master: keep RPDO1's event timer (ms) as drive i's deadline;
        a mode of operation written is the mode shown (0x6061) from then on."""
        if (index, subindex) == (RPDO1_COM, 5):
            self._deadline[i] = int.from_bytes(data, "little") * 1e-3
        elif (index, subindex) == (cia402.MODES_OF_OPERATION, 0):
            self.nodes[i].set_data(cia402.MODES_OF_OPERATION_DISPLAY, 0, data)

    # -- MIT --------------------------------------------------------------------------------------
    def _on_frame(self, msg: can.Message) -> None:
        if self.protocol == "cia402":
            self.network.notify(msg.arbitration_id, msg.data, msg.timestamp)
            return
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

    # -- CiA 402 ----------------------------------------------------------------------------------
    def nmt(self, i: int) -> str:
        return self.nodes[i].nmt.state

    def _on_rpdo(self, cob_id, data, timestamp) -> None:
        i = self._index[cob_id - 0x200]
        if len(data) == RPDO1.size and self.nmt(i) == "OPERATIONAL":
            self._cmd_at[i] = self.now()
            cw, self._target[i] = RPDO1.unpack(data)
            self._state[i] = cia402.drive_transition(self._state[i], cw, self._cw[i])
            self._cw[i] = cw

    def _on_sync(self, cob_id, data, timestamp) -> None:
        self.advance(self.now())
        for i, nid in enumerate(self.ids):
            node = self.nodes[i]
            if self.nmt(i) != "OPERATIONAL":
                continue
            cst = node.sdo[cia402.MODES_OF_OPERATION_DISPLAY].raw == cia402.MODE_CST
            if self._state[i] is State.OPERATION_ENABLED and cst:
                limit = node.sdo[cia402.MAX_TORQUE].raw
                per_mille = max(-limit, min(limit, self._target[i]))
                self.tau_motor[i] = cia402.permille_to_torque(per_mille, self.rated[i])
            else:
                self.tau_motor[i] = 0.0
            if self._rng.random() < self.faults.drop_fraction:
                continue
            p, v = self.motor_state(i)
            torque = round(self.tau_motor[i] * 1e6 / self.rated[i])
            self._reply(0x180 + nid, TPDO1.pack(cia402.statusword(self._state[i]),
                                                round(p / self.rad_per_count[i])))
            self._reply(0x280 + nid, TPDO2.pack(round(v / self.velocity_factor[i]), torque))

    def _heartbeats(self, t: float) -> None:
        for i, node in enumerate(self.nodes):
            period = node.sdo[0x1017].raw * 1e-3
            if period > 0 and t - self._beat_at[i] >= period:
                self._beat_at[i] = t
                self._send(0x700 + self.ids[i], bytes([NMT_CODE.get(self.nmt(i), 0)]))

    def rpdo_mapping(self, i: int) -> list[int]:
        """The RPDO1 mapping entries the master wrote (0x1600), for checks."""
        node = self.nodes[i]
        return [node.sdo[0x1600][k].raw for k in range(1, node.sdo[0x1600][0].raw + 1)]


