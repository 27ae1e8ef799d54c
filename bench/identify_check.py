"""Benchmark: identification recovers an arm it was not told about, and gains tuned on the
identified model do on that arm about as well as gains tuned on the arm itself.

    python bench/identify_check.py --stack sim [--feedback both] [--duration 60] [--budget 60] [--seed 1] [--out DIR]
                                   [--priority 50] [--rate auto|HZ] [--bag BAG]

The arm: ours with link 1's mass and inertia +30 %, link 2's mass and inertia -30 %, the
motors' inertia and damping +20 % / -20 %, Coulomb friction +30 % / -30 %, viscous friction
-30 % / +30 % (joint 1 / joint 2), and both cables half as stiff. ``--stack``: where the
experiment (``cfontsm identify --excite``) runs: ``offline`` (the offline simulator, no ROS),
``sim`` (sim_plant with the arm as its ``plant_file``: link and motor encoders), ``mit`` or
``cia402`` (emulated_arm with it: the drives report link angles only, so ``J1``, ``Dm``, ``Ks``,
``Ds`` are assumed, our arm's, and the identifiable combinations ``p1 + J1`` and ``Fv + Dm`` are
what is checked; with ``--feedback both``, cia402 drives that read a link encoder beside the
motor's, so the whole drive and cable part is identified, as on ``sim``). Then ``cfontsm
identify BAG``, and a table of every parameter against the truth with the issue's bounds: base
parameters within 10 %, friction within 20 %.

Gains: ``cfontsm`` tuned (``offline.tune.tune``, the same budget and seed) on the ``nominal``
scenario with the identified model as its ``plant.model``, and on it with the true one; both
run on the true arm; the ratio of their mean RMSE must be at most 1.2 (the tuning at nice 15).
Where the cable was assumed (link angles only), also gains tuned for the worst of the identified
model with its cables 0.5, 1 and 1.5 times as stiff as assumed. Prints the figures and exits 1
if a bound is missed.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import yaml

from cfontsm_ros.config import config_dir
from cfontsm_ros.offline.arm_model import ArmModel
from cfontsm_ros.offline.compare import run_one
from cfontsm_ros.offline.excitation import Bounds, design, scenario
from cfontsm_ros.offline.identify import Record, identify, report
from cfontsm_ros.offline.scenario import Scenario
from cfontsm_ros.offline.sim import simulate
from cfontsm_ros.offline.tune import tune
from cfontsm_ros.plant import CableParameters, TwoLinkArm

BOUNDS = Bounds(lower=(-2.4, -1.2), upper=(-0.7, 1.2), velocity=(2.5, 3.0), acceleration=(15.0, 20.0))


def truth() -> ArmModel:
    arm = TwoLinkArm(m1=1.3, m2=0.42, I1=1.3 * 0.0075, I2=0.7 * 0.003125)
    cable = replace(CableParameters(), J=(0.024, 0.012), Dm=(0.24, 0.12), Ks=(400.0, 250.0), Fc=(0.39, 0.14),
                    Fv=(0.07, 0.104))
    return ArmModel(arm.base_arm(), cable)


def offline_experiment(true: ArmModel, duration: float, seed: int) -> Record:
    """The experiment in the offline simulator: the excitation followed by the soft TDC of
    config/identification.yaml, 0.009 degree encoders on links and motors."""
    gains = yaml.safe_load((config_dir() / "identification.yaml").read_text())["controller"]["ros__parameters"]["tdc_pd"]
    sc = scenario(design(BOUNDS, seed=seed), duration)
    sc["plant"]["model"] = true.to_mapping(12)
    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "experiment.yaml"
        path.write_text(yaml.safe_dump(sc))
        sc = Scenario.load(path)
    run = simulate(sc.controller("tdc_pd", gains=gains), sc.make_plant(), sc.make_reference(), sc.duration, sc.dt,
                   encoder=sc.make_encoder(), actuator=sc.make_actuator(), log_motor=True)
    res = np.deg2rad(0.009)
    return Record(run.t, np.round(run.q / res) * res, run.tau_m, np.round(run.th / res) * res)


def ros_experiment(stack: str, true: ArmModel, duration: float, seed: int, out: Path, priority: int,
                   feedback: str = "link", rate: str = "auto") -> Path:
    """``cfontsm identify --excite STACK`` with the arm as the plant's ``plant_file``; the bag."""
    from cfontsm_ros.tools.cli import main as cli

    truth_file = out / "truth.yaml"
    truth_file.write_text(yaml.safe_dump({"name": "truth", "plant": {"model": true.to_mapping(12)}}))
    bag = out / f"experiment_{stack}"
    code = cli(["identify", "--excite", stack, "--record", str(bag), "--duration", str(duration), "--seed", str(seed),
                "--state-timeout", "0.1", "--priority", str(priority), "--plant-param", f"plant_file:={truth_file}",
                "--feedback", feedback, "--rate", rate])
    if code != 0 and not (bag / "metadata.yaml").is_file():
        sys.exit(f"the experiment on {stack} failed (exit {code}) and recorded nothing")
    if code != 0:
        print(f"the experiment on {stack} ended early (exit {code}): fitting what it recorded", flush=True)
    return bag


def compare_parameters(found: ArmModel, true: ArmModel, lumped: bool) -> list:
    """Rows (name, true, found, relative error, bound)."""
    f, t = found.to_mapping(12), true.to_mapping(12)
    rows = []
    for k in ("p1", "p2", "p3", "p4", "p5"):
        tv, fv = t[k], f[k]
        if lumped and k == "p1":  # the motor's inertia moves with link 1: p1 + J1 is what is fitted
            k, tv, fv = "p1+J1", tv + t["J"][0], fv + f["J"][0]
        rows.append((k, tv, fv, 0.10))
    for j in range(2):
        rows.append((f"Fc{j + 1}", t["Fc"][j], f["Fc"][j], 0.20))
        if lumped:
            rows.append((f"Fv{j + 1}+Dm{j + 1}", t["Fv"][j] + t["Dm"][j], f["Fv"][j] + f["Dm"][j], 0.20))
        else:
            rows.append((f"Fv{j + 1}", t["Fv"][j], f["Fv"][j], 0.20))
    drive = ("J2",) if lumped else ("J1", "J2", "Dm1", "Dm2", "Ks1", "Ks2", "Ds1", "Ds2")
    for name in drive:
        k, j = name[:-1], int(name[-1]) - 1
        rows.append((name, t[k][j], f[k][j], 0.10 if k in ("J", "Ks") else None))
    return [(n, tv, fv, (fv - tv) / tv, b) for n, tv, fv, b in rows]


def tuned_rmse(model: ArmModel, true: ArmModel, budget: int, seed: int, stiffness=(1.0,)) -> float:
    """cfontsm tuned on nominal with ``model`` as its arm (for the worst of its cables times each
    of ``stiffness``), run on nominal with the true arm: the mean RMSE (rad) there."""
    def on(m: ArmModel, scale: float = 1.0) -> Scenario:
        sc = Scenario.load("nominal")
        sc.name = f"nominal_ks{scale:g}"
        sc.plant = {**{k: v for k, v in sc.plant.items() if k in ("torque_limit", "actuator")}, "model": m.to_mapping(12),
                    "stiffness_scale": scale}
        sc.check()
        return sc
    gains = tune("cfontsm", [on(model, k) for k in stiffness], budget, seed)["gains"]
    return float(np.mean(run_one(on(true), "cfontsm", gains=gains)[1]["rmse"]))


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--stack", choices=["offline", "sim", "mit", "cia402"], default="offline")
    p.add_argument("--feedback", choices=["link", "both"], default="link",
                   help="mit, cia402: what the emulated drives' encoders see (both: cia402, a link encoder beside"
                        " the motor's)")
    p.add_argument("--duration", type=float, default=60.0, help="s of excitation (default 60)")
    p.add_argument("--budget", type=int, default=60, help="tuning evaluations per gain set (default 60)")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--out", help="directory for the bag, the identified scenario and the plot (default: a temporary one)")
    p.add_argument("--priority", type=int, default=0, help="the experiment's loops under SCHED_FIFO (cfontsm identify"
                                                           " --priority; for a computer other jobs share)")
    p.add_argument("--rate", default="auto", help="the experiment's rate, Hz (cfontsm identify --rate; default auto)")
    p.add_argument("--bag", help="fit this experiment, recorded before on --stack with this bench's arm (its"
                                 " truth.yaml), instead of running one")
    args = p.parse_args()
    out = Path(args.out or tempfile.mkdtemp(prefix="identify_check_"))
    out.mkdir(parents=True, exist_ok=True)
    true = truth()
    t0 = time.perf_counter()
    if args.stack == "offline":
        r = identify(offline_experiment(true, args.duration, args.seed))
    else:
        from cfontsm_ros.tools.identify import fit
        bag = args.bag or ros_experiment(args.stack, true, args.duration, args.seed, out, args.priority, args.feedback,
                                         args.rate)
        r = fit(bag, out / "identified.yaml")
    print(report(r))
    print(f"\nexperiment and fit: {time.perf_counter() - t0:.0f} s; the arm against the truth ({args.stack}):")
    print(f"{'parameter':<10} {'true':>10} {'identified':>11} {'error':>8} {'bound':>6}")
    ok = True
    for name, tv, fv, err, bound in compare_parameters(r.model, true, r.drive is None):
        miss = bound is not None and abs(err) > bound
        ok &= not miss
        print(f"{name:<10} {tv:>10.5g} {fv:>11.5g} {100 * err:>7.2f}% {'' if bound is None else f'{100 * bound:.0f}%':>6}"
              f"{'  MISSED' if miss else ''}")
    os.nice(15)  # the tuning is minutes of offline computation on a shared computer
    t1 = time.perf_counter()
    on_true = tuned_rmse(true, true, args.budget, args.seed)
    runs = [("the identified model", (1.0,))]
    if r.drive is None:  # the cable was assumed: also gains for the worst of it half and 1.5x as stiff
        runs.append(("the identified model, cables 0.5, 1 and 1.5x the assumed", (0.5, 1.0, 1.5)))
    print(f"\ncfontsm tuned ({args.budget} evaluations, seed {args.seed}) on the true arm: mean RMSE there "
          f"{1e3 * on_true:.4f} mrad")
    for what, stiffness in runs:
        ratio = tuned_rmse(r.model, true, args.budget, args.seed, stiffness) / on_true
        if len(stiffness) == 1:  # the check; the other row says what tuning for the unknown cable does
            ok &= ratio <= 1.2
        print(f"tuned on {what}: ratio of mean RMSE on the true arm {ratio:.3f} (bound 1.2)"
              f"{'' if ratio <= 1.2 else '  MISSED'} ({time.perf_counter() - t1:.0f} s so far)", flush=True)
    print("ok" if ok else "FAILED")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
