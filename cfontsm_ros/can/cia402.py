"""CiA 402 drive profile pieces for cyclic synchronous torque (CST): states and units.

The state machine is read from the statusword (0x6041) and driven with the controlword
(0x6040), one step per cycle, never blocking: :func:`next_controlword` says what to write to
move from the current state towards "operation enabled" (or towards "switch on disabled" to
stop). Torques are INT16 in per mille of the motor rated torque (0x6076, mN m).
"""

from __future__ import annotations

import enum
import math

MODE_CST = 10  # 0x6060 modes of operation

# Object indices used by the bridge
CONTROLWORD, STATUSWORD = 0x6040, 0x6041
MODES_OF_OPERATION, MODES_OF_OPERATION_DISPLAY = 0x6060, 0x6061
POSITION_ACTUAL, VELOCITY_ACTUAL = 0x6064, 0x606C
TARGET_TORQUE, MAX_TORQUE, TORQUE_ACTUAL = 0x6071, 0x6072, 0x6077
RATED_TORQUE, TORQUE_OFFSET, INTERPOLATION_PERIOD = 0x6076, 0x60B2, 0x60C2
ADDITIONAL_POSITION_ACTUAL = 0x60E4  # sub 1: the first additional (second) encoder, a link encoder here


class State(enum.Enum):
    NOT_READY = "not ready to switch on"
    SWITCH_ON_DISABLED = "switch on disabled"
    READY_TO_SWITCH_ON = "ready to switch on"
    SWITCHED_ON = "switched on"
    OPERATION_ENABLED = "operation enabled"
    QUICK_STOP_ACTIVE = "quick stop active"
    FAULT_REACTION_ACTIVE = "fault reaction active"
    FAULT = "fault"


# (mask, value) -> state, in the order the standard lists them
_STATES = (
    (0x4F, 0x00, State.NOT_READY),
    (0x4F, 0x40, State.SWITCH_ON_DISABLED),
    (0x6F, 0x21, State.READY_TO_SWITCH_ON),
    (0x6F, 0x23, State.SWITCHED_ON),
    (0x6F, 0x27, State.OPERATION_ENABLED),
    (0x6F, 0x07, State.QUICK_STOP_ACTIVE),
    (0x4F, 0x0F, State.FAULT_REACTION_ACTIVE),
    (0x4F, 0x08, State.FAULT),
)

SHUTDOWN, SWITCH_ON, ENABLE_OPERATION = 0x06, 0x07, 0x0F
DISABLE_VOLTAGE, QUICK_STOP, FAULT_RESET = 0x00, 0x02, 0x80


def state(statusword: int) -> State:
    """The drive state a statusword reports; ValueError for a combination the profile lacks."""
    for mask, value, st in _STATES:
        if statusword & mask == value:
            return st
    raise ValueError(f"statusword 0x{statusword:04X} is no CiA 402 state")


def next_controlword(current: State, enable: bool, last_controlword: int = 0) -> int:
    """The controlword to write this cycle, towards operation enabled (``enable``) or off.

    A fault is reset with a rising edge of bit 7: when the last word already had it set, the
    next one clears it, so a reset needs two cycles.
    """
    if not enable:
        return DISABLE_VOLTAGE
    if current in (State.FAULT, State.FAULT_REACTION_ACTIVE):
        return 0x00 if last_controlword & FAULT_RESET else FAULT_RESET
    return {
        State.NOT_READY: DISABLE_VOLTAGE,
        State.SWITCH_ON_DISABLED: SHUTDOWN,
        State.READY_TO_SWITCH_ON: SWITCH_ON,
        State.SWITCHED_ON: ENABLE_OPERATION,
        State.OPERATION_ENABLED: ENABLE_OPERATION,
        State.QUICK_STOP_ACTIVE: DISABLE_VOLTAGE,
    }[current]


def interpolation_period(rate_hz: float) -> tuple[int, int]:
    """The interpolation period 0x60C2 of a cycle at ``rate_hz``: ``(mantissa, exponent)`` for
    sub 1 (UNSIGNED8) and sub 2 (INTEGER8), period = mantissa x 10^exponent s, exact, with the
    coarsest exponent that is (1 kHz: 1 x 10^-3; 400 Hz: 25 x 10^-4). ValueError naming
    ``rate_hz`` when no mantissa of 1..255 is exact (300 Hz: 3.33 ms)."""
    for k in range(7):
        mantissa = round(10 ** k / rate_hz)
        if 1 <= mantissa <= 255 and abs(mantissa * rate_hz - 10 ** k) <= 1e-9 * 10 ** k:
            return mantissa, -k
    raise ValueError(f"rate_hz = {rate_hz:g}: its period {1e3 / rate_hz:.6g} ms is no m x 10^e s with an integer "
                     f"m in 1..255, as the interpolation period 0x60C2 needs (250, 400, 500, 1000, 2000 Hz are)")


def torque_to_permille(torque_nm: float, rated_mnm: int) -> tuple[int, bool]:
    """Motor torque (N m) as 0x6071 INT16 per mille of rated torque; also whether clamped."""
    if not math.isfinite(torque_nm):
        raise ValueError(f"non-finite torque {torque_nm!r} cannot be sent")
    if rated_mnm <= 0:
        raise ValueError(f"rated torque 0x6076 must be > 0 mN m, got {rated_mnm}")
    raw = round(torque_nm * 1e6 / rated_mnm)  # N m -> mN m -> per mille of rated
    clamped = max(-32768, min(32767, raw))
    return clamped, clamped != raw


def permille_to_torque(value: int, rated_mnm: int) -> float:
    """0x6077 torque actual (per mille of rated) in N m."""
    return value * rated_mnm / 1e6


# -- the drive's side (for the drive emulator) ---------------------------------------------
_STATUS_VALUE = {State.NOT_READY: 0x00, State.SWITCH_ON_DISABLED: 0x40, State.READY_TO_SWITCH_ON: 0x31,
                 State.SWITCHED_ON: 0x33, State.OPERATION_ENABLED: 0x37, State.QUICK_STOP_ACTIVE: 0x17,
                 State.FAULT_REACTION_ACTIVE: 0x0F, State.FAULT: 0x08}
REMOTE = 0x0200  # statusword bit 9: the drive follows the controlword


def statusword(st: State) -> int:
    """The statusword a drive reports in a state (voltage-enabled bit where it applies)."""
    return _STATUS_VALUE[st] | REMOTE


def drive_transition(current: State, controlword: int, last_controlword: int) -> State:
    """The state a drive moves to on a controlword (CiA 402 transitions 2-12, 15)."""
    if current in (State.FAULT, State.FAULT_REACTION_ACTIVE):
        rising = controlword & FAULT_RESET and not last_controlword & FAULT_RESET
        return State.SWITCH_ON_DISABLED if current is State.FAULT and rising else current
    if controlword & 0x02 == 0:                       # disable voltage
        return State.SWITCH_ON_DISABLED
    if controlword & 0x04 == 0:                       # quick stop (ends disabled, no ramp here)
        return State.SWITCH_ON_DISABLED
    if controlword & 0x87 == SHUTDOWN:
        return State.READY_TO_SWITCH_ON if current is not State.NOT_READY else current
    if controlword & 0x8F == SWITCH_ON:
        return State.SWITCHED_ON if current in (State.READY_TO_SWITCH_ON, State.OPERATION_ENABLED,
                                                State.SWITCHED_ON) else current
    if controlword & 0x8F == ENABLE_OPERATION:
        return State.OPERATION_ENABLED if current in (State.SWITCHED_ON, State.OPERATION_ENABLED) else current
    return current
