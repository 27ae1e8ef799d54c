"""The CiA 402 drive's communication objects the bridge uses in CST: PDO layouts, COB-IDs and a
generic object dictionary (what a vendor EDS must hold too); shared by master and emulator."""

from __future__ import annotations

import struct

from canopen.objectdictionary import ObjectDictionary, ODArray, ODRecord, ODVariable
from canopen.objectdictionary import datatypes as dt

from . import cia402

RPDO1 = struct.Struct("<Hh")   # controlword, target torque (per mille of rated)
TPDO1 = struct.Struct("<Hi")   # statusword, position actual (increments)
TPDO2 = struct.Struct("<ih")   # velocity actual (drive units), torque actual (per mille)
TPDO3 = struct.Struct("<i")    # additional position actual 0x60E4:01 (link encoder increments), where used
SYNC_ID = 0x080
RPDO1_COM = 0x1400  # RPDO1 communication parameter; sub 5: event timer (deadline), ms
EMCY_RPDO_TIMEOUT = 0x8250
NMT_OPERATIONAL = 5
EMCY_SIZE = 8       # error code, error register, 5 manufacturer bytes

def _var(name, index, sub, data_type, access="rw", default=None, pdo=False) -> ODVariable:
    v = ODVariable(name, index, sub)
    v.data_type, v.access_type, v.default, v.pdo_mappable = data_type, access, default, pdo
    return v


def _record(name, index, members, count_writable=False) -> ODRecord:
    r = ODRecord(name, index)
    for sub, (mname, data_type, default) in enumerate(members):
        access = "rw" if sub or count_writable else "ro"
        r.add_member(_var(mname, index, sub, data_type, access, default))
    return r


def object_dictionary(node_id: int) -> ObjectDictionary:
    """The objects the bridge uses, as a generic CiA 402 drive has them. A vendor EDS
    (``canopen.import_od``) can replace it; it must hold the same objects."""
    od = ObjectDictionary()
    od.node_id = node_id
    for index, name, data_type, access, default, pdo in (
            (0x1000, "Device type", dt.UNSIGNED32, "ro", 0x00020192, False),
            (0x1001, "Error register", dt.UNSIGNED8, "ro", 0, False),
            (0x1017, "Producer heartbeat time", dt.UNSIGNED16, "rw", 0, False),
            (0x603F, "Error code", dt.UNSIGNED16, "ro", 0, False),
            (cia402.CONTROLWORD, "Controlword", dt.UNSIGNED16, "rw", 0, True),
            (cia402.STATUSWORD, "Statusword", dt.UNSIGNED16, "ro", 0, True),
            (cia402.MODES_OF_OPERATION, "Modes of operation", dt.INTEGER8, "rw", 0, False),
            (cia402.MODES_OF_OPERATION_DISPLAY, "Modes of operation display", dt.INTEGER8, "ro", 0, False),
            (cia402.POSITION_ACTUAL, "Position actual value", dt.INTEGER32, "ro", 0, True),
            (cia402.VELOCITY_ACTUAL, "Velocity actual value", dt.INTEGER32, "ro", 0, True),
            (cia402.TARGET_TORQUE, "Target torque", dt.INTEGER16, "rw", 0, True),
            (cia402.MAX_TORQUE, "Max torque", dt.UNSIGNED16, "rw", 1000, False),
            (cia402.RATED_TORQUE, "Motor rated torque", dt.UNSIGNED32, "rw", 0, False),
            (cia402.TORQUE_ACTUAL, "Torque actual value", dt.INTEGER16, "ro", 0, True),
            (cia402.TORQUE_OFFSET, "Torque offset", dt.INTEGER16, "rw", 0, True)):
        od.add_object(_var(name, index, 0, data_type, access, default, pdo))
    extra = ODArray("Additional position actual value", cia402.ADDITIONAL_POSITION_ACTUAL)
    extra.add_member(_var("Highest sub-index", cia402.ADDITIONAL_POSITION_ACTUAL, 0, dt.UNSIGNED8, "ro", 1))
    extra.add_member(_var("1st additional position actual value", cia402.ADDITIONAL_POSITION_ACTUAL, 1,
                          dt.INTEGER32, "ro", 0, True))
    od.add_object(extra)
    od.add_object(_record("Interpolation time period", cia402.INTERPOLATION_PERIOD, (
        ("Highest sub-index", dt.UNSIGNED8, 2), ("Interpolation time units", dt.UNSIGNED8, 1),
        ("Interpolation time index", dt.INTEGER8, -3))))
    for com, mapping, cob in ((0x1400, 0x1600, 0x200), (0x1800, 0x1A00, 0x180), (0x1801, 0x1A01, 0x280),
                              (0x1802, 0x1A02, 0x380)):
        kind = "RPDO" if com < 0x1800 else "TPDO"
        no = (com & 0xFF) + 1
        od.add_object(_record(f"{kind}{no} communication parameter", com, (
            ("Highest sub-index", dt.UNSIGNED8, 5), ("COB-ID", dt.UNSIGNED32, cob + node_id),
            ("Transmission type", dt.UNSIGNED8, 1), ("Inhibit time", dt.UNSIGNED16, 0),
            ("Reserved", dt.UNSIGNED8, 0), ("Event timer", dt.UNSIGNED16, 0))))
        od.add_object(_record(f"{kind}{no} mapping parameter", mapping,
                              [("Number of mapped objects", dt.UNSIGNED8, 0)]
                              + [(f"Mapped object {k}", dt.UNSIGNED32, 0) for k in range(1, 9)],
                              count_writable=True))
    return od
