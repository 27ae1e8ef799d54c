"""The hardware parameters shared by ``bridge`` and ``drive_emulator`` (bus, protocol, drives,
transmissions), read into a :class:`HardwareConfig`. Declared read-only: a change of wiring is a
restart, never a live edit."""

from __future__ import annotations

import math

from ..can import mit
from ..hardware.config import HardwareConfig
from ..hardware.drives import PROTOCOLS
from ..hardware.transmission import Transmission
from .common import descriptor


def declare_hardware(node) -> HardwareConfig:
    """Declare the hardware parameters on ``node``; ValueError naming a bad one."""
    def p(name, value, doc, **kw):
        return node.declare_parameter(name, value, descriptor(doc, read_only=True, **kw)).value

    protocol = p("protocol", "mit", "drive protocol", constraints=f"one of {list(PROTOCOLS)}")
    if protocol not in PROTOCOLS:
        raise ValueError(f"parameter 'protocol' = {protocol!r}: one of {list(PROTOCOLS)}")
    interface = p("can.interface", "socketcan", "python-can interface (socketcan, virtual, remote, ...)")
    channel = p("can.channel", "can0", "python-can channel")
    bitrate = p("can.bitrate", 1000000, "bit/s (ignored by virtual and remote)")
    joints = list(p("joints", ["joint1", "joint2"], "joint names, one per drive"))
    n = len(joints)
    ids = list(p("node_ids", [1, 2], "CAN node id (CiA 402) or motor id (MIT) per joint"))
    direction = list(p("direction", [1, 1], "+1 or -1 per joint: motor turn to joint turn"))
    ratio = list(p("ratio", [1.0] * n, "motor turns per joint turn (reducer x cable pulley)"))
    offset = list(p("offset", [0.0] * n, "motor position at joint zero, rad motor side"))
    for name, v in (("node_ids", ids), ("direction", direction), ("ratio", ratio), ("offset", offset)):
        if len(v) != n:
            raise ValueError(f"parameter '{name}' = {v}: needs one value per joint ({n})")
    if not all(0 < i < 128 for i in ids):
        raise ValueError(f"parameter 'node_ids' = {ids}: ids are 1..127")
    try:
        tr = Transmission(direction, ratio, offset)
    except ValueError as exc:
        raise ValueError(f"parameters 'direction', 'ratio', 'offset': {exc}") from None
    try:
        ranges = mit.MitRanges(*(tuple(p(f"mit.{k}_range", list(d), f"MIT {k} range of the motor model, {u}"))
                                 for k, d, u in (("position", (-12.5, 12.5), "rad"), ("velocity", (-65.0, 65.0), "rad/s"),
                                                 ("kp", (0.0, 500.0), "N m/rad"), ("kd", (0.0, 5.0), "N m s/rad"),
                                                 ("torque", (-18.0, 18.0), "N m"))))
    except (ValueError, TypeError) as exc:
        raise ValueError(f"parameters 'mit.*_range': {exc}") from None
    reply_id = p("mit.reply_id", 0, "arbitration id of MIT replies (the master id)")
    counts = list(p("cia402.counts_per_rev", [4096] * n, "0x6064 increments per motor turn"))
    vel = list(p("cia402.velocity_factor", [2 * math.pi / 60] * n, "rad/s per unit of 0x606C (rpm: 2 pi / 60)"))
    heartbeat = p("cia402.heartbeat_ms", 100, "drive heartbeat period written to 0x1017, ms (0: not watched)")
    eds = p("cia402.eds", "", "vendor EDS file; empty: the generic objects of cia402_drives")
    link_counts = list(p("cia402.link_counts_per_rev", [524288] * n,
                         "0x60E4:01 (a link encoder on the drive's second input) increments per joint turn, "
                         "negative if it counts against the joint, zero at the joint's zero; used with "
                         "feedback: both"))
    drive_timeout = p("drive_timeout_ms", 100,
                      "the drives remove torque when no command came for this long, ms (0: they keep the last); "
                      "CiA 402: written to RPDO1's event timer 0x1400:05; MIT: the motors' own CAN timeout, "
                      "set with the vendor's tool (the emulator plays it)")
    for name, value, low, high, unit in (("can.bitrate", bitrate, 10_000, 1_000_000, " bit/s (classic CAN)"),
                                         ("mit.reply_id", reply_id, 0, 0x7FF, " (an 11-bit id)"),
                                         ("cia402.heartbeat_ms", heartbeat, 0, 0xFFFF, " ms (0x1017 is 16 bits)"),
                                         ("drive_timeout_ms", drive_timeout, 0, 60000, " ms")):
        if not low <= value <= high:
            raise ValueError(f"parameter '{name}' = {value}: in {low}..{high}{unit}")
    if len(counts) != n or len(vel) != n or not all(c > 0 for c in counts) or not all(v > 0 for v in vel):
        raise ValueError("parameters 'cia402.counts_per_rev' and 'cia402.velocity_factor': one positive value per joint")
    if len(link_counts) != n or not all(link_counts):
        raise ValueError(f"parameter 'cia402.link_counts_per_rev' = {link_counts}: one non-zero value per joint")
    return HardwareConfig(protocol, interface, channel, bitrate, joints, ids, tr, ranges, reply_id,
                          counts, vel, heartbeat, eds, drive_timeout, link_counts)
