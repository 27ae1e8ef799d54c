"""CiA 402 state decoding, the non-blocking enable sequence, and torque units."""

import math

import pytest

from cfontsm_ros.can.cia402 import (
    FAULT_RESET,
    State,
    interpolation_period,
    next_controlword,
    permille_to_torque,
    state,
    torque_to_permille,
)


@pytest.mark.parametrize("word,expected", [
    (0x0000, State.NOT_READY), (0x0250, State.SWITCH_ON_DISABLED), (0x0231, State.READY_TO_SWITCH_ON),
    (0x0233, State.SWITCHED_ON), (0x0237, State.OPERATION_ENABLED), (0x0217, State.QUICK_STOP_ACTIVE),
    (0x021F, State.FAULT_REACTION_ACTIVE), (0x0218, State.FAULT),
])
def test_statusword_decoding(word, expected):
    assert state(word) is expected  # manufacturer and remote bits (0x0200) do not matter


def test_enable_sequence_one_step_a_cycle():
    # drive model: controlword -> next state, as the profile's transitions 2, 3, 4
    moves = {(State.SWITCH_ON_DISABLED, 0x06): State.READY_TO_SWITCH_ON,
             (State.READY_TO_SWITCH_ON, 0x07): State.SWITCHED_ON,
             (State.SWITCHED_ON, 0x0F): State.OPERATION_ENABLED}
    st, words = State.SWITCH_ON_DISABLED, []
    for _ in range(5):
        cw = next_controlword(st, enable=True)
        words.append(cw)
        st = moves.get((st, cw), st)
    assert words[:3] == [0x06, 0x07, 0x0F] and st is State.OPERATION_ENABLED
    assert next_controlword(State.OPERATION_ENABLED, enable=False) == 0x00


def test_fault_reset_is_a_rising_edge():
    first = next_controlword(State.FAULT, True, last_controlword=0x0F)
    assert first == FAULT_RESET
    assert next_controlword(State.FAULT, True, last_controlword=first) == 0x00  # edge again next


def test_torque_units_and_clamp():
    rated = 2500  # mN m
    assert torque_to_permille(1.25, rated) == (500, False)        # half of rated = 500 per mille
    assert permille_to_torque(-500, rated) == pytest.approx(-1.25)
    assert torque_to_permille(1e6, rated) == (32767, True)        # clamped, not wrapped
    with pytest.raises(ValueError, match="non-finite"):
        torque_to_permille(math.nan, rated)
    with pytest.raises(ValueError, match="0x6076"):
        torque_to_permille(1.0, 0)


def test_unknown_statusword():
    with pytest.raises(ValueError, match="no CiA 402 state"):
        state(0x0001)


@pytest.mark.parametrize("rate_hz,expected", [
    (1000.0, (1, -3)), (400.0, (25, -4)), (250.0, (4, -3)), (2000.0, (5, -4)), (5000.0, (2, -4)),
    (10.0, (1, -1)), (800.0, (125, -5)), (1 / 0.255, (255, -3))])
def test_interpolation_period_is_exact(rate_hz, expected):
    mantissa, exponent = interpolation_period(rate_hz)
    assert (mantissa, exponent) == expected
    assert mantissa * 10.0 ** exponent == pytest.approx(1 / rate_hz, rel=1e-12)


@pytest.mark.parametrize("rate_hz", [300.0, 3000.0, 1 / 0.256, 1e8])
def test_interpolation_period_that_is_not_exact_is_refused(rate_hz):
    with pytest.raises(ValueError, match="rate_hz = .*0x60C2"):
        interpolation_period(rate_hz)
