"""Emulated drives, backed by the cable-driven plant model, so the CAN path runs with no hardware.

One emulator class per protocol (:mod:`.mit_emulator`, :mod:`.cia402_emulator`) over
:class:`~.emulator.DriveEmulator`, found by name in :data:`~.emulator.EMULATORS`; fault
injection with :class:`~.emulator.Faults`; :class:`~.loopback.VirtualArm`, a bridge and emulated
drives on one virtual bus for tests and benchmarks. No ROS. May import :mod:`..can`,
:mod:`..plant` and :mod:`..hardware`.
"""
