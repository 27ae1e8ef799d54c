"""Benchmark: offline simulation speed. Real-time factor of a 20 s scenario per controller,
and the cable-driven plant's cost per 1 ms step.

    python bench/sim_speed.py [--scenario nominal] [--repeat 3]

Targets: a 20 s scenario at 1 kHz in at most 1 s (real-time factor >= 20) for each controller;
the plant step at most 100 µs (``sim_plant`` must hold 1 kHz in real time). Best of
``--repeat`` runs, since the machine is shared.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from cfontsm_ros.control import CONTROLLERS
from cfontsm_ros.offline.compare import run_one
from cfontsm_ros.offline.scenario import Scenario


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--scenario", default="nominal")
    p.add_argument("--repeat", type=int, default=3)
    args = p.parse_args()
    sc = Scenario.load(args.scenario)
    print(f"scenario {sc.name}: {sc.duration:g} s at dt = {sc.dt} s")
    print(f"{'controller':<18} {'wall s':>7} {'real-time x':>12}")
    worst = np.inf
    for kind in CONTROLLERS:
        walls = []
        for _ in range(args.repeat):
            t0 = time.perf_counter()
            run_one(sc, kind)
            walls.append(time.perf_counter() - t0)
        wall = min(walls)
        worst = min(worst, sc.duration / wall)
        print(f"{kind:<18} {wall:>7.3f} {sc.duration / wall:>12.1f}")
    plant = sc.make_plant()
    tau = plant.holding_torque(sc.q0)
    ns = np.empty(20000)
    for k in range(ns.size):
        t0 = time.perf_counter_ns()
        plant.step(tau, sc.dt)
        ns[k] = time.perf_counter_ns() - t0
    us = ns / 1e3
    print(f"plant step ({plant.substeps} RK4 substeps): p50 {np.percentile(us, 50):.1f} µs,"
          f" p99 {np.percentile(us, 99):.1f} µs, max {us.max():.1f} µs (target <= 100 µs)")
    print(f"slowest controller: {worst:.1f}x real time (target >= 20x)")


if __name__ == "__main__":
    main()
