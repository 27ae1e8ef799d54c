"""MIT mode (mini-cheetah firmware, CubeMars AK series): the 8-byte command and 6-byte reply.

Command (to the motor, arbitration id = motor id), big-endian bit packing::

    position 16 bits | velocity 12 | kp 12 | kd 12 | feed-forward torque 12
    b0 = p >> 8, b1 = p & 0xFF, b2 = v >> 4, b3 = (v & 0xF) << 4 | kp >> 8, b4 = kp & 0xFF,
    b5 = kd >> 4, b6 = (kd & 0xF) << 4 | t >> 8, b7 = t & 0xFF

Reply (from the motor): ``b0`` motor id, position 16 bits (``b1 << 8 | b2``), velocity 12
(``b3 << 4 | b4 >> 4``), torque 12 (``(b4 & 0xF) << 8 | b5``).

Each value maps linearly onto an unsigned integer, ``x_int = (x - x_min) (2^bits - 1) /
(x_max - x_min)``, rounded to nearest. The ranges depend on the motor model and firmware
(mini-cheetah: position +-12.5 rad, velocity +-65 rad/s, kp 0-500, kd 0-5, torque +-18 N m), so
they are a parameter. Values outside their range are clamped, never wrapped; non-finite values
are refused. A command's torque may also get a limit: it is clamped to it, and its code never
decodes to a magnitude above it (the next code toward zero where the nearest would). With a
symmetric range no code decodes to 0: zero torque goes out as code 2048, which decodes to
+x_max / 4095 (0.0044 N m for +-18 N m). Units are the motor's: rad, rad/s, N m on the motor
side of the reducer.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

ENTER_MOTOR_MODE = bytes([0xFF] * 7 + [0xFC])
EXIT_MOTOR_MODE = bytes([0xFF] * 7 + [0xFD])
SET_ZERO = bytes([0xFF] * 7 + [0xFE])


@dataclass(frozen=True)
class MitRanges:
    """Value ranges of one motor model (motor side): (min, max) for each field."""

    position: tuple = (-12.5, 12.5)   # rad
    velocity: tuple = (-65.0, 65.0)   # rad/s
    kp: tuple = (0.0, 500.0)          # N m/rad
    kd: tuple = (0.0, 5.0)            # N m s/rad
    torque: tuple = (-18.0, 18.0)     # N m

    def __post_init__(self):
        for name in ("position", "velocity", "kp", "kd", "torque"):
            lo, hi = getattr(self, name)
            if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
                raise ValueError(f"MIT range '{name}' = {(lo, hi)}: need finite min < max")


def to_uint(x: float, lo: float, hi: float, bits: int, limit: float = math.inf) -> tuple[int, bool]:
    """``x`` as an unsigned ``bits``-bit integer over ``[lo, hi]``; also whether it was clamped.
    ``limit``: clamp to +-limit too, and never a code that decodes to a magnitude above it
    (a limit under the zero code's value, x_max / 4095 for a symmetric range, cannot be kept)."""
    if not math.isfinite(x):
        raise ValueError(f"non-finite value {x!r} cannot be encoded")
    clamped = min(max(x, lo, -limit), hi, limit)
    top = (1 << bits) - 1
    code = min(int((clamped - lo) * top / (hi - lo) + 0.5), top)
    if limit < math.inf:
        value = from_uint(code, lo, hi, bits)
        if abs(value) > limit:  # rounded outward: one step toward zero is within it
            code += -1 if value > 0 else 1
    return code, clamped != x


def from_uint(x_int: int, lo: float, hi: float, bits: int) -> float:
    return x_int * (hi - lo) / ((1 << bits) - 1) + lo


def pack_command(r: MitRanges, position: float, velocity: float, kp: float, kd: float,
                 torque: float, torque_limit: float = math.inf) -> tuple[bytes, bool]:
    """The 8 data bytes of a command, and whether any value had to be clamped (to its range,
    or the torque to +-``torque_limit``, N m)."""
    p, c1 = to_uint(position, *r.position, 16)
    v, c2 = to_uint(velocity, *r.velocity, 12)
    kp_i, c3 = to_uint(kp, *r.kp, 12)
    kd_i, c4 = to_uint(kd, *r.kd, 12)
    t, c5 = to_uint(torque, *r.torque, 12, torque_limit)
    data = bytes([p >> 8, p & 0xFF, v >> 4, ((v & 0xF) << 4) | (kp_i >> 8), kp_i & 0xFF,
                  kd_i >> 4, ((kd_i & 0xF) << 4) | (t >> 8), t & 0xFF])
    return data, c1 or c2 or c3 or c4 or c5


def pack_torque(r: MitRanges, torque: float, limit: float = math.inf) -> tuple[bytes, bool]:
    """Pure torque control: kp = kd = 0, the torque (N m, within +-``limit``) as feed-forward
    (position and velocity 0)."""
    return pack_command(r, 0.0, 0.0, 0.0, 0.0, torque, limit)


def unpack_reply(r: MitRanges, data: bytes) -> tuple[int, float, float, float]:
    """``(motor id, position rad, velocity rad/s, torque N m)`` from a 6-byte reply."""
    if len(data) != 6:
        raise ValueError(f"MIT reply must have 6 data bytes, got {len(data)}")
    p = (data[1] << 8) | data[2]
    v = (data[3] << 4) | (data[4] >> 4)
    t = ((data[4] & 0xF) << 8) | data[5]
    return (data[0], from_uint(p, *r.position, 16), from_uint(v, *r.velocity, 12),
            from_uint(t, *r.torque, 12))


def pack_reply(r: MitRanges, motor_id: int, position: float, velocity: float,
               torque: float) -> bytes:
    """The reply a motor sends (for the drive emulator), values clamped to the ranges."""
    p = to_uint(position, *r.position, 16)[0]
    v = to_uint(velocity, *r.velocity, 12)[0]
    t = to_uint(torque, *r.torque, 12)[0]
    return bytes([motor_id & 0xFF, p >> 8, p & 0xFF, v >> 4, ((v & 0xF) << 4) | (t >> 8), t & 0xFF])


def unpack_command(r: MitRanges, data: bytes) -> tuple[float, float, float, float, float]:
    """``(position, velocity, kp, kd, torque)`` from an 8-byte command (the motor's side)."""
    if len(data) != 8:
        raise ValueError(f"MIT command must have 8 data bytes, got {len(data)}")
    p = (data[0] << 8) | data[1]
    v = (data[2] << 4) | (data[3] >> 4)
    kp = ((data[3] & 0xF) << 8) | data[4]
    kd = (data[5] << 4) | (data[6] >> 4)
    t = ((data[6] & 0xF) << 8) | data[7]
    return (from_uint(p, *r.position, 16), from_uint(v, *r.velocity, 12), from_uint(kp, *r.kp, 12),
            from_uint(kd, *r.kd, 12), from_uint(t, *r.torque, 12))
