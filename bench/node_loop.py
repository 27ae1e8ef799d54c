"""Benchmark: the controller node's loop against a bare rclpy steady timer, per executor.

    python bench/node_loop.py [--seconds 15] [--rate 1000] [--executors events,single] [--priority 0]
                              [--middleware-priority 0] [--pin] [--cpu-dma-latency -1]

For each executor (SingleThreadedExecutor, EventsExecutor) this starts sim_plant and the
controller (cfontsm, enabled once sim_plant hears it) as separate processes, and beside them a bare node with only a
steady timer at the same rate and the same executor, on loopback. The bare timer joins the
graph before the controller is enabled (a participant joining a running loop is another test)
and counts from one second after the enable. After ``--seconds`` it reads the controller's and
sim_plant's /diagnostics and the bare timer's own
figures and prints: achieved rate, period p50/p99/max, p99 of |period - nominal|, compute time
p99 (sample to command ready), whole-tick p99, JointState-to-command latency p50/p99, and the
ratio of the controller's p99 period deviation to the bare timer's. The bare timer's callback
also times, as the controller times its compute, nothing (two clock reads) and a fixed piece of
plain Python (200 multiply-adds, the tick_cost reference): this machine's floor for compute p99
under the same load in the same run. Targets: rate >= 99 % of nominal; deviation ratio <= 1.25;
compute p99 <= 100 µs. ``--priority N`` runs all three
executor threads under SCHED_FIFO at N (the nodes' ``thread_priority``), ``--middleware-priority
M`` their other threads (DDS) at M (``middleware_priority``). ``--pin`` gives the
controller and the bare timer the last CPU (``cpu_affinity``, every thread) and sim_plant and
this script the others, as a real-time PC would give the loop a core of its own.
``--cpu-dma-latency 0`` starts the controller with ``cpu_dma_latency`` 0: while it runs, idle
CPUs poll instead of halting, system-wide, so sim_plant and the bare timer have it too. The
controller runs with a 50 ms ``state_timeout``, as the demo does (see the README).
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time

from cfontsm_ros.tools.observer import PLANT_STATUS, Observer, enable_nodes
from cfontsm_ros.tools.processes import ros_env, split_cpus, start_node, stop_node

BARE = r'''
import json, sys, threading, time
import numpy as np
import rclpy
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions
from cfontsm_ros.nodes.common import (STEADY, make_executor, set_cpu_affinity, set_middleware_priority,
                                      set_thread_priority)
rate, kind, seconds, priority = float(sys.argv[1]), sys.argv[2], float(sys.argv[3]), int(sys.argv[4])
cpus, middleware = json.loads(sys.argv[5]), int(sys.argv[6])
rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
node = Node("bare_timer")
stamps, empty, fixed = [], [], []
pc = time.perf_counter
def tick():
    a = pc()
    stamps.append(a)
    b = pc()
    c = pc()
    x = 0.0
    for i in range(200):
        x += i * 0.5
    fixed.append(pc() - c)
    empty.append(b - a)
node.create_timer(1.0 / rate, tick, clock=STEADY)
ex = make_executor(kind)
set_cpu_affinity(node, cpus)
set_thread_priority(node, priority)
set_middleware_priority(node, middleware)
ex.add_node(node)
# Join the graph before the controller is enabled (a participant joining mid-run can stall
# SCHED_FIFO peers), say so, then measure from one second after the script's "go" on stdin.
settle = pc() + 1.0
while pc() < settle:
    ex.spin_once(timeout_sec=0.1)
print("ready", flush=True)
go = []
threading.Thread(target=lambda: (sys.stdin.readline(), go.append(pc())), daemon=True).start()
while not go or pc() < go[0] + seconds:
    ex.spin_once(timeout_sec=0.1)
first = int(np.searchsorted(np.array(stamps), go[0] + 1.0))  # skip the first second
p = np.diff(np.array(stamps[first:]))
nominal = 1.0 / rate
us = lambda v, q: float(np.percentile(np.array(v[first:]), q) * 1e6)
print(json.dumps({"rate_hz": float(1 / p.mean()), "period_p50_ms": float(np.percentile(p, 50) * 1e3),
                  "period_p99_ms": float(np.percentile(p, 99) * 1e3), "period_max_ms": float(p.max() * 1e3),
                  "period_dev_p99_us": float(np.percentile(np.abs(p - nominal), 99) * 1e6),
                  "empty_p50_us": us(empty, 50), "empty_p99_us": us(empty, 99),
                  "fixed_p50_us": us(fixed, 50), "fixed_p99_us": us(fixed, 99)}))
'''


def measure(kind: str, seconds: float, rate: float, priority: int, pin: bool = False,
            dma_latency: int = -1, middleware: int = 0) -> dict:
    loop, rest = split_cpus(pin)  # this script (the recorder) goes with the rest
    extra = [f"executor:={kind}", f"rate_hz:={rate}", f"thread_priority:={priority}",
             f"middleware_priority:={middleware}"]
    plant = start_node("sim_plant", extra=extra + [f"cpu_affinity:={rest}"])
    # 50 ms state timeout, as the demo: a loaded 2-core host stalls a process for over 20 ms now and then, and
    # a faulted controller's compute is no longer the law's
    ctrl = start_node("controller", extra=extra + [f"cpu_affinity:={loop}", "state_timeout:=0.05",
                                                   f"cpu_dma_latency:={dma_latency}"])
    rec = Observer(record=False)
    bare = subprocess.Popen([sys.executable, "-c", BARE, str(rate), kind, str(seconds + 3), str(priority),
                             json.dumps(loop), str(middleware)], env=ros_env(), stdin=subprocess.PIPE,
                            stdout=subprocess.PIPE, text=True)
    try:
        # Every participant joins before the enable: the checklist's order (see the README)
        if bare.stdout.readline().strip() != "ready":
            raise RuntimeError("the bare timer did not start")
        enable_nodes(rec, ["controller"], heard_by=PLANT_STATUS["sim"])
        bare.stdin.write("go\n")
        bare.stdin.flush()
        rec.spin_for(seconds + 3, until=None)
        rec.spin_for(3.0, until=lambda: "controller: loop" in rec.diagnostics)
        c = dict(rec.diagnostics.get("controller: loop", {}))
        s = dict(rec.diagnostics.get("sim_plant: plant", {}))
    except BaseException:
        bare.kill()  # it waits for "go"
        raise
    finally:
        stop_node(ctrl)
        stop_node(plant)
        rec.close()
    b = json.loads(bare.communicate(timeout=30)[0].strip().splitlines()[-1])
    said = [line for line in ctrl.stdout.read().splitlines() if "cpu_dma_latency" in line or "wake-up latency" in line]
    return {"controller": c, "sim_plant": s, "bare": b, "dma": said[0].split("]: ", 1)[-1] if said else ""}


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--seconds", type=float, default=15.0)
    p.add_argument("--rate", type=float, default=1000.0)
    p.add_argument("--executors", default="events,single")
    p.add_argument("--priority", type=int, default=0, help="SCHED_FIFO priority, 0 = normal scheduling")
    p.add_argument("--middleware-priority", type=int, default=0,
                   help="SCHED_FIFO priority of every node's DDS threads, 0 = normal scheduling")
    p.add_argument("--pin", action="store_true", help="controller and bare timer on the last CPU, the rest elsewhere")
    p.add_argument("--cpu-dma-latency", type=int, default=-1,
                   help="the controller's cpu_dma_latency (µs; 0: idle CPUs poll), -1 = the system's setting")
    args = p.parse_args()
    ros_env()
    keys = ("rate_hz", "period_p50_ms", "period_p99_ms", "period_max_ms", "period_dev_p99_us")
    for kind in args.executors.split(","):
        r = measure(kind, args.seconds, args.rate, args.priority, args.pin, args.cpu_dma_latency,
                    args.middleware_priority)
        c, s, b = r["controller"], r["sim_plant"], r["bare"]
        print(f"\nexecutor {kind}, thread priority {args.priority or 'normal'}, middleware priority "
              f"{args.middleware_priority or 'normal'}{', pinned' * args.pin}: {args.seconds:g} s at "
              f"{args.rate:g} Hz, controller in mode {c.get('mode')}" + (f" ({c.get('cause')})" if c.get('cause') else ""))
        if c.get("mode") != "running":
            print("  NOT RUNNING at the end: the compute and latency below are not the law's")
        if r["dma"]:
            print(f"  {r['dma']}")
        print(f"  {'':<12} " + " ".join(f"{k:>18}" for k in keys))
        for name, d in (("controller", c), ("sim_plant", s), ("bare timer", b)):
            print(f"  {name:<12} " + " ".join(f"{float(d.get(k, 'nan')):>18.4g}" for k in keys))
        dev = float(c.get("period_dev_p99_us", "nan")) / b["period_dev_p99_us"]
        print(f"  controller compute p50/p99 {float(c.get('compute_p50_us', 'nan')):.1f} / "
              f"{float(c.get('compute_p99_us', 'nan')):.1f} µs (target p99 <= 100), whole tick p99 "
              f"{float(c.get('tick_p99_us', 'nan')):.1f} µs, overruns {c.get('overruns')} of {c.get('ticks')}")
        print(f"  bare timer's floor p50/p99: nothing {b['empty_p50_us']:.1f} / {b['empty_p99_us']:.1f} µs, "
              f"200 multiply-adds {b['fixed_p50_us']:.1f} / {b['fixed_p99_us']:.1f} µs")
        print(f"  JointState-to-command latency p50/p99 {float(c.get('latency_p50_ms', 'nan')):.3f} / "
              f"{float(c.get('latency_p99_ms', 'nan')):.3f} ms")
        print(f"  rate {float(c.get('rate_hz', 'nan')) / args.rate * 100:.2f} % of nominal (target >= 99 %; "
              f"bare timer {b['rate_hz'] / args.rate * 100:.2f} %);"
              f" p99 period deviation {dev:.2f} x the bare timer's (target <= 1.25)")
        time.sleep(1.0)


if __name__ == "__main__":
    main()
