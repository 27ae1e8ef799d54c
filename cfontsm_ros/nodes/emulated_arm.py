"""``emulated_arm``: ``drive_emulator`` and ``bridge`` in one process on a python-can virtual
bus, standing in for the arm the way ``sim_plant`` does, but through the whole CAN path:
the bridge's frames, state machine, limits and faults. One process instead of two bus
clients and a relay, so a small machine keeps up at 1 kHz. Takes the hardware YAML
(``config/hardware_mit.yaml`` or ``hardware_cia402.yaml``); ``can.*`` are set to virtual, and
the bridge's ``feedback`` to what the emulated drives' encoders see (``feedback``, default motor).
"""

from __future__ import annotations

from rclpy.parameter import Parameter

from .bridge import BridgeNode
from .common import run
from .drive_emulator import DriveEmulatorNode


def _nodes():
    bus = [Parameter("can.interface", value="virtual"), Parameter("can.channel", value="emulated_arm")]
    emulator = DriveEmulatorNode(parameter_overrides=bus)   # powered before the master starts
    try:
        return [emulator, BridgeNode(parameter_overrides=bus + [Parameter("feedback", value=emulator.emu.feedback)])]
    except Exception:
        emulator.safe_stop()
        raise


def main(args=None) -> int:
    return run(_nodes, args)


if __name__ == "__main__":
    raise SystemExit(main())
