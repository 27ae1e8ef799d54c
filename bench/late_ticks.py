"""Late ticks, offline: does running the law again for the periods a late tick missed help?

    python bench/late_ticks.py [--controller cfontsm] [--scenario nominal] [--seconds 10] [--seeds 3]

A control loop on a busy computer sometimes ticks one or two periods late, while the arm runs
on with the last torque held. This runs the scenario with a share of the ticks late (each late
tick 1 or 2 periods, drawn from a seed) in two ways: the law once per tick (what the controller
node does), and the law run again for each period missed with the same sample, as a catch-up
would. It prints the RMSE per joint over the second half (mrad) of each, per late share, and
their ratio.
"""

from __future__ import annotations

import argparse

import numpy as np

from cfontsm_ros.offline.scenario import Scenario
from cfontsm_ros.offline.sim import rmse


def run(sc: Scenario, kind: str, late_share: float, catch_up: bool, seconds: float, seed: int) -> np.ndarray:
    ctrl, plant, ref = sc.controller(kind), sc.make_plant(), sc.make_reference()
    enc, act = sc.make_encoder(), sc.make_actuator()
    rng = np.random.default_rng(seed)
    dt, steps = sc.dt, int(seconds / sc.dt)
    ctrl.reset()
    errors, k = [], 0
    while k < steps:
        periods = 1 + (int(rng.integers(1, 3)) if rng.random() < late_share else 0)  # this tick's span
        t = k * dt
        q = enc.measure(plant.q, dt).tolist()
        q_d, dq_d, ddq_d = ref.at(t)
        for _ in range(periods - 1 if catch_up else 0):
            ctrl.update_list(t, q, q_d, dq_d, ddq_d)
        tau = np.array(ctrl.update_list(t, q, q_d, dq_d, ddq_d))
        for _ in range(periods):
            plant.step(act.apply(tau, dt), dt)
            k += 1
            if k * dt > seconds / 2:
                errors.append(np.array(ref.at(k * dt)[0]) - plant.q)
    return rmse(np.array(errors)) * 1e3


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--controller", default="cfontsm")
    p.add_argument("--scenario", default="nominal")
    p.add_argument("--seconds", type=float, default=10.0)
    p.add_argument("--seeds", type=int, default=3)
    args = p.parse_args()
    sc = Scenario.load(args.scenario)
    print(f"{args.controller} on {args.scenario}, {args.seconds:g} s, RMSE over the second half (mrad), "
          f"mean of {args.seeds} seeds")
    print(f"  {'late share':>10} {'law once':>16} {'catch-up':>16} {'catch-up / once':>16}")
    for share in (0.0, 0.05, 0.1, 0.2):
        once = np.mean([run(sc, args.controller, share, False, args.seconds, s) for s in range(args.seeds)], axis=0)
        again = np.mean([run(sc, args.controller, share, True, args.seconds, s) for s in range(args.seeds)], axis=0)
        print(f"  {share:>10.0%} {once[0]:>7.3f} / {once[1]:<6.3f} {again[0]:>7.3f} / {again[1]:<6.3f} "
              f"{again[0] / once[0]:>7.2f} / {again[1] / once[1]:.2f}")


if __name__ == "__main__":
    main()
