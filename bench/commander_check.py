"""Benchmark: what the commanders check costs per command, and per cycle.

    python bench/commander_check.py [--samples 20000] [--rounds 5]

A sim_plant node in this process (its own rclpy context, never spun) with the allowed
``/controller`` publishing on its command topic from a second node, so the subscription has a
matched publisher and the graph check has trusted it. Timed with ``perf_counter`` around each
call, in rounds that alternate (the machine is shared: compare within a round):

- ``bare``: the callback as it was without the check (keep the message);
- ``on_cmd``: the node's command callback, check included (matched count, then keep);
- ``check``: the check alone (``admit`` of the subscription's matched count), per command;
- ``cycle``: the per-cycle look (``trusted`` of the matched count);
- ``graph``: one graph check (``_count_commanders``: publishers' nodes and matched count),
  which the node runs every 0.1 s, and every 20 ms while it drops commands.

Prints p50 / p99 in µs per round and the ratio of ``on_cmd`` to ``bare`` at p99. Target: the
check under 10 µs per command at p99.
"""

from __future__ import annotations

import argparse
import time

import numpy as np


def timed(call, samples: int) -> np.ndarray:
    t = np.empty(samples)
    pc = time.perf_counter
    for i in range(samples):
        a = pc()
        call()
        t[i] = pc() - a
    return t * 1e6


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--samples", type=int, default=20000)
    ap.add_argument("--rounds", type=int, default=5)
    args = ap.parse_args()

    import rclpy
    from rclpy.context import Context
    from sensor_msgs.msg import JointState

    from cfontsm_ros.nodes.sim_plant import SimPlantNode
    from cfontsm_ros.tools.processes import ros_env

    ros_env()
    ctx = Context()
    rclpy.init(context=ctx)
    plant = SimPlantNode(context=ctx)
    ctrl = rclpy.create_node("controller", context=ctx)
    ctrl.create_publisher(JointState, "motor_torque_cmd", 1)
    sub, c = plant._sub_cmd, plant.commanders
    end = time.monotonic() + 20
    while not (plant._commanders == 1 and c.trusted(sub.get_publisher_count())):  # the graph saw it
        assert time.monotonic() < end, c.issue
        time.sleep(0.05)
        plant._count_commanders()
    msg = JointState(name=["joint1", "joint2"], effort=[1.0, 2.0])
    kept = []

    def bare():
        kept.append(msg)
        kept.pop()

    parts = dict(bare=(bare, args.samples), on_cmd=(lambda: plant._on_cmd(msg), args.samples),
                 check=(lambda: c.admit(sub.get_publisher_count()), args.samples),
                 cycle=(lambda: c.trusted(sub.get_publisher_count()), args.samples),
                 graph=(plant._count_commanders, max(200, args.samples // 50)))
    print(f"per call, µs p50 / p99 ({args.samples} samples; graph {parts['graph'][1]}), {args.rounds} rounds")
    print("round  " + "  ".join(f"{k:>15}" for k in parts) + "   on_cmd/bare p99")
    for r in range(args.rounds):
        pct = {}
        for k, (f, n) in parts.items():
            pct[k] = np.percentile(timed(f, n), [50, 99])
            assert c.dropped == 0, (k, c.dropped, c.issue)   # every command was admitted
        cells = "  ".join(f"{p[0]:6.2f} / {p[1]:6.2f}" for p in pct.values())
        print(f"{r + 1:5d}  {cells}   {pct['on_cmd'][1] / pct['bare'][1]:.1f}x")
    ctrl.destroy_node()
    plant.destroy_node()
    ctx.try_shutdown()


if __name__ == "__main__":
    main()
