"""Benchmark: what a parameter set costs the running loop (tuning while it runs).

    python bench/gain_set.py [--sets 30] [--window 0.15]

1. In this process, no ROS: ``Controller.set_gains`` on ``cfontsm`` for a new order (a
   ``lambda1`` never set before, so its operator tail is built and checked), a live gain
   (``k1``) and nothing new, ms p50 / max.
2. sim_plant and the controller as processes, the controller running: parameter sets through
   the controller's ``set_parameters`` service (what ``ros2 param set`` calls), in turn a new
   ``cfontsm.lambda1``, a new ``cfontsm.k1`` and a new ``tracking_error_limit``. The parameter callbacks run on
   the loop's executor, between two ticks, so a set shows as a longer gap between two
   ``motor_torque_cmd`` stamps. For each set the script takes the longest gap from the call to
   ``--window`` s after the reply, and for comparison the same in a window just before it with
   no set. It prints both (p50 / max, ms), the ratio of the p50s, how many ticks sim_plant
   spent on zero torque meanwhile (a gap over its ``command_timeout``, 20 ms, gives zero torque),
   and the controller's mode at the end.
"""

from __future__ import annotations

import argparse
import random
import time

import numpy as np

from cfontsm_ros.config import config_dir, controller_gains
from cfontsm_ros.control import make_controller
from cfontsm_ros.tools.observer import PLANT_STATUS, Observer, enable_nodes
from cfontsm_ros.tools.processes import ros_env, start_node, stop_node


def core_costs(sets: int) -> dict:
    """ms per ``set_gains`` of each kind, on a controller that has run."""
    ctrl = make_controller("cfontsm", controller_gains("cfontsm"), 2, 1e-3)
    for k in range(200):
        ctrl.update_list(k * 1e-3, [0.01, -0.01], [0.0, 0.0], [0.0, 0.0], [0.0, 0.0])
    out = {"new lambda1": [], "new k1": [], "same values": []}
    for i in range(sets):
        lam = random.uniform(0.2, 0.8)
        for kind, gains in (("new lambda1", {"lambda1": [lam, lam + 0.01]}),
                            ("new k1", {"k1": [30.0 + i, 40.0]}), ("same values", {})):
            t = time.perf_counter()
            ctrl.set_gains(gains)
            out[kind].append((time.perf_counter() - t) * 1e3)
    return out


def longest_gap(rec: Observer, t0: float, t1: float) -> float:
    """The longest gap (ms) between motor_torque_cmd stamps from ``t0`` to ``t1`` (ROS time, s)."""
    st = np.array([s for s, _, _ in rec.decode()["motor_torque_cmd"] if t0 <= s <= t1])
    rec.data["motor_torque_cmd"].clear()
    return float(np.diff(st).max()) * 1e3 if st.size > 1 else (t1 - t0) * 1e3  # none at all: all of it


def set_parameter(rec: Observer, client, name: str, value) -> None:
    from rcl_interfaces.srv import SetParameters
    from rclpy.parameter import Parameter

    fut = client.call_async(SetParameters.Request(parameters=[Parameter(name, value=value).to_parameter_msg()]))
    if not rec.spin_for(10.0, until=fut.done) or not fut.result().results[0].successful:
        raise RuntimeError(f"set {name} = {value}: {fut.result().results[0].reason if fut.done() else 'no reply'}")


def node_costs(sets: int, window: float) -> tuple[dict, list, int, str]:
    from rcl_interfaces.srv import SetParameters

    ros_env()
    cfg = config_dir()
    plant = start_node("sim_plant", [cfg / "sim_plant.yaml"])
    ctrl = start_node("controller", [cfg / "controller.yaml"], ["state_timeout:=0.05"])
    rec = Observer()
    gaps = {"cfontsm.lambda1": [], "cfontsm.k1": [], "tracking_error_limit": []}
    quiet = []
    try:
        client = rec.node.create_client(SetParameters, "controller/set_parameters")
        if not client.wait_for_service(timeout_sec=30.0):
            raise RuntimeError("controller/set_parameters not available")
        rec.spin_for(2.0)
        enable_nodes(rec, ["controller"], heard_by=PLANT_STATUS["sim"])
        rec.spin_for(2.0)
        zero_before = int(rec.diagnostics[PLANT_STATUS["sim"]]["zero_torque_ticks"])
        for i in range(sets):
            name = list(gaps)[i % len(gaps)]
            lam = random.uniform(0.2, 0.8)
            value = {"cfontsm.lambda1": [lam, lam + 0.01], "cfontsm.k1": [30.0 + i, 40.0],
                     "tracking_error_limit": 0.25 + 1e-3 * i}[name]
            rec.decode()
            rec.data["motor_torque_cmd"].clear()
            t0 = time.time()  # stamps are ROS (system) time
            rec.spin_for(window)
            quiet.append(longest_gap(rec, t0, time.time()))
            t0 = time.time()
            set_parameter(rec, client, name, value)
            rec.spin_for(window)
            gaps[name].append(longest_gap(rec, t0, time.time()))
        rec.diagnostics.clear()
        rec.spin_for(3.0, until=lambda: len(rec.diagnostics) >= 2)
        zero = int(rec.diagnostics[PLANT_STATUS["sim"]]["zero_torque_ticks"]) - zero_before
        mode = rec.diagnostics["controller: loop"]["mode"]
    finally:
        stop_node(ctrl)
        stop_node(plant)
        rec.close()
    return gaps, quiet, zero, mode


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--sets", type=int, default=30, help="parameter sets to the running node")
    p.add_argument("--window", type=float, default=0.15, help="s watched after each set, and before it")
    args = p.parse_args()
    print("Controller.set_gains on cfontsm, in this process (ms, p50 / max):")
    for kind, ms in core_costs(max(args.sets, 20)).items():
        print(f"  {kind:<12} {np.percentile(ms, 50):7.3f} / {max(ms):7.3f}")
    gaps, quiet, zero, mode = node_costs(args.sets, args.window)
    q50 = np.percentile(quiet, 50)
    print(f"running node, longest motor_torque_cmd gap per {args.window:g} s window (ms, p50 / max):")
    print(f"  {'no set':<21} {q50:7.2f} / {max(quiet):7.2f}")
    for name, g in gaps.items():
        print(f"  {name:<21} {np.percentile(g, 50):7.2f} / {max(g):7.2f}   p50 {np.percentile(g, 50) / q50:.2f} x no set")
    print(f"sim_plant ticks on zero torque during the sets: {zero}; controller mode at the end: {mode}")


if __name__ == "__main__":
    main()
