"""Late samples, offline: the loop on a busy computer, where joint states come late and in bursts.

    python bench/sample_age.py [--controller cfontsm] [--scenario nominal] [--rate 500]
                               [--gains F] [--seconds 10] [--seeds 3] [--shares 0,0.1,0.3] [--max-age 4]
                               [--tde-torque effort|command]

The arm measures every period (position with the scenario's encoder, velocity exact, as a drive
reports both; with ``sensors.feedback: motor`` the motor angle, made the link's by the link
estimator as the bridge does, and the torque applied as the effort) and stamps the sample with
the time it measured it. On a busy computer a share of the samples arrives late, 1 to
``--max-age`` periods (drawn from a seed); at each tick the controller takes the newest sample
that has arrived (the previous one again if none has, as the node does), and the actuator
applies its torque with the scenario's delay. Three ways to use a late sample:

- ``as is``: the law on the sample and the reference at the tick (what the controller node does);
- ``predicted``: the sample's position carried to the tick with its velocity,
  ``q + dq (t_tick - t_sample)``, the law then on the tick's time;
- ``at the sample``: the law on the sample and the reference at the sample's time.

Prints the RMSE of the true tracking error per joint over the second half (mrad), the mean over
seeds, per late share, and each way's ratio to ``as is``.
"""

from __future__ import annotations

import argparse
from dataclasses import replace

import numpy as np

from cfontsm_ros.offline.scenario import Scenario
from cfontsm_ros.offline.sim import rmse

WAYS = ("as is", "predicted", "at the sample")


def run(sc: Scenario, kind: str, gains: list, way: str, share: float, max_age: int, seconds: float,
        seed: int) -> np.ndarray:
    ctrl, plant, ref = sc.controller(kind, gains), sc.make_plant(), sc.make_reference()
    enc, act = sc.make_encoder(), sc.make_actuator()
    rng = np.random.default_rng(seed)
    dt, steps = sc.dt, int(round(seconds / sc.dt))
    ctrl.reset()
    feedback, effort = sc.make_feedback(plant), sc.tde_effort
    arrivals = {}  # tick -> samples (k, q, dq, torque applied) arriving then
    sample, errors, u = None, [], np.zeros(ctrl.n)
    for k in range(steps):
        if feedback is None:
            q_m, dq_m = enc.measure(plant.q, dt).tolist(), plant.dq.tolist()
        else:  # the motor angle, made the link's by the bridge's estimator as it arrives from the drive
            q_m, dq_m = feedback.estimator.update(
                k * dt, feedback.encoder.measure(plant.th, dt).tolist(), u.tolist(), plant.dth.tolist())
        age = int(rng.integers(1, max_age + 1)) if rng.random() < share else 0
        arrivals.setdefault(k + age, []).append((k, q_m, dq_m, u.tolist()))
        for s in arrivals.pop(k, []):
            if sample is None or s[0] > sample[0]:  # an older one arriving after a newer is dropped
                sample = s
        if sample is not None:
            j, q, dq, applied = sample
            t_tick, t_sample = k * dt, j * dt
            if way == "predicted":
                q = [a + b * (t_tick - t_sample) for a, b in zip(q, dq)]
                t_sample = t_tick
            q_d, dq_d, ddq_d = ref.at(t_sample if way == "at the sample" else t_tick)
            tau = ctrl.update_list(t_sample, q, q_d, dq_d, ddq_d, dq=dq, tau_applied=applied if effort else None)
        else:
            tau = [0.0] * ctrl.n
        u = act.apply(np.array(tau), dt)
        plant.step(u, dt)
        if (k + 1) * dt > seconds / 2:
            errors.append(np.array(ref.at((k + 1) * dt)[0]) - plant.q)
    return rmse(np.array(errors)) * 1e3


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--controller", default="cfontsm")
    p.add_argument("--scenario", default="nominal")
    p.add_argument("--rate", type=float, default=500.0)
    p.add_argument("--gains", action="append", default=[], help="gain files over the rate band's")
    p.add_argument("--seconds", type=float, default=10.0)
    p.add_argument("--seeds", type=int, default=3)
    p.add_argument("--shares", default="0,0.1,0.3")
    p.add_argument("--max-age", type=int, default=4, help="periods")
    p.add_argument("--tde-torque", choices=("effort", "command"), help="over the scenario's (the node's default: command)")
    args = p.parse_args()
    sc = Scenario.load(args.scenario).at_rate(args.rate)
    if args.tde_torque:
        sc = replace(sc, sensors={**sc.sensors, "tde_torque": args.tde_torque})
    tde = "effort" if sc.tde_effort else "command"
    print(f"{args.controller} on {args.scenario} at {args.rate:g} Hz, TDE on the {tde}, {args.seconds:g} s, a late "
          f"sample 1-{args.max_age} periods late; RMSE joint 1 / 2 over the second half (mrad), mean of {args.seeds} seeds")
    print(f"  {'late share':>10}" + "".join(f"{w:>18}" for w in WAYS) + "   ratios to 'as is'")
    for share in (float(x) for x in args.shares.split(",")):
        r = {w: np.mean([run(sc, args.controller, args.gains, w, share, args.max_age, args.seconds, s)
                         for s in range(args.seeds)], axis=0) for w in WAYS}
        ratios = "  ".join(f"{r[w][0] / r[WAYS[0]][0]:.2f} / {r[w][1] / r[WAYS[0]][1]:.2f}" for w in WAYS[1:])
        print(f"  {share:>10.0%}" + "".join(f"{r[w][0]:>8.2f} / {r[w][1]:<7.2f}" for w in WAYS) + f"   {ratios}")


if __name__ == "__main__":
    main()
