"""Benchmark: how much loop delay the shipped gains tolerate, offline.

    python bench/delay_margin.py [--delays 1 2 3 4 5 8 10 20] [--controllers cfontsm tdc_pd pid]

The ``slow_loop`` scenario (reference arm, sinusoidal disturbance, the reference the nodes
track) with its actuator delay set to each number of 1 ms periods from sample to applied
torque; per controller, the tracking RMSE and largest error per joint (rad, last 10 s) and the
RMSE's ratio to the same controller's at one period (the nodes' sim stack runs at about 1-2
periods; the emulated CAN stack at 2-3). Deterministic: the same figures on any machine.
What it tells a user: past a few periods the loop degrades steeply, so a state that is tens
of ms late is a tracking fault long before ``state_timeout`` calls it stale; a stalled
process is met by the timeouts and the bridge's velocity guard, not by the gains.
"""

from __future__ import annotations

import argparse
import copy

from cfontsm_ros.offline.compare import run_one
from cfontsm_ros.offline.scenario import Scenario


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--delays", type=int, nargs="+", default=[1, 2, 3, 4, 5, 8, 10, 20], help="periods")
    p.add_argument("--controllers", nargs="+", default=["cfontsm", "tdc_pd", "pid"])
    args = p.parse_args()
    base = Scenario.load("slow_loop")
    ms = 1e3 * base.dt
    print(f"{'controller':18s} {'delay':>8s} {'RMSE mrad':>16s} {'max |e| mrad':>16s} {'RMSE / 1 period':>16s}")
    for kind in args.controllers:
        ref = None
        for d in args.delays:
            sc = copy.deepcopy(base)
            sc.plant["actuator"] = {"mode": "delay", "delay_steps": d}
            m = run_one(sc, kind)[1]
            rmse = [1e3 * x for x in m["rmse"]]
            ref = ref or (rmse if d == 1 else None)
            ratio = "/".join(f"{a / b:.1f}" for a, b in zip(rmse, ref)) if ref else "-"
            print(f"{kind:18s} {d * ms:6.0f}ms {rmse[0]:7.2f} /{rmse[1]:7.2f} "
                  f"{1e3 * m['max_abs_error'][0]:7.1f} /{1e3 * m['max_abs_error'][1]:7.1f} {ratio:>16s}"
                  + (f"  diverged: {m['reason']}" if m["diverged"] else ""), flush=True)


if __name__ == "__main__":
    main()
