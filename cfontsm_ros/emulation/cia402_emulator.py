"""CiA 402 drives in cyclic synchronous torque (CST) as the bridge sees them on the bus.

Each drive answers SDOs (a ``canopen.LocalNode``), follows NMT and the 402 state machine,
applies the target torque in operation enabled, and sends its TPDOs on every SYNC and a
heartbeat; with ``feedback="both"`` TPDO3 too, where the master mapped it: the link angle as
its second encoder's (0x60E4:01). Its watchdog: in NMT operational, a drive faults (EMCY
0x8250, torque off) when no RPDO came within RPDO1's event timer 0x1400:05, which the master
writes. A fault (:attr:`Faults.fault_at`) is the 402 fault state with an EMCY.
"""

from __future__ import annotations

import math

import can
import canopen
import numpy as np

from ..can import cia402
from ..can.cia402 import State
from ..can.cia402_objects import EMCY_RPDO_TIMEOUT, RPDO1, RPDO1_COM, SYNC_ID, TPDO1, TPDO2, TPDO3, object_dictionary
from .emulator import DriveEmulator, Faults

NMT_CODE = {"OPERATIONAL": 5, "PRE-OPERATIONAL": 127, "STOPPED": 4, "INITIALISING": 0}
HEARTBEAT_TIME = 0x1017


class Cia402Emulator(DriveEmulator):
    protocol = "cia402"

    def __init__(self, bus: can.BusABC, node_ids, transmission, plant, q0=(-math.pi / 2, 0.0),
                 rate_hz: float = 1000.0, faults: Faults = Faults(), feedback: str = "motor", *,
                 rated_torque_mnm=None, counts_per_rev=None, velocity_factor=None, link_counts_per_rev=None):
        """``rated_torque_mnm``: 0x6076 per drive (mN m); ``counts_per_rev``: 0x6064 increments
        per motor turn; ``velocity_factor``: rad/s per unit of 0x606C (default rpm);
        ``link_counts_per_rev``: 0x60E4:01 increments per joint turn (feedback both; default 2^19)."""
        super().__init__(bus, node_ids, transmission, plant, q0, rate_hz, faults, feedback)
        n = len(self.ids)
        self.rated = list(rated_torque_mnm or [1000] * n)
        self.rad_per_count = 2 * math.pi / np.asarray(counts_per_rev or [4096] * n, float)
        self.velocity_factor = np.asarray(velocity_factor or [2 * math.pi / 60] * n, float)
        self.rad_per_link_count = 2 * math.pi / np.asarray(link_counts_per_rev or [2 ** 19] * n, float)
        self.network = canopen.Network(bus)
        self.nodes = []
        for i, nid in enumerate(self.ids):
            node = canopen.LocalNode(nid, object_dictionary(nid))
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
        self._link_mapped = [False] * n   # TPDO3 (the link encoder) mapped by the master
        self.start()

    def start(self) -> None:
        super().start()
        for node in self.nodes:
            node.nmt.state = "PRE-OPERATIONAL"   # boot-up, as after power-on

    def nmt(self, i: int) -> str:
        return self.nodes[i].nmt.state

    def _feedback_id(self, i: int) -> int:
        return 0x180 + self.ids[i]

    def _on_frame(self, msg: can.Message) -> None:
        self.network.notify(msg.arbitration_id, msg.data, msg.timestamp)

    def _raise_fault(self, i: int) -> None:
        self._state[i] = State.FAULT
        self.tau_motor[i] = 0.0
        self.nodes[i].emcy.send(self.faults.emcy_code, 0x03)

    def _timed_out(self, i: int) -> bool:
        # only in operation enabled; in NMT pre-operational PDOs and their deadline do not apply
        if not (self._state[i] is State.OPERATION_ENABLED and self.nmt(i) == "OPERATIONAL"):
            return False
        self._state[i] = State.FAULT
        self.tau_motor[i] = 0.0
        if not self.silent:  # a drive cut off the bus faults all the same, unheard
            self.nodes[i].emcy.send(EMCY_RPDO_TIMEOUT, 0x11)  # communication error
        return True

    def _on_write(self, i: int, index: int, subindex: int, data: bytes) -> None:
        """An SDO write from the master: keep RPDO1's event timer (ms) as drive i's deadline;
        a mode of operation written is the mode shown (0x6061) from then on; TPDO3's mapping
        (the link encoder's) is noted; a heartbeat time is kept, and sent by :meth:`_periodic`
        (canopen's own heartbeat thread could not go silent with the drive)."""
        if (index, subindex) == (RPDO1_COM, 5):
            self._deadline[i] = int.from_bytes(data, "little") * 1e-3
        elif (index, subindex) == (cia402.MODES_OF_OPERATION, 0):
            self.nodes[i].set_data(cia402.MODES_OF_OPERATION_DISPLAY, 0, data)
        elif (index, subindex) == (0x1A02, 0):
            self._link_mapped[i] = int.from_bytes(data, "little") > 0
        elif index == HEARTBEAT_TIME:
            self.nodes[i].nmt.stop_heartbeat()  # started by canopen's own write callback, just before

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
            if self.feedback == "both" and self._link_mapped[i]:  # the link encoder, mapped by the master
                q = self.plant.state[i]
                self._reply(0x380 + nid, TPDO3.pack(round(q / self.rad_per_link_count[i])))

    def _periodic(self, t: float) -> None:
        for i, node in enumerate(self.nodes):
            period = node.sdo[HEARTBEAT_TIME].raw * 1e-3
            if period > 0 and t - self._beat_at[i] >= period:
                self._beat_at[i] = t
                self._send(0x700 + self.ids[i], bytes([NMT_CODE.get(self.nmt(i), 0)]))

    def rpdo_mapping(self, i: int) -> list[int]:
        """The RPDO1 mapping entries the master wrote (0x1600), for checks."""
        node = self.nodes[i]
        return [node.sdo[0x1600][k].raw for k in range(1, node.sdo[0x1600][0].raw + 1)]
