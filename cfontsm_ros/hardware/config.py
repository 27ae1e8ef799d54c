"""What the bridge and the drive emulator are wired to: bus, protocol, drives, transmissions.
Plain data; the nodes fill it from their (read-only) parameters."""

from __future__ import annotations

from dataclasses import dataclass

import can

from ..can import mit
from .transmission import Transmission


@dataclass
class HardwareConfig:
    protocol: str                 # a key of drives.PROTOCOLS
    interface: str                # python-can interface: socketcan, virtual, remote, ...
    channel: str
    bitrate: int                  # bit/s
    joints: list                  # joint names, one per drive
    node_ids: list                # CAN node id (CiA 402) or motor id (MIT) per joint
    transmission: Transmission
    mit_ranges: mit.MitRanges
    mit_reply_id: int
    counts_per_rev: list          # CiA 402: 0x6064 increments per motor turn
    velocity_factor: list         # CiA 402: rad/s per unit of 0x606C
    heartbeat_ms: int             # CiA 402: 0x1017
    eds: str                      # CiA 402: vendor EDS file, or empty
    drive_timeout_ms: int         # the drives' own watchdog on commands, ms (0: none)
    link_counts_per_rev: list     # CiA 402: 0x60E4:01 increments per joint turn of a link encoder (feedback: both)

    def is_test_bus(self) -> bool:
        """Whether the bus is one made for tests: python-can ``virtual`` or a SocketCAN ``vcan*``
        channel (not ``remote``: a python-can-remote server may relay a real bus)."""
        return self.interface == "virtual" or self.channel.startswith("vcan")

    def open_bus(self) -> can.BusABC:
        kw = dict(interface=self.interface, channel=self.channel)
        if self.interface not in ("virtual", "remote"):
            kw["bitrate"] = self.bitrate
        return can.Bus(**kw)
