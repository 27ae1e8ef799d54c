"""Benchmark: CAN bus load of each protocol and the bridge's compute time per cycle.

    python bench/bridge_cost.py [--cycles 5000] [--rate 1000]

Part 1, from the frame layouts: frames per cycle, bits per cycle with worst-case bit
stuffing (and with none), bus load at 1 Mbit/s at the given rate, the highest cycle rate the
bus carries. Part 2, measured: the bridge cycling against emulated drives on a python-can
virtual bus (the emulator in its own thread); bits counted on the frames that really went
each way, as a ratio to part 1; the bridge cycle's wall time and its own CPU time (thread
time: what is left when the emulator's share of the GIL is taken out), p50/p99/max.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from cfontsm_ros.can.bus_load import CycleLoad
from cfontsm_ros.emulation.loopback import VirtualArm

BITRATE = 1_000_000
N = 2  # drives


def layouts(n: int) -> dict:
    """Data lengths of the frames of one cycle."""
    return {
        "mit": (8,) * n + (6,) * n,                          # command to, reply from each motor
        "cia402": (4,) * n + (0,) + (6,) * n + (6,) * n,     # RPDO1 each, SYNC, TPDO1 + TPDO2 each
        "cia402+link": (4,) * n + (0,) + (6,) * n + (6,) * n + (4,) * n,  # and TPDO3 each (feedback: both)
    }


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--cycles", type=int, default=5000)
    p.add_argument("--rate", type=float, default=1000.0)
    args = p.parse_args()
    print(f"bus load at {BITRATE / 1e6:g} Mbit/s, {N} drives, {args.rate:g} Hz (worst-case stuffing)")
    print(f"{'protocol':<11} {'frames':>6} {'bits':>5} {'bits/no stuff':>13} {'load':>6} {'max rate Hz':>11}")
    loads = {}
    for proto, frames in layouts(N).items():
        c = loads[proto] = CycleLoad(frames, BITRATE)
        print(f"{proto:<11} {len(frames):>6} {c.bits:>5} {c.bits_best_case:>13} {c.load(args.rate):>6.1%}"
              f" {c.max_rate_hz:>11.0f}")
    print("(heartbeats add 2 x 55 bits per 100 ms to cia402: 0.1 %)")

    print(f"\nbridge cycle against emulated drives, {args.cycles} cycles at {args.rate:g} Hz")
    print(f"{'protocol':<11} {'bits/cycle':>10} {'ratio':>6} {'wall p50':>9} {'p99':>7} {'max':>7} "
          f"{'cpu p50':>8} {'p99':>7} {'max':>7}  (µs)")
    period = 1.0 / args.rate
    for proto in layouts(N):
        arm = VirtualArm(proto.split("+")[0], rate_hz=args.rate, feedback="both" if proto.endswith("+link") else "link")
        b = arm.bridge
        try:
            t_next = time.monotonic()
            for _ in range(50):
                b.cycle(time.monotonic(), None)
                time.sleep(period)
            b.enable(True, time.monotonic())
            wall, cpu = [], []
            bits0, tau = arm.drives.bits, np.array([0.2, 0.1])
            t_next = time.monotonic()
            for _ in range(args.cycles):
                t_next += period
                w0, c0 = time.perf_counter_ns(), time.thread_time_ns()
                b.cycle(time.monotonic(), tau)
                wall.append(time.perf_counter_ns() - w0)
                cpu.append(time.thread_time_ns() - c0)
                time.sleep(max(0.0, t_next - time.monotonic()))
            bits = (arm.drives.bits - bits0) / args.cycles
            assert b.mode.value == "running", b.cause
        finally:
            arm.close()
        w, c = np.array(wall[100:]) / 1e3, np.array(cpu[100:]) / 1e3
        pct = lambda v: (np.percentile(v, 50), np.percentile(v, 99), v.max())  # noqa: E731
        print(f"{proto:<11} {bits:>10.1f} {bits / loads[proto].bits:>6.3f} "
              + "{:>9.1f} {:>7.1f} {:>7.1f} ".format(*pct(w)) + "{:>8.1f} {:>7.1f} {:>7.1f}".format(*pct(c)))
    print("ratio: measured bits per cycle over the layout's worst case (frames lost or late lower it)")


if __name__ == "__main__":
    main()
