"""Soak: the nodes at 1 kHz for a long time, watched for drift, growth and faults.
The tracking error is the controller's own (``~/state`` row e = q_d - q measured), taken only
in the first and last window: recording every message of an hour would load the machine it
measures.

    python bench/soak.py --stack sim [--duration 3600] [--window 60] [--rate 1000] [--priority 0] [--pin]
                         [--cpu-dma-latency -1] [--json F]
    python bench/soak.py --stack can ...

``sim``: controller + sim_plant; ``can``: controller + emulated_arm (bridge and drive
emulator, CiA 402 by default, in one process on a virtual CAN bus). After enabling, it
prints: controller ticks counted against elapsed time x rate (drift), the periods the loop
missed (a late tick runs the law once, it does not catch up), resident memory of each
node process after the first window and at the end, compute time per tick and the
joint-state-to-command latency (the diagnostics' p50/p99, averaged) and tracking RMSE in the
first and the last window, and the faults seen (each is counted and the node enabled again,
so the run goes on), each with the CPU time the hypervisor stole in that second (``steal``
in /proc/stat: the VM was not running at all).
Targets: drift <= 0.5 %; memory growth a few MiB once warm; compute flat; no faults. A run
whose loop fell under 95 % of its rate or overran in over 1 % of its ticks (its last
diagnostics), or faulted, is reported NOT OK, with the figure.
``--pin``: the controller on the last CPU, the other node and this script on the rest
(``cpu_affinity``; needs no privilege, unlike the priorities). ``--cpu-dma-latency 0``: the
controller's ``cpu_dma_latency``, idle CPUs poll while it runs (system-wide).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time

import numpy as np

from cfontsm_ros.config import config_dir
from cfontsm_ros.tools.demo import loop_failures
from cfontsm_ros.tools.observer import PLANT_STATUS, Observer, enable_nodes
from cfontsm_ros.tools.processes import ros_env, split_cpus, stall_args, start_node, stop_node


def rss_mib(pid: int) -> float:
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024
    return float("nan")


def steal_ms() -> list[float]:
    """Time each CPU has been ready but not run by the hypervisor (``steal`` in /proc/stat), ms."""
    tick_ms = 1000.0 / os.sysconf("SC_CLK_TCK")
    with open("/proc/stat") as f:
        return [int(line.split()[8]) * tick_ms for line in f if line.startswith("cpu") and line[3].isdigit()]


def start(stack: str, protocol: str, timeout: float, priority: int, middleware: int, pin: bool,
          dma_latency: int = -1, rate: float = 1000.0) -> dict:
    cfg = config_dir()
    procs = {}
    prio = [f"thread_priority:={priority}", f"middleware_priority:={middleware}"]
    loop, rest = split_cpus(pin)
    plant = prio + [f"cpu_affinity:={rest}"]
    if stack == "sim":
        procs["sim_plant"] = start_node("sim_plant", [cfg / "sim_plant.yaml"], plant + [f"rate_hz:={rate}"])
    else:
        procs["emulated_arm"] = start_node("emulated_arm", [cfg / f"hardware_{protocol}.yaml"], plant + [
            "feedback:=link", *stall_args(timeout), f"bridge:rate_hz:={rate}"])
    procs["controller"] = start_node("controller", [cfg / "controller.yaml"],
                                     prio + [f"state_timeout:={timeout}", f"cpu_affinity:={loop}",
                                             f"cpu_dma_latency:={dma_latency}", f"rate_hz:={rate}"])
    return procs


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--stack", choices=["sim", "can"], default="sim")
    p.add_argument("--protocol", choices=["mit", "cia402"], default="cia402")
    p.add_argument("--duration", type=float, default=3600.0, help="s after enable")
    p.add_argument("--window", type=float, default=60.0, help="s: the first and last window compared")
    p.add_argument("--timeout", type=float, default=0.05, help="state/feedback/command timeouts, s")
    p.add_argument("--rate", type=float, default=1000.0, help="the controller's and the plant's (or bridge's) rate, Hz")
    p.add_argument("--priority", type=int, default=0, help="the nodes' thread_priority (SCHED_FIFO), 0 = normal")
    p.add_argument("--middleware-priority", type=int, default=0, help="the nodes' middleware_priority")
    p.add_argument("--pin", action="store_true", help="controller on the last CPU, the rest elsewhere")
    p.add_argument("--cpu-dma-latency", type=int, default=-1, help="the controller's cpu_dma_latency, µs; -1 = none")
    p.add_argument("--json", help="write the figures here")
    args = p.parse_args()
    if not 0 < 2 * args.window <= args.duration:
        p.error(f"--window {args.window:g} s: the first and the last window need at most half of --duration")
    ros_env()
    rate = args.rate
    procs = start(args.stack, args.protocol, args.timeout, args.priority, args.middleware_priority, args.pin,
                  args.cpu_dma_latency, rate)
    rec = Observer(record=False)
    out = {"stack": args.stack, "duration_s": args.duration, "thread_priority": args.priority,
           "middleware_priority": args.middleware_priority, "pinned": args.pin,
           "cpu_dma_latency": args.cpu_dma_latency}
    from rclpy.serialization import deserialize_message
    from std_msgs.msg import Float64MultiArray
    errors, sub = {}, None   # window index -> raw ~/state messages (rows e, s, N_hat x joints)

    def watch(w):
        """Subscribe to the controller's ~/state for window ``w`` only."""
        nonlocal sub
        sub = rec.node.create_subscription(Float64MultiArray, "controller/state",
                                           lambda raw: errors[w].append(raw), 1000, raw=True)
        errors[w] = []

    def unwatch():
        nonlocal sub
        if sub is not None:
            rec.node.destroy_subscription(sub)
            sub = None

    try:
        enable_nodes(rec, (["bridge"] if args.stack == "can" else []) + ["controller"], tries=60,
                     heard_by=PLANT_STATUS[args.stack])
        t0 = time.monotonic()
        diag, faults, rss, steal, last_loop = [], [], {}, [], {}
        watch("first")
        last_print = t0
        stolen = steal_ms()
        while (now := time.monotonic()) - t0 < args.duration:
            rec.spin_for(1.0)
            t = now - t0
            stolen, before = steal_ms(), stolen
            steal.append(max(a - b for a, b in zip(stolen, before)))  # the worst CPU's, this second
            for name in ("controller: loop", "bridge: bus", "sim_plant: plant"):
                d = rec.diagnostics.pop(name, None)
                if d is None:
                    continue
                if d.get("mode") == "fault":  # counted, then enabled again so the run goes on
                    # with the steal of this second and the one before: a stall of the VM
                    faults.append((round(t, 1), d.get("cause"), name, max(steal[-2:])))
                    node = name.split(":")[0]
                    if node in ("controller", "bridge"):
                        if node == "bridge":
                            from std_srvs.srv import Trigger
                            rec.call("bridge/reset_fault", Trigger, Trigger.Request(), 5.0)
                            rec.enable(True, node="bridge", timeout=5.0)
                        rec.enable(True, node="controller", timeout=5.0)
                if name == "controller: loop":
                    last_loop = d
                    diag.append((t, int(d["ticks"]), float(d["compute_p50_us"]), float(d["compute_p99_us"]),
                                 int(d["missed_periods"]), float(d["steady_time_s"]),
                                 float(d["latency_p50_ms"]), float(d["latency_p99_ms"])))
            if sub is not None and "first" in errors and "last" not in errors and t >= args.window:
                unwatch()
                rss["warm"] = {n: rss_mib(pr.pid) for n, pr in procs.items()}
            if sub is None and "last" not in errors and t >= args.duration - args.window:
                watch("last")
            if now - last_print > 60:
                print(f"  {t:.0f} / {args.duration:.0f} s, faults {len(faults)}", file=sys.stderr, flush=True)
                last_print = now
        unwatch()
        rss["end"] = {n: rss_mib(pr.pid) for n, pr in procs.items()}
    finally:
        codes = {n: stop_node(pr) for n, pr in reversed(list(procs.items()))}
        rec.close()

    def rmse(w):
        e = np.array([deserialize_message(raw, Float64MultiArray).data[:2] for raw in errors[w]])
        return (np.sqrt(np.mean(e**2, axis=0)) * 1e3).round(3).tolist() if len(e) else []

    d = np.array(diag)
    first, last = d[d[:, 0] <= args.window], d[d[:, 0] >= d[-1, 0] - args.window]
    elapsed = d[-1, 5] - d[0, 5]  # the controller's own clock, when it counted the ticks
    ticks = d[-1, 1] - d[0, 1]
    out.update(
        ticks=int(ticks), expected_ticks=int(elapsed * rate), drift=float(1 - ticks / (elapsed * rate)),
        missed_periods=int(d[-1, 4] - d[0, 4]),
        rss_mib=rss, rss_growth_mib={n: rss["end"][n] - rss.get("warm", rss["end"])[n] for n in procs},
        compute_first_us=[float(first[:, 2].mean()), float(first[:, 3].mean())],
        compute_last_us=[float(last[:, 2].mean()), float(last[:, 3].mean())],
        latency_first_ms=[float(first[:, 6].mean()), float(first[:, 7].mean())],
        latency_last_ms=[float(last[:, 6].mean()), float(last[:, 7].mean())],
        rmse_first_mrad=rmse("first"), rmse_last_mrad=rmse("last"),
        steal_total_ms=float(sum(steal)), steal_max_ms_per_s=float(max(steal)),
        seconds_with_steal_over_50ms=int(sum(x > 50 for x in steal)),
        faults=faults, exit_codes=codes)
    out["failures"] = loop_failures(last_loop) + [f"{len(faults)} faults"] * bool(faults) + \
        [f"{n} exited with {c}" for n, c in codes.items() if c]
    out["ok"] = not out["failures"]
    print(f"soak, {args.stack} stack, {elapsed:.0f} s of controller diagnostics")
    print(f"  ticks {out['ticks']} of {out['expected_ticks']} expected: drift {out['drift']:.3%} (target <= 0.5 %);"
          f" periods missed {out['missed_periods']}")
    for n in procs:
        print(f"  {n}: resident {rss.get('warm', {}).get(n, float('nan')):.1f} MiB after {args.window:g} s, "
              f"{rss['end'][n]:.1f} MiB at the end (growth {out['rss_growth_mib'][n]:+.1f} MiB)")
    print(f"  compute per tick p50 / p99: first window {out['compute_first_us'][0]:.0f} / "
          f"{out['compute_first_us'][1]:.0f} µs,"
          f" last {out['compute_last_us'][0]:.0f} / {out['compute_last_us'][1]:.0f} µs")
    print(f"  joint-state-to-command latency p50 / p99: first window {out['latency_first_ms'][0]:.2f} /"
          f" {out['latency_first_ms'][1]:.2f} ms, last {out['latency_last_ms'][0]:.2f} / {out['latency_last_ms'][1]:.2f} ms")
    print(f"  RMSE first window {out['rmse_first_mrad']} mrad, last {out['rmse_last_mrad']} mrad")
    print(f"  CPU time stolen by the hypervisor: {out['steal_total_ms']:.0f} ms in all, at most"
          f" {out['steal_max_ms_per_s']:.0f} ms in one second, over 50 ms in {out['seconds_with_steal_over_50ms']} s")
    print(f"  faults (t s, cause, node, steal ms in that second or the one before): {faults or 'none'};"
          f" exit codes {codes}")
    print("  ok" if out["ok"] else "  NOT OK: " + "; ".join(out["failures"]))
    if args.json:
        with open(args.json, "w") as f:
            json.dump(out, f, indent=2)


if __name__ == "__main__":
    main()
