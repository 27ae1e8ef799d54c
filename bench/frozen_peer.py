"""Benchmark: does a frozen subscriber stall the loop that publishes to it?

    python bench/frozen_peer.py [--stack sim|can] [--protocol mit|cia402] [--freezes 40] [--hold 0.3]

A process that stops (SIGSTOP here; a debugger, a swap storm or a hung driver on the arm) while
it holds the lock of its Fast DDS shared-memory port makes every process that publishes to it
wait in ``rcl_publish`` until the port's health check gives up (1 s by default), with the GIL
held, so the whole publishing process stops. Under ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``
rmw_fastrtps always adds that transport.

``--stack sim``: sim_plant and the controller; sim_plant is frozen, the controller's
``motor_torque_cmd`` is watched. ``--stack can``: emulated_arm (bridge + drive emulator) and the
controller; the controller is frozen, the bridge's ``joint_states`` is watched. Each freeze
lasts ``--hold`` s; then the frozen node is continued and the nodes are enabled again (the
bridge's fault reset first). For each freeze the script takes the longest gap between the
stamps of the watched topic from the freeze to 1.5 s after its end, and prints how many
freezes stalled the publisher (gap > 20 ms) and the gaps: a stalled publisher waits as long
as its peer is frozen, up to the health check's 1 s.
"""

from __future__ import annotations

import argparse
import os
import signal
import time

import numpy as np
from std_srvs.srv import Trigger

from cfontsm_ros.config import config_dir
from cfontsm_ros.tools.observer import PLANT_STATUS, Observer, enable_nodes
from cfontsm_ros.tools.processes import ros_env, start_node, stop_node


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--stack", choices=("sim", "can"), default="sim")
    p.add_argument("--protocol", choices=("mit", "cia402"), default="mit")
    p.add_argument("--freezes", type=int, default=40)
    p.add_argument("--hold", type=float, default=0.3, help="s each freeze lasts")
    args = p.parse_args()
    ros_env()
    cfg = config_dir()
    timeout = ["state_timeout:=0.05"]
    if args.stack == "sim":
        peer = start_node("sim_plant", [cfg / "sim_plant.yaml"])
        loop = start_node("controller", [cfg / "controller.yaml"], timeout)
        frozen, topic, nodes = peer, "motor_torque_cmd", ["controller"]
    else:
        arm = start_node("emulated_arm", [cfg / f"hardware_{args.protocol}.yaml"],
                         ["bridge:feedback_timeout:=0.1", "bridge:command_timeout:=0.05"])
        ctrl = start_node("controller", [cfg / "controller.yaml"], timeout)
        peer, loop = ctrl, arm
        frozen, topic, nodes = ctrl, "joint_states", ["bridge", "controller"]
    rec = Observer()
    gaps = []
    try:
        rec.spin_for(3.0)
        enable_nodes(rec, nodes, heard_by=PLANT_STATUS[args.stack])
        rec.spin_for(1.0)
        for _ in range(args.freezes):
            rec.decode()
            rec.data[topic].clear()
            t0 = time.time()  # the stamps are ROS (system) time
            os.kill(frozen.pid, signal.SIGSTOP)
            rec.spin_for(args.hold)
            os.kill(frozen.pid, signal.SIGCONT)
            rec.spin_for(1.5)
            st = np.array([s for s, _, _ in rec.decode()[topic] if s >= t0 - 0.01])
            gaps.append(float(np.diff(st).max()) if st.size > 1 else args.hold + 1.5)  # none: all of it
            if args.stack == "can":  # with its commands gone stale the arm may fall past the velocity limit
                rec.call("bridge/reset_fault", Trigger, Trigger.Request(), timeout=5.0)
            enable_nodes(rec, nodes, heard_by=PLANT_STATUS[args.stack])
            rec.spin_for(0.5)
    finally:
        stop_node(loop)
        stop_node(peer)
        rec.close()
    g = np.array(gaps) * 1e3
    stalled = g[g > 20.0]
    who = "controller (sim_plant frozen)" if args.stack == "sim" else f"bridge, {args.protocol} (controller frozen)"
    print(f"{who}: {args.freezes} freezes of {args.hold * 1e3:.0f} ms, "
          f"RMW_FASTRTPS_PUBLICATION_MODE={os.environ.get('RMW_FASTRTPS_PUBLICATION_MODE', 'default')}")
    print(f"  {topic} stalled (gap > 20 ms) in {stalled.size} of {g.size} freezes "
          f"({100.0 * stalled.size / g.size:.0f} %); gaps {np.sort(stalled).round(0).tolist()} ms")
    print(f"  longest gap without a stall: {g[g <= 20.0].max() if (g <= 20.0).any() else float('nan'):.1f} ms")


if __name__ == "__main__":
    main()
