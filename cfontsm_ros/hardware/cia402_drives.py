"""CANopen CiA 402 drives in cyclic synchronous torque (CST) mode on a python-can bus.

Start-up (blocking, through the ``canopen`` library): NMT pre-operational; SDO reads of the
rated torque 0x6076; SDO writes of modes of operation 0x6060 = 10 and torque offset 0x60B2 = 0
(read back), a read of the mode display 0x6061 (must be 10), the interpolation period 0x60C2,
max torque 0x6072, the heartbeat period 0x1017; PDO maps and RPDO1's event timer 0x1400:05
(the drive's deadline for commands, read back); NMT operational. Then the
receive thread stops and every cycle drains the bus itself, so nothing runs behind the cycle:

- RPDO1 (0x200 + id, master to drive): controlword 0x6040 (U16), target torque 0x6071 (I16)
- TPDO1 (0x180 + id, on every SYNC): statusword 0x6041 (U16), position actual 0x6064 (I32)
- TPDO2 (0x280 + id, on every SYNC): velocity actual 0x606C (I32), torque actual 0x6077 (I16)
- TPDO3 (0x380 + id, on every SYNC), with a link encoder on the drive's second input
  (``link_counts_per_rev``): additional position actual value 0x60E4:01 (I32)
- SYNC (0x080) once a cycle, after the RPDOs; EMCY (0x080 + id) and heartbeat (0x700 + id)

The 402 state machine moves one step per cycle (:func:`cia402.next_controlword`). A drive
fault or an EMCY is latched in ``faults`` until :meth:`reset_faults`, which also sends
fault-reset edges to the drives in a 402 fault state then, until each is first seen out of
fault; one still in fault RESET_WINDOW s later is latched again, and a fault seen after (or on
another drive) latches as always. The bridge never resets a drive fault on its own.
"""

from __future__ import annotations

import math
import struct
import time

import can
import canopen
import numpy as np

from ..can import cia402
from ..can.cia402 import State
from ..can.cia402_objects import (
    EMCY_SIZE,
    NMT_OPERATIONAL,
    RPDO1,
    RPDO1_COM,
    SYNC_ID,
    TPDO1,
    TPDO2,
    TPDO3,
    object_dictionary,
)
from .drives import Drives

# s a drive gets to leave fault after reset_faults(): one leaves within ms of the reset edge;
# 0.5 s also covers a stall of a few hundred ms of this process, the bus or the emulated drives,
# as a loaded host can have. Meanwhile no torque goes out (the bridge needs every drive enabled).
RESET_WINDOW = 0.5
STOP_TRIES = 3      # sends of each disable frame, and of the SYNC after them, at stop()
FAULT_STATES = (State.FAULT, State.FAULT_REACTION_ACTIVE)


class Cia402Drives(Drives):
    protocol = "cia402"

    def __init__(self, bus: can.BusABC, node_ids, counts_per_rev, velocity_factor,
                 torque_limit, rate_hz: float, heartbeat_ms: int = 100, eds: str = "",
                 drive_timeout_ms: int = 0, link_counts_per_rev=None):
        """``counts_per_rev``: position increments per motor turn; ``velocity_factor``: rad/s
        per unit of 0x606C; ``torque_limit``: N m per motor, written to 0x6072 so the drive
        enforces it too; ``eds``: a vendor EDS file, or empty for :func:`object_dictionary`;
        ``drive_timeout_ms``: written to RPDO1's event timer 0x1400:05 (CiA 301 deadline
        monitoring: the drive signals EMCY 0x8250 when no RPDO came for that long, and reacts
        as its fault reaction is set), 0 leaves it alone; ``link_counts_per_rev``: 0x60E4:01
        increments per joint turn of a link encoder each drive reads (negative: it counts against
        the joint; zero at the joint's zero), None: none."""
        super().__init__(bus, node_ids)
        n = len(self.ids)
        self.rad_per_count = 2 * math.pi / np.asarray(counts_per_rev, float)
        self.velocity_factor = np.asarray(velocity_factor, float)
        self.torque_limit = np.asarray(torque_limit, float)
        if self.rad_per_count.shape != (n,) or self.velocity_factor.shape != (n,) or self.torque_limit.shape != (n,):
            raise ValueError("counts_per_rev, velocity_factor and torque_limit need one value per drive")
        self.rate_hz, self.heartbeat_ms, self.eds = rate_hz, int(heartbeat_ms), eds
        self.interpolation = cia402.interpolation_period(rate_hz)   # 0x60C2 (ValueError: not exact)
        self.drive_timeout_ms = int(drive_timeout_ms)
        self.link_rad_per_count = None
        if link_counts_per_rev is not None:
            counts = np.asarray(link_counts_per_rev, float)
            if counts.shape != (n,) or not (np.isfinite(counts) & (counts != 0)).all():
                raise ValueError(f"link_counts_per_rev = {list(link_counts_per_rev)}: one non-zero value per drive")
            self.link_rad_per_count = 2 * math.pi / counts
            self.link_position, self.link_stamp = np.zeros(n), np.full(n, math.nan)
        self.rated_mnm = [0] * n
        self.network = canopen.Network(bus)
        self.nodes = []
        self._index = {}                   # TPDO COB-ID -> drive
        self._emcy = {}                    # EMCY COB-ID -> drive
        self._expect = {}                  # COB-ID the cycle expects -> (what, data bytes)
        self._status = [None] * n          # newest statusword, None before the first TPDO1
        self._cw = [cia402.DISABLE_VOLTAGE] * n
        self._syncs = 0                    # SYNCs sent
        self._parts = [(-1, 0)] * n        # (SYNCs sent, TPDO bits seen since) of the sample in the making
        self._whole = 0b111 if self.link_rad_per_count is not None else 0b11  # TPDO1, 2 (and 3)
        self._resetting = [False] * n      # in fault at reset_faults(), not yet seen out of it
        self._reset_at: float | None = None  # first poll after reset_faults(), time.monotonic()
        self._reset_cause = [""] * n       # each drive's fault before the reset
        self.heartbeat_at = np.full(n, -math.inf)  # time.monotonic() of the newest heartbeat
        self.nmt_state = [None] * n        # newest heartbeat state byte
        self.last_emcy = [""] * n
        self.heartbeat_timeout = 3e-3 * self.heartbeat_ms
        self._now = self._started = -math.inf
        self._nmt_start_sent = math.inf

    @classmethod
    def from_config(cls, bus, config, torque_limit, rate_hz, feedback="link"):
        return cls(bus, config.node_ids, config.counts_per_rev, config.velocity_factor, torque_limit,
                   rate_hz, config.heartbeat_ms, config.eds, config.drive_timeout_ms,
                   config.link_counts_per_rev if feedback == "both" else None)

    # -- start-up ---------------------------------------------------------------------------
    def start(self, sdo_timeout: float = 0.5) -> None:
        net = self.network
        net.notifier = can.Notifier(self.bus, net.listeners, 0.05)
        try:
            for i, nid in enumerate(self.ids):
                od = canopen.import_od(self.eds, nid) if self.eds else object_dictionary(nid)
                node = net.add_node(canopen.RemoteNode(nid, od))
                node.sdo.RESPONSE_TIMEOUT = sdo_timeout
                self.nodes.append(node)
                self._configure(i, node)
        except (canopen.SdoCommunicationError, canopen.SdoAbortedError) as exc:
            raise RuntimeError(f"CiA 402 drive {nid}: start-up SDO failed: {exc}") from exc
        finally:
            net.notifier.stop(1.0)
            net.notifier = None
        for i, nid in enumerate(self.ids):
            net.subscribe(0x180 + nid, self._on_tpdo1)
            net.subscribe(0x280 + nid, self._on_tpdo2)
            self.nodes[i].nmt.add_heartbeat_callback(lambda state, i=i: self._on_heartbeat(i, state))
            self.nodes[i].emcy.add_callback(lambda e, i=i: self._on_emcy(i, e))
            self._index[0x180 + nid] = self._index[0x280 + nid] = self._index[0x380 + nid] = i
            self._emcy[0x080 + nid] = i
            self._expect.update({0x180 + nid: ("TPDO1", TPDO1.size), 0x280 + nid: ("TPDO2", TPDO2.size),
                                 0x080 + nid: ("EMCY", EMCY_SIZE), 0x700 + nid: ("a heartbeat", 1)})
            if self.link_rad_per_count is not None:
                net.subscribe(0x380 + nid, self._on_tpdo3)
                self._expect[0x380 + nid] = ("TPDO3", TPDO3.size)
        self._nmt_start_sent = time.time()  # heartbeats sent before it still say pre-operational
        for node in self.nodes:
            node.nmt.state = "OPERATIONAL"
        self._started = time.monotonic()

    def _configure(self, i: int, node) -> None:
        node.nmt.state = "PRE-OPERATIONAL"
        rated = node.sdo[cia402.RATED_TORQUE].raw
        if rated <= 0:
            raise RuntimeError(f"CiA 402 drive {node.id}: motor rated torque 0x6076 = {rated} mN m")
        self.rated_mnm[i] = rated
        node.sdo[cia402.MODES_OF_OPERATION].raw = cia402.MODE_CST
        # a torque offset left in the drive is added to every target torque, zero included
        self._write_checked(node, cia402.TORQUE_OFFSET, 0, struct.pack("<h", 0), "torque offset 0x60B2 = 0")
        self._check_mode(node)
        mantissa, exponent = self.interpolation
        node.sdo[cia402.INTERPOLATION_PERIOD][1].raw = mantissa
        node.sdo[cia402.INTERPOLATION_PERIOD][2].raw = exponent
        node.sdo[cia402.MAX_TORQUE].raw = min(65535, round(self.torque_limit[i] * 1e6 / rated))
        node.sdo[0x1017].raw = self.heartbeat_ms
        maps = [(node.rpdo, 1, 0x200, ((cia402.CONTROLWORD, 0), (cia402.TARGET_TORQUE, 0))),
                (node.tpdo, 1, 0x180, ((cia402.STATUSWORD, 0), (cia402.POSITION_ACTUAL, 0))),
                (node.tpdo, 2, 0x280, ((cia402.VELOCITY_ACTUAL, 0), (cia402.TORQUE_ACTUAL, 0)))]
        if self.link_rad_per_count is not None:
            maps.append((node.tpdo, 3, 0x380, ((cia402.ADDITIONAL_POSITION_ACTUAL, 1),)))
        for pdo, no, cob, objects in maps:
            m = pdo[no]
            m.clear()
            for index, sub in objects:
                m.add_variable(index, sub)
            m.cob_id, m.trans_type, m.enabled = cob + node.id, 1, True
            m.save()
            m.pdo_node.network.unsubscribe(m.cob_id, m.on_message)  # the cycle decodes these itself
        if self.drive_timeout_ms:
            # the drive's own watchdog: if this process stalls, the drive signals it (EMCY
            # 0x8250) and, as its fault reaction is set, removes torque
            self._write_checked(node, RPDO1_COM, 5, struct.pack("<H", self.drive_timeout_ms),
                                f"RPDO1 event timer 0x1400:05 = {self.drive_timeout_ms} ms",
                                "; drive_timeout_ms: 0 runs without it")

    @staticmethod
    def _write_checked(node, index: int, sub: int, value: bytes, what: str, hint: str = "") -> None:
        """Write an object by raw SDO (whatever the EDS holds) and read it back; a drive that
        does not take it stops the start-up, naming the object."""
        try:
            node.sdo.download(index, sub, value)
            back = node.sdo.upload(index, sub)
        except (canopen.SdoAbortedError, canopen.SdoCommunicationError) as exc:
            back = str(exc)
        if back != value:
            raise RuntimeError(f"CiA 402 drive {node.id}: {what} not taken ({back!r}){hint}")

    @staticmethod
    def _check_mode(node, tries: int = 5, wait: float = 0.02) -> None:
        """The modes of operation display 0x6061 must show CST (10) before the first enable;
        a drive may take a moment to switch (up to ``tries`` reads, ``wait`` s apart)."""
        for _ in range(tries):
            try:
                shown = struct.unpack("<b", node.sdo.upload(cia402.MODES_OF_OPERATION_DISPLAY, 0)[:1])[0]
            except (canopen.SdoAbortedError, canopen.SdoCommunicationError) as exc:
                shown = str(exc)
            if shown == cia402.MODE_CST:
                return
            time.sleep(wait)
        raise RuntimeError(f"CiA 402 drive {node.id}: modes of operation display 0x6061 = {shown!r} after "
                           f"writing 0x6060 = {cia402.MODE_CST} (CST): the drive did not switch to CST")

    # -- frames -----------------------------------------------------------------------------
    def poll(self, now: float) -> None:
        """Take the frames, then latch what the drives report: a lost heartbeat, a fault
        (after a reset: still in fault RESET_WINDOW s later), an invalid statusword."""
        self._now = now
        if self._reset_at is None:
            self._reset_at = now
        super().poll(now)
        for i in range(len(self.ids)):
            silent = now - max(self.heartbeat_at[i], self._started)
            if self.heartbeat_ms and silent > self.heartbeat_timeout and not self.faults[i]:
                self.faults[i] = f"drive {self.ids[i]}: no heartbeat for {silent * 1e3:.0f} ms"
            sw = self._status[i]
            if sw is None:
                continue
            st = _state(sw)
            faulted = st in FAULT_STATES
            if self._resetting[i]:
                # the newest statusword may still be from before the reset edge
                if faulted and now - self._reset_at <= RESET_WINDOW:
                    continue
                self._resetting[i] = False   # out of fault: a fault from now on latches
                if faulted and not self.faults[i]:
                    before = f"; before it: {self._reset_cause[i]}" if self._reset_cause[i] else ""
                    self.faults[i] = (f"drive {self.ids[i]} still in fault (statusword 0x{sw:04X}) "
                                      f"{RESET_WINDOW * 1e3:.0f} ms after the fault reset{before}")
            if faulted and not self.faults[i]:
                emcy = f", {self.last_emcy[i]}" if self.last_emcy[i] else ""
                self.faults[i] = f"drive {self.ids[i]} in fault (statusword 0x{sw:04X}){emcy}"
            elif st is None:
                self.faults[i] = f"drive {self.ids[i]}: statusword 0x{sw:04X} is no CiA 402 state"

    def _on_frame(self, msg: can.Message, now: float) -> None:
        """Hand an expected frame of the right length to ``canopen`` (which unpacks EMCY and
        heartbeat without checking it). A malformed EMCY is a fault: the drive reported an
        error that cannot be read. Other malformed frames are counted and dropped: losing a
        PDO or a heartbeat is watched anyway (feedback and heartbeat timeouts)."""
        cob, size = msg.arbitration_id, len(msg.data)
        expect = self._expect.get(cob)
        if expect is None:
            self._unexpected(msg, "no drive's id")
        elif size == expect[1]:
            self.network.notify(cob, msg.data, msg.timestamp)
        elif cob in self._emcy:
            i = self._emcy[cob]
            self.faults[i] = (f"drive {self.ids[i]}: malformed EMCY 0x{cob:03X} with {size} data bytes "
                              f"[{msg.data.hex(' ')}] (CiA 301: {EMCY_SIZE}), its error cannot be read")
        else:
            self._unexpected(msg, f"{expect[0]} has {expect[1]} data bytes")

    def _on_tpdo1(self, cob_id, data, timestamp) -> None:
        i = self._index[cob_id]
        self._status[i], counts = TPDO1.unpack(data)
        self.position[i] = counts * self.rad_per_count[i]
        self._part(i, 0b001, timestamp)

    def _on_tpdo2(self, cob_id, data, timestamp) -> None:
        i = self._index[cob_id]
        vel, tq = TPDO2.unpack(data)
        self.velocity[i] = vel * self.velocity_factor[i]
        self.torque[i] = cia402.permille_to_torque(tq, self.rated_mnm[i])
        self._part(i, 0b010, timestamp)

    def _on_tpdo3(self, cob_id, data, timestamp) -> None:
        i = self._index[cob_id]
        self.link_position[i] = TPDO3.unpack(data)[0] * self.link_rad_per_count[i]
        self._part(i, 0b100, timestamp)

    def _part(self, i: int, bit: int, timestamp: float) -> None:
        """A sample is complete, and fresh, once its TPDOs came in the order a drive sends them
        on a SYNC (TPDO1 first) between the same two SYNCs of ours: with one lost, statusword
        and position, velocity and torque, or the link angle would freeze unseen, and a late
        part of the reply before would mix two instants (the link's and the motor's angles a
        cycle apart would read as the cable's deflection)."""
        sync, seen = self._parts[i]
        if bit == 0b001:
            sync, seen = self._syncs, 0
        elif sync != self._syncs or seen != bit - 1:
            self._parts[i] = (-1, 0)
            return
        seen |= bit
        if seen != self._whole:
            self._parts[i] = (sync, seen)
            return
        self._parts[i] = (-1, 0)
        self.received_at[i] = self._now
        self.stamp = timestamp
        self.frames_in[i] += 1
        if self.link_stamp is not None:
            self.link_stamp[i] = timestamp

    def _on_heartbeat(self, i: int, state: int) -> None:
        if (self.nodes[i].nmt.timestamp or 0.0) < self._nmt_start_sent:
            return
        self.heartbeat_at[i] = self._now
        self.nmt_state[i] = state
        if state != NMT_OPERATIONAL and not self.faults[i]:
            names = {0: "boot-up", 4: "stopped", 127: "pre-operational"}
            self.faults[i] = f"drive {self.ids[i]} left NMT operational ({names.get(state, state)})"

    def _on_emcy(self, i: int, e) -> None:
        if e.code & 0xFF00 == 0:  # error reset
            return
        self.last_emcy[i] = f"EMCY 0x{e.code:04X} {e.get_desc()} (register 0x{e.register:02X})"
        self.faults[i] = f"drive {self.ids[i]}: {self.last_emcy[i]}"

    # -- commands ---------------------------------------------------------------------------
    def send(self, torque: np.ndarray, enable: bool) -> None:
        for i, nid in enumerate(self.ids):
            sw = self._status[i]
            st = _state(sw) or State.NOT_READY
            if st in FAULT_STATES:
                # fault-reset edges only within the window after reset_faults(), never on our own
                cw = cia402.next_controlword(st, True, self._cw[i]) if self._resetting[i] else cia402.DISABLE_VOLTAGE
            else:
                cw = cia402.next_controlword(st, enable, self._cw[i])
            raw = 0
            if enable and st is State.OPERATION_ENABLED:
                raw = cia402.torque_to_permille(float(torque[i]), self.rated_mnm[i])[0]
            self._cw[i] = cw
            self._send(0x200 + nid, RPDO1.pack(cw, raw))
        self._send(SYNC_ID, b"")
        self._syncs += 1

    def enabled(self) -> list[bool]:
        return [_state(sw) is State.OPERATION_ENABLED for sw in self._status]

    def state(self, i: int) -> str:
        sw = self._status[i]
        if sw is None:
            return "no statusword yet"
        st = _state(sw)
        return st.value if st else f"invalid statusword 0x{sw:04X}"

    def diagnostics(self, i: int) -> dict:
        return {"last_emcy": self.last_emcy[i] or "none"}

    def reset_faults(self) -> None:
        """Clear the latched faults; send fault-reset edges to the drives in a 402 fault state
        now, until each is first seen out of fault or for RESET_WINDOW s; one still in fault
        then is latched again, with the cause it had before."""
        n = len(self.ids)
        self._reset_cause = list(self.faults)
        self._resetting = [_state(sw) in FAULT_STATES for sw in self._status]
        self._reset_at = None
        super().reset_faults()
        self.last_emcy = [""] * n

    def stop(self) -> str:
        """Disable (controlword 0x00, zero torque, then a SYNC: RPDO1 is synchronous), then NMT
        pre-operational, where PDOs (and their deadline) no longer apply, so the drives do not
        fault on the commands stopping. Only a drive whose disable went out (STOP_TRIES tries)
        is switched: any other stays operational, so its RPDO deadline faults it; returns
        which, or an empty string."""
        sent = [any(self._send(0x200 + nid, RPDO1.pack(cia402.DISABLE_VOLTAGE, 0)) for _ in range(STOP_TRIES))
                for nid in self.ids]
        if not any(self._send(SYNC_ID, b"") for _ in range(STOP_TRIES)):
            sent = [False] * len(self.ids)
        for i, (node, ok) in enumerate(zip(self.nodes, sent)):
            if ok:
                try:
                    node.nmt.state = "PRE-OPERATIONAL"
                except can.CanError as exc:  # disabled, but its NMT command did not go out
                    self.bus_error, sent[i] = f"python-can send error (NMT): {exc}", False
        left = [nid for nid, ok in zip(self.ids, sent) if not ok]
        if not left:
            return ""
        watch = (f"its RPDO deadline ({self.drive_timeout_ms} ms) faults it" if self.drive_timeout_ms
                 else "no RPDO deadline (drive_timeout_ms 0): it may keep its last torque")
        return f"CiA 402 drive(s) {left}: disable not sent ({self.bus_error}), left NMT operational; {watch}"


def _state(statusword: int | None) -> State | None:
    """The state a statusword reports; None before the first one or for an invalid one."""
    if statusword is None:
        return None
    try:
        return cia402.state(statusword)
    except ValueError:
        return None
