"""Benchmark: compute time of one controller update (µs, p50/p99/max) for each controller.

    python bench/controller_cost.py [--ticks 20000]

Each controller tracks the shipped reference on the rigid arm model; only ``update()`` is
timed. The nodes' target is compute p99 <= 100 µs per tick at 1 kHz.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from cfontsm_ros.config import controller_gains
from cfontsm_ros.control import CONTROLLERS, make_controller
from cfontsm_ros.control.trajectory import Sinusoid
from cfontsm_ros.plant import RigidArmPlant


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--ticks", type=int, default=20000)
    args = p.parse_args()
    dt = 1e-3
    ref = Sinusoid([0.5, 0.4], [0.25, 0.4])
    print(f"{'controller':<18} {'p50 µs':>8} {'p99 µs':>8} {'max µs':>8}")
    for kind in CONTROLLERS:
        ctrl = make_controller(kind, controller_gains(kind), 2, dt)
        plant = RigidArmPlant()
        ns = np.empty(args.ticks)
        clock = time.perf_counter_ns
        for k in range(args.ticks):
            q_d, dq_d, ddq_d = ref.sample(k * dt)
            t0 = clock()
            tau = ctrl.update(k * dt, plant.q, q_d, dq_d, ddq_d)
            ns[k] = clock() - t0
            plant.step(tau, dt)
        us = ns[1000:] / 1e3
        print(f"{kind:<18} {np.percentile(us, 50):>8.1f} {np.percentile(us, 99):>8.1f} {us.max():>8.1f}")


if __name__ == "__main__":
    main()
