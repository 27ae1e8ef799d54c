"""MIT-mode packing against byte vectors worked out by hand from the layout."""

import math

import numpy as np
import pytest

from cfontsm_ros.can.mit import (
    ENTER_MOTOR_MODE,
    EXIT_MOTOR_MODE,
    SET_ZERO,
    MitRanges,
    from_uint,
    pack_command,
    pack_reply,
    pack_torque,
    unpack_command,
    unpack_reply,
)

R = MitRanges()  # mini-cheetah ranges


def test_command_bytes_by_hand():
    # p = 1.0: 13.5 * 65535 / 25 = 35388.9 -> 35389 = 0x8A3D
    # v = 3.0: 68 * 4095 / 130 = 2142 = 0x85E; kp = kd = 0; t = 2.0: 20 * 4095 / 36 = 2275 = 0x8E3
    data, clamped = pack_command(R, 1.0, 3.0, 0.0, 0.0, 2.0)
    assert data == bytes([0x8A, 0x3D, 0x85, 0xE0, 0x00, 0x00, 0x08, 0xE3]) and not clamped


def test_gain_fields_by_hand():
    # kp = 500 -> 0xFFF, kd = 5 -> 0xFFF: b3 low nibble, b4, b5, b6 high nibble all ones
    data, _ = pack_command(R, -12.5, -65.0, 500.0, 5.0, -18.0)
    assert data == bytes([0x00, 0x00, 0x00, 0x0F, 0xFF, 0xFF, 0xF0, 0x00])


def test_reply_by_hand():
    motor, p, v, t = unpack_reply(R, bytes([0x01, 0x80, 0x00, 0x80, 0x07, 0xFF]))
    assert motor == 1
    assert p == pytest.approx(32768 * 25 / 65535 - 12.5)
    assert v == pytest.approx(2048 * 130 / 4095 - 65)
    assert t == pytest.approx(2047 * 36 / 4095 - 18)


def test_special_frames():
    assert ENTER_MOTOR_MODE.hex() == "fffffffffffffffc"
    assert EXIT_MOTOR_MODE.hex() == "fffffffffffffffd"
    assert SET_ZERO.hex() == "fffffffffffffffe"


@pytest.mark.parametrize("field,bits", [("position", 16), ("velocity", 12), ("torque", 12)])
def test_round_trip_within_half_a_step(field, bits):
    lo, hi = getattr(R, field)
    step = (hi - lo) / ((1 << bits) - 1)
    for x in np.linspace(lo, hi, 1001):
        vals = {"position": 0.0, "velocity": 0.0, "torque": 0.0, field: x}
        got = unpack_reply(R, pack_reply(R, 7, vals["position"], vals["velocity"], vals["torque"]))
        assert abs(dict(zip(("position", "velocity", "torque"), got[1:]))[field] - x) <= step / 2 + 1e-12


def test_out_of_range_is_clamped_not_wrapped():
    data, clamped = pack_torque(R, 1e6)
    assert clamped and data[6] & 0xF == 0xF and data[7] == 0xFF  # the top code, not a wrap
    assert unpack_reply(R, pack_reply(R, 1, 0.0, 0.0, -1e6))[3] == pytest.approx(-18.0)
    assert not pack_torque(R, 17.9)[1]


def test_pure_torque_has_zero_gains():
    data, _ = pack_torque(R, 0.0)
    kp = ((data[3] & 0xF) << 8) | data[4]
    kd = (data[5] << 4) | (data[6] >> 4)
    assert kp == 0 and kd == 0
    t = ((data[6] & 0xF) << 8) | data[7]
    assert abs(from_uint(t, *R.torque, 12)) <= 36 / 4095 / 2


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_non_finite_is_refused(bad):
    with pytest.raises(ValueError, match="non-finite"):
        pack_torque(R, bad)


def test_bad_reply_length_and_ranges():
    with pytest.raises(ValueError, match="6 data bytes"):
        unpack_reply(R, bytes(8))
    with pytest.raises(ValueError, match="torque"):
        MitRanges(torque=(1.0, -1.0))


def test_a_torque_limit_is_never_exceeded_by_the_code():
    """Round to nearest can decode up to half a step beyond the limit (1.0043 -> 1.0066 N m);
    with the limit given, the code is the next toward zero there, and clamps beyond it."""
    step = 36 / 4095
    assert unpack_command(R, pack_torque(R, 1.0043)[0])[4] > 1.0043    # the nearest code
    for limit in np.linspace(step, 18.0, 2001):
        for x in (limit, -limit):
            got = unpack_command(R, pack_torque(R, x, limit)[0])[4]
            assert abs(got) <= limit and abs(got - x) < step, (x, got)
    data, clamped = pack_torque(R, 5.0, 1.0043)
    assert clamped and 1.0043 - step < unpack_command(R, data)[4] <= 1.0043
    assert pack_torque(R, 0.0, 1.0) == pack_torque(R, 0.0)    # zero: still code 2048, +18/4095
    assert pack_torque(R, 0.5, 1.0) == pack_torque(R, 0.5)    # inside the limit: the nearest code
