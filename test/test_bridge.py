"""Bridge + drive emulator on a python-can virtual bus, in one process, for both protocols:
enable sequence, torque and feedback through direction/ratio/offset, and every fault path
ending in zero torque."""

import math
import re
import time
import uuid

import can
import numpy as np
import pytest

from cfontsm_ros.can import cia402
from cfontsm_ros.emulation.emulator import Faults
from cfontsm_ros.emulation.loopback import RATED_MNM, VirtualArm
from cfontsm_ros.hardware.cia402_drives import Cia402Drives
from cfontsm_ros.runtime.checks import Mode
from cfontsm_ros.tools.observer import STALLS

PROTOCOLS = ("mit", "cia402")
RATED = list(RATED_MNM)


class Rig(VirtualArm):
    """The bridge cycled by the test at about 1 kHz."""

    def run(self, seconds, tau=None, until=None):
        """Cycle for ``seconds`` (or until ``until(bridge)``); return the elapsed time."""
        t0 = time.monotonic()
        while time.monotonic() - t0 < seconds:
            self.bridge.cycle(time.monotonic(), None if tau is None else np.asarray(tau, float))
            if until is not None and until(self.bridge):
                break
            time.sleep(0.0008)
        return time.monotonic() - t0

    def enable(self):
        """Enable the bridge and its drives. A stall of this process before or while the drives
        enable (no feedback or no heartbeat for the rig's timeout: 50.2 ms against a test's 50 ms
        on a slow day) faults it, which is not these tests' subject: reset, as an operator
        would, and enable again, at most twice."""
        for _ in range(3):
            self.run(1.0, until=lambda b: math.isfinite(b.sample.stamp))   # the first feedback
            ok, why = self.bridge.enable(True, time.monotonic())
            if ok:
                self.run(1.0, tau=[0.0, 0.0], until=lambda b: all(b.drives.enabled()) or b.mode is Mode.FAULT)
                why = self.bridge.cause
            if not any(k in why for k in STALLS):
                break
            self.bridge.reset_fault()
        assert ok, why
        assert all(self.drives.enabled()), ([self.drives.state(i) for i in range(2)], self.bridge.mode, why)

    @property
    def emu(self):
        return self.emulator


@pytest.fixture
def rig(request):
    made = []

    def make(protocol, **kw):
        kw.setdefault("feedback_timeout", 0.5)  # a stall of a loaded host is no fault, but where timed
        kw.setdefault("heartbeat_ms", 500)      # (three CiA 402 heartbeats of 100 ms: a 335 ms stall faulted one)
        made.append(Rig(protocol, **kw))
        return made[-1]

    yield make
    for r in made:
        r.close()


@pytest.mark.parametrize("protocol", PROTOCOLS)
def test_enable_sequence_and_start_up_configuration(rig, protocol):
    r = rig(protocol)
    assert r.bridge.mode is Mode.DISABLED
    r.enable()
    assert r.bridge.mode is Mode.RUNNING
    if protocol == "cia402":
        assert r.emu._state == [cia402.State.OPERATION_ENABLED] * 2
        for i, node in enumerate(r.emu.nodes):
            assert node.sdo[cia402.MODES_OF_OPERATION].raw == cia402.MODE_CST
            motor_limit = [20.0 / 2.0, 10.0 / 3.0][i]  # the joints' limits through the rig's ratios 2 and 3
            assert node.sdo[cia402.MAX_TORQUE].raw == round(motor_limit * 1e6 / RATED[i])
            assert r.emu.rpdo_mapping(i) == [0x60400010, 0x60710010]
            assert (node.sdo[0x60C2][1].raw, node.sdo[0x60C2][2].raw) == (1, -3)   # 1 ms
        assert r.drives.rated_mnm == RATED
    else:
        assert r.emu._motor_mode == [True, True]
    ok, _ = r.bridge.enable(False, time.monotonic())
    r.run(0.1)
    assert ok and r.bridge.mode is Mode.DISABLED and not any(r.drives.enabled())
    if protocol == "mit":
        assert r.emu._motor_mode == [False, False]
    else:
        assert r.emu._state == [cia402.State.SWITCH_ON_DISABLED] * 2


@pytest.mark.parametrize("protocol", PROTOCOLS)
def test_torque_and_feedback_through_the_transmission(rig, protocol):
    r = rig(protocol)
    r.run(0.1)
    # at rest: feedback is the plant's motor angle, with sign, ratio and offset undone
    assert np.allclose(r.bridge.sample.q, r.emu.plant.th, atol=2e-3)
    r.enable()
    tau = np.array([2.0, -1.2])    # joint side, N m
    expected_motor = np.array([1 * 2.0 / 2.0, -1 * -1.2 / 3.0])   # direction tau / ratio
    step = 36.0 / 4095 if protocol == "mit" else np.array(RATED) / 1e6
    # until applied and reported back (usually 2-3 cycles; the emulator's thread may be late)
    r.run(1.0, tau=tau, until=lambda b: np.allclose(r.emu.tau_motor, expected_motor, atol=step)
          and np.allclose(b.sample.tau, tau, atol=3 * 3 * np.max(step)))
    assert np.allclose(r.emu.tau_motor, expected_motor, atol=step)
    assert np.allclose(r.bridge.sample.tau, tau, atol=3 * 3 * np.max(step))
    r.run(1.0, tau=tau, until=lambda b: b.sample.dq[0] != 0.0)
    assert np.sign(r.bridge.sample.dq[0]) == 1.0        # positive joint torque, positive motion
    assert np.allclose(r.bridge.sample.q, r.emu.plant.th, atol=0.02)


@pytest.mark.parametrize("protocol", PROTOCOLS)
def test_torque_is_clamped_at_the_limit(rig, protocol):
    r = rig(protocol, torque_limit=[1.0, 1.0])
    r.enable()
    r.run(0.02, tau=[50.0, -50.0])
    assert np.allclose(r.bridge.last_torque, [1.0 / 2.0, 1.0 / 3.0])
    assert r.bridge.saturated.all()


def _until_fault(b):
    return b.mode is Mode.FAULT


def _assert_safe(r, cause_part, answering=True):
    """Fault, zero torque going out, and drives that still answer out of their enabled state."""
    b = r.bridge
    assert b.mode is Mode.FAULT, b.cause
    assert cause_part in b.cause
    r.run(0.05, tau=[3.0, 3.0])              # commands keep coming: nothing goes out
    assert not b.last_torque.any()
    assert not answering or not any(r.drives.enabled())


@pytest.mark.parametrize("protocol", PROTOCOLS)
def test_drive_silent_faults_within_the_feedback_timeout(rig, protocol):
    r = rig(protocol, faults=Faults(silent_at=0.6), feedback_timeout=0.05)
    r.enable()
    r.run(1.0, tau=[0.5, 0.0], until=lambda b: r.emu.silent)
    r.run(1.0, tau=[0.5, 0.0], until=_until_fault)
    b = r.bridge
    if "bridge cycle" not in b.cause:  # else the host stalled the cycle first: a fault too
        # on the first cycle past the timeout, by the bridge's own clock: the one before was not
        age = float(re.search(r"no feedback from drive \d+ \(joint\d\) for ([\d.]+) ms \(limit 50 ms\)",
                              b.cause).group(1)) * 1e-3
        assert age - b._gap <= 0.05, (b.cause, b._gap)
    _assert_safe(r, "", answering=False)


def _stall_master(r, seconds):
    """The bridge is not cycled, as when its process stalls; the emulated drives run on, for
    ``seconds`` or until they removed torque."""
    t0 = time.monotonic()
    while r.emu.tau_motor.any() and time.monotonic() - t0 < seconds:
        time.sleep(0.002)


@pytest.mark.parametrize("protocol", PROTOCOLS)
def test_a_stalled_master_leaves_no_torque_held(rig, protocol):
    """The drives' own watchdog (drive_timeout_ms): CiA 402 faults with EMCY 0x8250, MIT
    motors apply zero torque until the next frame. Without it the last torque is held."""
    held = rig(protocol)
    held.enable()
    held.run(0.1, tau=[2.0, -1.0])
    _stall_master(held, 0.3)
    assert np.abs(held.emu.tau_motor).min() > 0.1 and held.emu.timeouts == 0
    r = rig(protocol, drive_timeout_ms=100)
    if protocol == "cia402":
        assert [node.sdo[0x1400][5].raw for node in r.emu.nodes] == [100, 100]  # written at start-up
    r.enable()
    r.run(0.1, tau=[2.0, -1.0])
    assert np.abs(r.emu.tau_motor).min() > 0.1
    _stall_master(r, 2.0)
    # each drive's own clock, from its newest command: never sooner than the deadline (the
    # 2 s stall bounds a late one; a stall of the emulator's thread makes it later)
    assert not r.emu.tau_motor.any() and r.emu.timeouts == 2 and 0.1 <= r.emu.timeout_after < 0.5, \
        r.emu.timeout_after
    r.run(0.5, tau=[2.0, -1.0], until=_until_fault)
    _assert_safe(r, "", answering=protocol == "cia402")
    assert "bridge cycle" in r.bridge.cause or "EMCY 0x8250" in r.bridge.cause, r.bridge.cause  # its late cycle
    if protocol == "cia402":
        assert all("EMCY 0x8250" in e for e in r.drives.last_emcy), r.drives.last_emcy
    assert r.bridge.reset_fault()[0]
    r.run(0.1)
    r.enable()
    r.run(2.0, tau=[2.0, -1.0], until=lambda b: np.abs(r.emu.tau_motor).min() > 0.1)
    assert r.bridge.mode is Mode.RUNNING and np.abs(r.emu.tau_motor).min() > 0.1


def test_cia402_emcy_faults_and_reset_brings_it_back(rig):
    r = rig("cia402", faults=Faults(fault_at=0.5, fault_drive=1))
    r.enable()
    r.run(2.0, tau=[0.5, 0.0], until=_until_fault)
    _assert_safe(r, "EMCY 0x2310")
    assert "drive 7" in r.bridge.cause
    ok, _ = r.bridge.enable(True, time.monotonic())
    assert not ok                                   # no enable out of a fault
    ok, msg = r.bridge.reset_fault()
    assert ok, msg
    r.run(0.1)
    assert r.bridge.mode is Mode.DISABLED, r.bridge.cause
    assert r.emu._state[1] is cia402.State.SWITCH_ON_DISABLED   # the reset edge reached it
    r.enable()
    r.run(0.05, tau=[0.5, 0.0])
    assert r.bridge.mode is Mode.RUNNING and r.bridge.last_torque[0] > 0


def test_mit_motor_fault_goes_silent_and_faults(rig):
    r = rig("mit", faults=Faults(fault_at=0.4, fault_drive=0))
    r.enable()
    r.run(2.0, tau=[0.5, 0.0], until=_until_fault)
    _assert_safe(r, "no feedback from drive 3", answering=False)


@pytest.mark.parametrize("protocol", PROTOCOLS)
def test_error_frame_faults(rig, protocol):
    r = rig(protocol)
    r.enable()
    r.inject(can.Message(arbitration_id=0x040, is_error_frame=True, data=bytes(8)))
    r.run(0.5, tau=[0.5, 0.0], until=_until_fault)
    _assert_safe(r, "bus-off")


@pytest.mark.parametrize("protocol", PROTOCOLS)
def test_python_can_send_error_faults(rig, protocol):
    r = rig(protocol)
    r.enable()
    real_send = r.buses[0].send

    def broken(msg, timeout=None):
        raise can.CanOperationError("Transmit buffer full")

    r.buses[0].send = broken
    r.run(0.5, tau=[0.5, 0.0], until=_until_fault)
    r.buses[0].send = real_send
    _assert_safe(r, "python-can send error")


@pytest.mark.parametrize("protocol", PROTOCOLS)
def test_velocity_over_its_limit_cuts_torque(rig, protocol):
    r = rig(protocol, velocity_limit=[1.0, 10.0])
    r.enable()
    r.run(2.0, tau=[10.0, 0.0], until=_until_fault)
    _assert_safe(r, "joint1 velocity")


@pytest.mark.parametrize("protocol", PROTOCOLS)
def test_soft_position_limit_cuts_torque_and_blocks_enable(rig, protocol):
    r = rig(protocol, position_upper=[-1.4, 3.0])   # the arm hangs at -pi/2
    r.enable()
    r.run(2.0, tau=[6.0, 0.0], until=_until_fault)
    _assert_safe(r, "joint1 at")
    r.bridge.reset_fault()          # still moving out: enable is refused while outside
    r.run(0.01)
    assert r.bridge._outside(r.bridge.sample.q)
    ok, why = r.bridge.enable(True, time.monotonic())
    assert not ok and "outside its soft limits" in why


@pytest.mark.parametrize("protocol", PROTOCOLS)
def test_malformed_frames_dropped_replies_and_latency_are_survived(rig, protocol):
    r = rig(protocol, faults=Faults(malformed_hz=200.0, drop_fraction=0.1, latency=0.003, seed=2))
    r.enable()
    r.run(1.0, tau=[0.3, 0.0])
    assert r.bridge.mode is Mode.RUNNING, r.bridge.cause
    assert r.drives.unexpected_frames > 50
    assert r.bridge.missed.min() > 0                # the dropped replies show as missed cycles
    assert r.bridge.last_torque[0] > 0


@pytest.mark.parametrize("protocol", PROTOCOLS)
def test_stop_leaves_the_drives_disabled(rig, protocol):
    r = rig(protocol)
    r.enable()
    r.run(0.05, tau=[0.5, 0.0])
    r.bridge.stop()
    end = time.monotonic() + 2.0  # the emulator's thread takes the frames when it runs next
    while r.emu.tau_motor.any() or any(r.emu._motor_mode if protocol == "mit" else
                                       (s is not cia402.State.SWITCH_ON_DISABLED for s in r.emu._state)):
        if time.monotonic() > end:
            break
        time.sleep(0.005)
    if protocol == "mit":
        assert r.emu._motor_mode == [False, False]
    else:
        assert r.emu._state == [cia402.State.SWITCH_ON_DISABLED] * 2
        # no PDOs, so no RPDO deadline: a drive set to fault on it in any state does not
        assert [r.emu.nmt(i) for i in range(2)] == ["PRE-OPERATIONAL"] * 2
    assert not r.emu.tau_motor.any()


def test_commands_checked_before_they_count(rig):
    b = rig("mit").bridge
    now = 100.0
    assert np.allclose(b.check_command(["joint2", "joint1"], [1.0, 2.0], now - 0.001, now, 0.001), [2.0, 1.0])
    assert b.check_command(["joint1", "joint2"], [1.0, 2.0], now + 0.004, now, 0.0) is not None  # skew < 5 ms
    for names, effort, stamp, received_age, cause in (
            (["joint1", "joint2"], [1.0, 2.0], now - 0.5, 0.0, "stale: 500.0 ms old"),
            # freshly stamped, but received long ago by the steady clock (a stepped system clock)
            (["joint1", "joint2"], [1.0, 2.0], now, 0.5, "stale: received 500.0 ms ago"),
            (["joint1", "joint2"], [1.0, 2.0], now, math.nan, "stale: received"),
            (["joint1", "joint2"], [1.0, 2.0], now + 0.5, 0.0, "future"),
            (["joint1", "joint2"], [1.0, 2.0], now + 0.006, 0.0, "6.0 ms in the future (clock_skew 5 ms)"),
            (["joint1", "joint2"], [1.0], now, 0.0, "names but"),
            (["joint1", "jointX"], [1.0, 2.0], now, 0.0, "unknown joint"),
            (["joint1"], [1.0], now, 0.0, "missing"),
            (["joint1", "joint2"], [math.nan, 2.0], now, 0.0, "non-finite"),
            (["joint1", "joint2"], [1.0, math.inf], now, 0.0, "non-finite")):
        assert b.check_command(names, effort, stamp, now, received_age) is None
        assert cause in b.command_issue, b.command_issue


def test_cia402_start_up_fails_clearly_without_drives():
    bus = can.Bus(interface="virtual", channel=uuid.uuid4().hex)
    try:
        d = Cia402Drives(bus, [5], [4096], [1.0], [1.0], 1000.0)
        with pytest.raises(RuntimeError, match="drive 5: start-up SDO failed"):
            d.start(sdo_timeout=0.05)
    finally:
        bus.shutdown()


def test_cia402_start_up_stops_on_a_drive_without_the_rpdo_deadline(monkeypatch):
    """A drive whose RPDO1 has no event timer (0x1400:05) cannot watch the bridge: the
    start-up says so; ``drive_timeout_ms: 0`` would run without."""
    import cfontsm_ros.emulation.cia402_emulator as emulator
    full = emulator.object_dictionary

    def no_deadline(node_id):
        od = full(node_id)
        del od[0x1400].subindices[5], od[0x1400].names["Event timer"]
        return od

    monkeypatch.setattr(emulator, "object_dictionary", no_deadline)
    with pytest.raises(RuntimeError, match=r"drive 3: RPDO1 event timer 0x1400:05 = 100 ms not taken"):
        VirtualArm("cia402", drive_timeout_ms=100)


def test_cia402_start_up_zeroes_the_torque_offset_and_checks_the_mode(monkeypatch):
    """0x60B2 is added to every target torque: a drive that kept one would push with zero
    commanded. It is written 0 and read back; 0x6061 must show CST before the first enable.
    A drive that does not take either stops the start-up, naming the object."""
    import cfontsm_ros.emulation.cia402_emulator as emulator
    full = emulator.object_dictionary

    def with_offset(node_id):
        od = full(node_id)
        od[cia402.TORQUE_OFFSET].default = 250       # 25 % of rated torque, left by a tuning tool
        return od

    monkeypatch.setattr(emulator, "object_dictionary", with_offset)
    arm = VirtualArm("cia402")
    try:
        assert [node.sdo[cia402.TORQUE_OFFSET].raw for node in arm.emulator.nodes] == [0, 0]
        assert [node.sdo[0x6061].raw for node in arm.emulator.nodes] == [cia402.MODE_CST] * 2
    finally:
        arm.close()

    def no_offset(node_id):
        od = full(node_id)
        del od[cia402.TORQUE_OFFSET]
        return od

    monkeypatch.setattr(emulator, "object_dictionary", no_offset)
    with pytest.raises(RuntimeError, match=r"drive 3: torque offset 0x60B2 = 0 not taken"):
        VirtualArm("cia402")
    monkeypatch.setattr(emulator, "object_dictionary", full)
    writes = emulator.Cia402Emulator._on_write
    monkeypatch.setattr(emulator.Cia402Emulator, "_on_write",    # a drive that stays in its mode
                        lambda self, i, index, sub, data: None if index == 0x6060 else writes(self, i, index, sub, data))
    with pytest.raises(RuntimeError, match=r"drive 3: modes of operation display 0x6061 = 0 after writing 0x6060 = 10"):
        VirtualArm("cia402")


def test_a_late_cycle_while_disabled_is_no_fault(rig):
    r = rig("mit", feedback_timeout=0.05)
    r.run(0.05)
    time.sleep(0.12)                                 # stalls with the drives disabled
    r.run(0.05)
    assert r.bridge.mode is Mode.DISABLED and not r.bridge.last_torque.any(), r.bridge.cause
    r.enable()


def test_a_late_bridge_cycle_is_named_as_such(rig):
    r = rig("mit", feedback_timeout=0.05)
    r.enable()
    time.sleep(0.12)                                 # the bridge itself stalls
    r.run(0.01, tau=[0.5, 0.0])
    _assert_safe(r, "bridge cycle", answering=True)
    # with the drives' own timeout shorter than the feedback timeout, that one counts
    r = rig("mit", drive_timeout_ms=100, feedback_timeout=1.0)
    r.enable()
    time.sleep(0.15)
    r.run(0.01, tau=[0.5, 0.0])
    _assert_safe(r, "over the drives' own timeout (100 ms)", answering=True)


def test_cia402_malformed_emcy_faults_and_a_malformed_heartbeat_is_dropped(rig):
    """canopen unpacks EMCY and heartbeat frames without a length check: a short one used to
    raise out of the cycle. Now a short EMCY is a fault naming it (the drive's error cannot be
    read), an empty heartbeat is counted, described and dropped."""
    r = rig("cia402")
    r.enable()
    r.inject(can.Message(arbitration_id=0x700 + 3, data=b"", is_extended_id=False))
    r.run(0.1, tau=[0.5, 0.0])
    assert r.bridge.mode is Mode.RUNNING, r.bridge.cause
    assert "0x703 [0]" in r.drives.last_unexpected and "heartbeat has 1 data byte" in r.drives.last_unexpected
    r.inject(can.Message(arbitration_id=0x080 + 7, data=bytes([0x10, 0x23, 0x03]), is_extended_id=False))
    r.run(0.5, tau=[0.5, 0.0], until=_until_fault)
    _assert_safe(r, "drive 7: malformed EMCY 0x087 with 3 data bytes [10 23 03]")


def test_cia402_drive_still_in_fault_after_the_reset_is_latched_and_the_other_gets_no_torque(rig, monkeypatch):
    """A drive that does not leave fault on the reset edge: within the reset window neither
    joint gets torque (the bridge enabled meanwhile), then the fault is latched again with the
    cause it had; no reset edges after that."""
    import cfontsm_ros.emulation.cia402_emulator as emulator
    stuck = emulator.cia402.drive_transition
    monkeypatch.setattr(emulator.cia402, "drive_transition",
                        lambda cur, cw, last: cur if cur is cia402.State.FAULT else stuck(cur, cw, last))
    # a window of 1.5 s (under an enable timeout of 3 s): "still within it" survives a host stall
    monkeypatch.setattr("cfontsm_ros.hardware.cia402_drives.RESET_WINDOW", 1.5)
    r = rig("cia402", faults=Faults(fault_at=0.5, fault_drive=1), enable_timeout=3.0)
    r.enable()
    r.run(2.0, tau=[0.5, 0.0], until=_until_fault)
    r.run(0.5, until=lambda b: r.drives.state(1) == "fault")   # its EMCY comes before the statusword
    assert r.bridge.reset_fault()[0]
    r.run(0.02)
    ok, why = r.bridge.enable(True, time.monotonic())
    assert ok, why
    r.run(0.2, tau=[0.5, 0.0])
    assert r.bridge.mode is Mode.RUNNING, r.bridge.cause        # still within the reset window
    assert not r.bridge.last_torque.any() and not r.emu.tau_motor.any(), r.emu.tau_motor
    assert "until every drive is enabled (7: fault)" in r.bridge.command_issue, r.bridge.command_issue
    r.run(2.5, tau=[0.5, 0.0], until=_until_fault)
    _assert_safe(r, "drive 7 still in fault (statusword 0x0208) 1500 ms after the fault reset; "
                    "before it: drive 7: EMCY 0x2310")
    assert r.drives._cw[1] == cia402.DISABLE_VOLTAGE               # no more reset edges


@pytest.mark.parametrize("protocol", PROTOCOLS)
def test_no_torque_to_any_drive_until_every_drive_is_enabled(rig, protocol):
    r = rig(protocol)
    r.enable()
    enabled = r.drives.enabled
    r.drives.enabled = lambda: [True, False]       # drive 7 dropped out of its enabled state
    r.run(0.1, tau=[2.0, -1.0])
    assert r.bridge.mode is Mode.RUNNING and not r.bridge.last_torque.any()
    assert "until every drive is enabled (7:" in r.bridge.command_issue
    assert np.abs(r.emu.tau_motor).max() < 0.01, r.emu.tau_motor   # MIT: the nearest code to 0
    r.drives.enabled = enabled
    r.run(2.0, tau=[2.0, -1.0], until=lambda b: np.abs(r.emu.tau_motor).min() > 0.1)
    assert np.abs(r.emu.tau_motor).min() > 0.1, r.emu.tau_motor


def test_mit_exit_motor_mode_that_failed_to_send_is_sent_again(rig):
    from cfontsm_ros.can import mit
    r = rig("mit")
    r.enable()
    real_send, exits = r.buses[0].send, []

    def first_exit_fails(msg, timeout=None):
        if bytes(msg.data) == mit.EXIT_MOTOR_MODE:
            exits.append(msg.arbitration_id)
            if exits.count(msg.arbitration_id) == 1:
                raise can.CanOperationError("Transmit buffer full")
        return real_send(msg, timeout)

    r.buses[0].send = first_exit_fails
    assert r.bridge.enable(False, time.monotonic())[0]
    r.run(0.1)
    assert r.bridge.mode is Mode.FAULT and "python-can send error" in r.bridge.cause   # a send error is a fault
    assert sorted(exits) == [3, 3, 7, 7] and r.emu._motor_mode == [False, False], (exits, r.emu._motor_mode)
    assert r.drives.enabled() == [False, False]


@pytest.mark.parametrize("name,value,at_motor", [
    ("position_upper", [6.3, 3.0], "12.7 at the motor, outside its MIT position range [-12.5, 12.5]"),  # 2 q + 0.1
    ("position_lower", [-3.0, -4.3], "12.7 at the motor"),                   # mirrored: -3 q - 0.2
    ("velocity_limit", [10.0, 22.0], "66 at the motor, outside its MIT velocity range [-65, 65]"),   # 3 x 22
    ("torque_limit", [37.0, 10.0], "18.5 at the motor, outside its MIT torque range [-18, 18]"),     # 37 / 2
])
def test_mit_limits_that_the_value_ranges_cannot_carry_are_refused(name, value, at_motor):
    """A soft limit beyond the MIT position range could never trip (the reading saturates at
    the range's end); a velocity limit beyond the velocity range neither; a torque limit beyond
    the torque range would be clamped unseen. CiA 402 has no such ranges."""
    with pytest.raises(ValueError, match=rf"parameter '{name}' = .* for motor \d: {re.escape(at_motor)}"):
        VirtualArm("mit", **{name: value})
    VirtualArm("cia402", **{name: value}).close()


def test_cia402_losing_tpdo1_alone_is_no_feedback(rig):
    """TPDO2 (velocity, torque) still comes, TPDO1 (statusword, position) does not: the
    sample is incomplete, so the feedback is stale and the bridge faults."""
    r = rig("cia402")
    r.enable()
    reply = r.emu._reply
    r.emu._reply = lambda cob, data: None if cob == 0x180 + 7 else reply(cob, data)
    r.run(1.0, tau=[0.5, 0.0], until=_until_fault)
    _assert_safe(r, "no feedback from drive 7 (joint2)", answering=False)   # 7's statusword: frozen
    assert r.emu._state == [cia402.State.SWITCH_ON_DISABLED] * 2 and not r.emu.tau_motor.any()


def test_cia402_link_encoder_beside_the_motors_gives_both_angles(rig):
    """feedback both: TPDO3 mapped with 0x60E4:01; the sample's angle is the link encoder's (the
    plant's q, counted against joint 2 as configured), th the motor's through the transmission,
    the cable's deflection between them; the link's velocity follows the plant's."""
    r = rig("cia402", feedback="both")
    for node in r.emu.nodes:
        assert [node.sdo[0x1A02][k].raw for k in range(1, node.sdo[0x1A02][0].raw + 1)] == [0x60E40120]
    r.enable()
    seen, true = [], []
    t0 = time.monotonic()
    while (t := time.monotonic() - t0) < 1.0:   # a 2 Hz swing: the samples' age (a few ms) moves it little
        swing = math.sin(4 * math.pi * t)
        s = r.bridge.cycle(time.monotonic(), np.array([0.5 + 1.0 * swing, -0.4 * swing]))
        seen.append(np.r_[s.q, s.dq, s.th - s.q])
        true.append(np.r_[r.emu.plant.q, r.emu.plant.dq, r.emu.plant.th - r.emu.plant.q])
        time.sleep(0.0008)
    assert r.bridge.mode is Mode.RUNNING, r.bridge.cause
    seen, true = np.array(seen[200:]), np.array(true[200:])
    rms = lambda x: np.sqrt(np.mean(np.square(x), axis=0))  # noqa: E731
    assert np.all(rms(seen[:, :2] - true[:, :2]) < 0.01)                            # rad
    assert np.all(rms(true[:, 2:4]) > 0.2) and np.all(rms(seen[:, 2:4] - true[:, 2:4]) < 0.2 * rms(true[:, 2:4]))
    link_count = 2 * math.pi / np.array([2 ** 19, 2 ** 18])
    assert np.all(rms(true[:, 4:]) > 10 * link_count)                               # the cable's deflection
    assert np.all(rms(seen[:, 4:] - true[:, 4:]) < 0.5 * rms(true[:, 4:])), (rms(seen[:, 4:]), rms(true[:, 4:]))


def test_cia402_a_sample_is_its_tpdos_in_order_between_two_syncs():
    """Parts out of order, a part lost, or a reply straddling our next SYNC make no sample:
    a late TPDO3 beside the next reply's TPDO1 and TPDO2 would put two instants in one."""
    with can.Bus(interface="virtual", channel=uuid.uuid4().hex) as bus:
        d = Cia402Drives(bus, [5], [4096], [1.0], [1.0], 1000.0, link_counts_per_rev=[2 ** 19])

        def parts(*bits, sync=True):
            d._syncs += sync
            for b in bits:
                d._part(0, b, 0.0)
            return int(d.frames_in[0])

        assert parts(0b001, 0b010, 0b100) == 1            # TPDO1, 2, 3 of one SYNC
        assert parts(0b100, 0b001, 0b010) == 1            # the reply before's TPDO3, then this one's 1, 2
        assert parts(0b100) == 1                          # ... and its 3 after our next SYNC
        assert parts(0b010, 0b100) == 1                   # TPDO1 lost
        assert parts(0b001, 0b100) == 1                   # TPDO2 lost
        assert parts(0b001, 0b010, 0b100) == 2


def test_cia402_losing_tpdo3_alone_is_no_feedback(rig):
    r = rig("cia402", feedback="both")
    r.enable()
    reply = r.emu._reply
    r.emu._reply = lambda cob, data: None if cob == 0x380 + 3 else reply(cob, data)
    r.run(1.0, tau=[0.5, 0.0], until=_until_fault)
    _assert_safe(r, "no feedback from drive 3 (joint1)", answering=False)


def test_mit_has_no_link_encoder_beside_the_motors():
    with pytest.raises(ValueError, match="MIT"):
        VirtualArm("mit", feedback="both")


def test_cia402_a_fault_after_the_reset_latches_within_the_reset_window(rig, monkeypatch):
    """Reset edges go only to the drives in a 402 fault state at reset_fault. Drive 7 had a
    warning EMCY (it stayed out of fault): once running again, a fault of its (no EMCY) must
    latch, not be reset unseen while the window runs."""
    monkeypatch.setattr("cfontsm_ros.hardware.cia402_drives.RESET_WINDOW", 30.0)
    r = rig("cia402")
    r.enable()
    r.inject(can.Message(arbitration_id=0x080 + 7, data=bytes([0x10, 0x42, 0x08, 0, 0, 0, 0, 0]), is_extended_id=False))
    r.run(0.5, tau=[0.5, 0.0], until=_until_fault)
    assert "drive 7: EMCY 0x4210" in r.bridge.cause, r.bridge.cause
    r.run(0.05)
    assert r.bridge.reset_fault()[0]
    r.enable()
    go, watchdogs = [True], r.emu._watchdogs

    def fault_7(t):            # in the emulator's thread, between its frames
        if go and go.pop():
            r.emu._state[1], r.emu.tau_motor[1] = cia402.State.FAULT, 0.0
        watchdogs(t)

    r.emu._watchdogs = fault_7
    r.run(1.0, tau=[0.5, 0.0], until=_until_fault)
    _assert_safe(r, "drive 7 in fault (statusword 0x0208)", answering=False)
    assert r.emu._state[1] is cia402.State.FAULT        # no reset edge reached it


@pytest.mark.parametrize("fail", ["once", "always"])
def test_cia402_stop_leaves_operational_a_drive_whose_disable_did_not_go_out(rig, fail):
    """stop() sends each disable again when python-can could not; a drive it never reached
    stays NMT operational (PDOs and their deadline still apply), so its own watchdog removes
    the torque it holds, and stop() names it."""
    r = rig("cia402", drive_timeout_ms=100)
    r.enable()
    r.run(0.1, tau=[2.0, -1.0])
    real_send, failed = r.buses[0].send, []

    def lossy(msg, timeout=None):
        if msg.arbitration_id == 0x200 + 7 and (fail == "always" or not failed):
            failed.append(msg)
            raise can.CanOperationError("Transmit buffer full")
        return real_send(msg, timeout)

    r.buses[0].send = lossy
    why = r.bridge.stop()
    r.buses[0].send = real_send
    want, end = ["PRE-OPERATIONAL", "PRE-OPERATIONAL" if fail == "once" else "OPERATIONAL"], time.monotonic() + 2.0
    while (r.emu.tau_motor.any() or [r.emu.nmt(i) for i in range(2)] != want) and time.monotonic() < end:
        time.sleep(0.005)
    assert r.emu.nmt(0) == "PRE-OPERATIONAL" and r.emu._state[0] is cia402.State.SWITCH_ON_DISABLED
    assert not r.emu.tau_motor.any(), r.emu.tau_motor
    if fail == "once":
        assert why == "" and len(failed) == 1
        assert r.emu.nmt(1) == "PRE-OPERATIONAL" and r.emu._state[1] is cia402.State.SWITCH_ON_DISABLED
    else:
        assert "drive(s) [7]: disable not sent (python-can send error on 0x207" in why, why
        assert "left NMT operational; its RPDO deadline (100 ms) faults it" in why, why
        assert r.emu.nmt(1) == "OPERATIONAL" and r.emu._state[1] is cia402.State.FAULT and r.emu.timeouts == 1


@pytest.mark.parametrize("protocol", PROTOCOLS)
def test_extended_id_and_remote_frames_are_no_replies(rig, protocol):
    """A frame with a 29-bit id equal to a reply's 11-bit id, or a remote frame, is counted
    as unexpected and ignored: the drives send 11-bit data frames."""
    from cfontsm_ros.can import mit
    from cfontsm_ros.can.cia402_objects import TPDO1, TPDO2
    r = rig(protocol)
    r.run(0.1)
    d = r.drives
    time.sleep(0.02)                    # the replies to the last cycle, taken before the frames
    d.poll(time.monotonic())
    before, count, state = d.position.copy(), d.unexpected_frames, d.state(0)
    if protocol == "mit":
        frames = [(0, mit.pack_reply(mit.MitRanges(), 3, 10.0, 0.0, 0.0))]
    else:
        frames = [(0x180 + 3, TPDO1.pack(0x0208, 10 ** 6)), (0x280 + 3, TPDO2.pack(0, 0))]
    for cob, data in frames:
        r.inject(can.Message(arbitration_id=cob, data=data, is_extended_id=True))
    r.inject(can.Message(arbitration_id=frames[0][0], is_remote_frame=True, dlc=len(frames[0][1]), is_extended_id=False))
    d.poll(time.monotonic())
    assert d.unexpected_frames - count == len(frames) + 1, d.last_unexpected
    assert d.last_unexpected.endswith(": a remote frame"), d.last_unexpected
    assert abs(d.position[0] - before[0]) < 0.1 and d.state(0) == state, (d.position, d.state(0))


def test_mit_torque_at_its_limit_never_goes_out_above_it(rig):
    """1.0043 N m at the motor: the nearest 12-bit code decodes to 1.0066; the next one toward
    zero goes out instead."""
    r = rig("mit", torque_limit=[2 * 1.0043, 3 * 1.0043])     # ratio 2 and 3
    r.enable()
    r.run(0.03, tau=[50.0, -50.0])
    limit = np.abs(r.tr.torque_to_motor(r.bridge.torque_limit))
    tau = np.abs(r.emu.tau_motor)
    assert (tau <= limit).all() and (tau > limit - 36 / 4095).all(), (tau, limit)


def test_mit_stop_names_the_motors_it_could_not_take_out_of_motor_mode(rig):
    from cfontsm_ros.can import mit
    r = rig("mit")
    r.enable()
    real_send = r.buses[0].send

    def no_exit(msg, timeout=None):
        if bytes(msg.data) == mit.EXIT_MOTOR_MODE:
            raise can.CanOperationError("Transmit buffer full")
        return real_send(msg, timeout)

    r.buses[0].send = no_exit
    why = r.bridge.stop()
    r.buses[0].send = real_send
    assert why.startswith("MIT motor(s) [3, 7] may stay in motor mode: exit not sent (python-can send error"), why
    assert r.bridge.stop() == ""


def test_mit_set_zero_that_failed_to_send_is_reported(rig):
    """The operator must not be told the zero moved when a motor never got the frame."""
    from cfontsm_ros.can import mit
    r = rig("mit")
    r.run(0.1)
    real_send = r.buses[0].send

    def no_zero_to_7(msg, timeout=None):
        if bytes(msg.data) == mit.SET_ZERO and msg.arbitration_id == 7:
            raise can.CanOperationError("Transmit buffer full")
        return real_send(msg, timeout)

    r.buses[0].send = no_zero_to_7
    why = r.drives.set_zero()  # the rig's offsets are not 0, which the bridge refuses first
    r.buses[0].send = real_send
    assert why.startswith("set_zero not sent to MIT motor(s) [7], their zero is unchanged (python-can"), why
    assert r.drives.set_zero() == ""
