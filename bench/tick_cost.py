"""Benchmark: where the controller node's compute per tick goes, part by part, hot and cold.

    python bench/tick_cost.py [--ticks 3000] [--controller cfontsm] [--cpu-dma-latency -1]
                              [--reference steady|blend|trajectory]

Builds the ``controller`` node in this process (no other node, no timer), feeds it a fresh
JointState before every tick and times the parts of its tick: the ROS clock, the joint-state
checks (``_measure``), the reference, the law's ``update()``, the ``~/state`` row, these five
together (``compute``, as the node's diagnostics count it), the law's ``advance()`` (the next
period's history sums, which the tick runs after publishing), and the whole ``_tick()`` (which
also publishes), the latter also as this thread's CPU time (equal to the wall time unless the
thread was preempted), and that tick's compute as the node itself counts it (``node compute``:
tick start to command ready, the figure /diagnostics reports). Three times: hot (ticks back to back), spun (a busy
wait of one period before each tick: the CPU never idles) and cold (sleeping one period before
each tick, as the timer does: the CPU idles and other processes run in between). Spun against
cold separates what waking from idle costs (on a VM, the vCPU halts) from what the tick
costs; ``--cpu-dma-latency 0`` keeps idle CPUs polling while it runs (the nodes'
``cpu_dma_latency``). ``--reference``: what the tick follows, the built-in reference once
blended in (``steady``), while blending in from the pose at enable (``blend``), or a
``~/joint_trajectory`` (``trajectory``, a quintic spline through four points). Prints
p50/p90/p99 per part in µs and the cold/hot ratio of the p50s; the node's target is compute
p99 <= 100 µs (tick start to command ready: every part but the publishing). The
plain-Python reference rows give this machine's floor under the same conditions.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import rclpy
from builtin_interfaces.msg import Duration
from sensor_msgs.msg import JointState
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from cfontsm_ros.control.trajectory import Spline
from cfontsm_ros.nodes.common import hold_cpu_dma_latency
from cfontsm_ros.nodes.controller import ControllerNode
from cfontsm_ros.runtime.controller_loop import SIGNALS
from cfontsm_ros.tools.processes import ros_env

PARTS = ("clock", "measure", "reference", "update", "state row", "compute", "advance", "whole tick", "tick CPU",
         "node compute")
REFERENCE_LOOPS = 200
ZERO = [0.0, 0.0]


def _fixed_work() -> float:
    x = 0.0
    for i in range(REFERENCE_LOOPS):
        x += i * 0.5
    return x


def pause(how: str, period: float) -> None:
    if how == "cold":
        time.sleep(period)
    elif how == "spun":
        end = time.perf_counter() + period
        while time.perf_counter() < end:
            pass


def run_reference(ticks: int, how: str, period: float) -> dict:
    """The empty timing pair and the fixed work, timed as the tick's parts are."""
    pc = time.perf_counter
    out = np.empty((ticks, 2))
    for k in range(ticks):
        pause(how, period)
        a = pc()
        b = pc()
        _fixed_work()
        out[k] = (b - a, pc() - b)
    us = out[ticks // 10:] * 1e6
    return {p: np.percentile(us[:, i], [50, 90, 99]) for i, p in enumerate(("timing pair", "fixed work"))}


def run(node, msg, ticks: int, how: str, period: float) -> dict:
    pc = time.perf_counter
    out = np.empty((ticks, len(PARTS)))
    for k in range(ticks):
        pause(how, period)
        msg.header.stamp = node.get_clock().now().to_msg()
        node._on_state(msg)
        a = pc()
        now_ns = node._now_ns()
        b = pc()
        stamp, t_sample, q, dq, applied = node.loop._measure(now_ns * 1e-9, a)
        c = pc()
        q_d, dq_d, ddq_d = node.loop.reference.at(a - node.loop.t_enable)
        d = pc()
        node.loop.ctrl.update_list(t_sample, q, q_d, dq_d, ddq_d, dq=dq, tau_applied=applied)
        e = pc()
        [x for s in SIGNALS for x in node.loop.ctrl.signals.get(s, ZERO)]
        f = pc()
        node.loop.ctrl.advance()
        f2 = pc()
        msg.header.stamp = node.get_clock().now().to_msg()
        g, cpu = pc(), time.thread_time()
        node._tick()
        cpu, h = time.thread_time() - cpu, pc()
        own = node._stats._buf[(node._stats._i - 1) % len(node._stats._buf), 1]  # the tick's own count
        out[k] = (b - a, c - b, d - c, e - d, f - e, f - a, f2 - f, h - g, cpu, own)
    us = out[ticks // 10:] * 1e6
    return {p: np.percentile(us[:, i], [50, 90, 99]) for i, p in enumerate(PARTS)}


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--ticks", type=int, default=3000)
    p.add_argument("--controller", default="cfontsm")
    p.add_argument("--cpu-dma-latency", type=int, default=-1, help="µs; 0: idle CPUs poll; -1: the system's setting")
    p.add_argument("--reference", choices=("steady", "blend", "trajectory"), default="steady")
    args = p.parse_args()
    ros_env()
    # The state fed in stands still while the reference moves: no following error to judge.
    # A state timeout of 1 s: a stall of the host between feeding and ticking is not a fault
    # here (the checks run the same code either way).
    rclpy.init(args=["--ros-args", "-p", f"controller_type:={args.controller}", "-p", "tracking_error_limit:=0.0",
                     "-p", "state_timeout:=1.0", "-p", "reference.ramp_s:=60.0"])  # blend: all the run
    node = ControllerNode()
    hold_cpu_dma_latency(node, args.cpu_dma_latency)  # released at exit
    # a listener on the commands, as the plant would be: the controller enables only then
    listener = rclpy.create_node("tick_cost_listener")
    listener.create_subscription(JointState, "motor_torque_cmd", lambda m: None, 1)
    end = time.monotonic() + 10.0
    while not node._pub_cmd.get_subscription_count() and time.monotonic() < end:
        rclpy.spin_once(node, timeout_sec=0.02)
    msg = JointState(name=["joint1", "joint2"], position=[-0.9, 0.35], velocity=[0.0, 0.0], effort=[0.0, 0.0])
    msg.header.stamp = node.get_clock().now().to_msg()
    node._on_state(msg)
    ok, why = node._enable()
    if not ok:
        raise SystemExit(why)
    if args.reference == "steady":
        node.loop.t_enable -= node.get_parameter("reference.ramp_s").value  # past the blend-in
    elif args.reference == "trajectory":  # slow enough to pass the limits, long enough for the run
        node._on_trajectory(JointTrajectory(joint_names=["joint1", "joint2"], points=[
            JointTrajectoryPoint(positions=p, time_from_start=Duration(sec=20 * k))
            for k, p in enumerate(([-0.5, 0.1], [-0.7, 0.6], [-0.2, 0.0]), start=1)]))
        if not isinstance(node.loop.reference, Spline):
            raise SystemExit("the joint trajectory was rejected")
    period = 1.0 / node.rate_hz
    res = {how: run(node, msg, args.ticks, how, period) | run_reference(args.ticks, how, period)
           for how in ("hot", "spun", "cold")}
    if node.loop.mode.value != "running":  # a faulted tick only publishes zero: its figures would mislead
        raise SystemExit(f"the controller left running: {node.loop.cause}")
    print(f"controller {args.controller}, reference {args.reference}, {args.ticks} ticks each; µs")
    print(f"  {'part':<11}" + "".join(f" {how + ' p50':>9} {'p90':>6} {'p99':>6} " for how in res) + "  cold/hot p50")
    for part in res["hot"]:
        if part == "timing pair":
            print(f"  reference: plain Python, {REFERENCE_LOOPS} multiply-adds, no ROS")
        row = "".join(f" {r[part][0]:9.1f} {r[part][1]:6.1f} {r[part][2]:6.1f} " for r in res.values())
        print(f"  {part:<11}{row}  {res['cold'][part][0] / res['hot'][part][0]:6.2f}x")
    listener.destroy_node()
    node.destroy_node()
    rclpy.try_shutdown()


if __name__ == "__main__":
    main()
