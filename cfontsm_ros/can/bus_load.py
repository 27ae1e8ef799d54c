"""Bits on the wire of classic CAN frames, and the load a cyclic exchange puts on a bus.

Worst-case length of a data frame with ``n`` bytes, bit stuffing included, and the 3-bit
interframe space (Davis, Burns, Bril, Lukkien, "Controller Area Network (CAN) schedulability
analysis", Real-Time Systems 35, 2007, eq. 1)::

    bits = g + 8 n + 13 + floor((g + 8 n - 1) / 4)

with ``g`` = 34 for an 11-bit identifier and 54 for a 29-bit one. With no stuff bit at all
the same frame is ``g + 8 n + 13`` bits: an 8-byte standard frame takes 111 to 135 bits.
"""

from __future__ import annotations

from dataclasses import dataclass


def frame_bits(n_bytes: int, extended: bool = False, worst_case: bool = True) -> int:
    if not 0 <= n_bytes <= 8:
        raise ValueError(f"a classic CAN frame has 0-8 data bytes, not {n_bytes}")
    g = 54 if extended else 34
    stuff = (g + 8 * n_bytes - 1) // 4 if worst_case else 0
    return g + 8 * n_bytes + 13 + stuff


@dataclass(frozen=True)
class CycleLoad:
    """The frames one cycle puts on the bus (data lengths) and what that means at a bitrate."""

    frames: tuple          # data bytes of each frame in one cycle
    bitrate: float         # bit/s

    @property
    def bits(self) -> int:
        return sum(frame_bits(n) for n in self.frames)

    @property
    def bits_best_case(self) -> int:
        return sum(frame_bits(n, worst_case=False) for n in self.frames)

    def load(self, rate_hz: float) -> float:
        """Fraction of the bus a cycle rate takes, worst-case stuffing."""
        return self.bits * rate_hz / self.bitrate

    @property
    def max_rate_hz(self) -> float:
        """Highest cycle rate the bus carries at 100 % load, worst-case stuffing."""
        return self.bitrate / self.bits
