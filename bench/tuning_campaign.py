"""The tuning campaign behind the shipped gains: every controller tuned on a family with each
optimiser and several seeds at one budget; raw results as JSON, then a report.

    python bench/tuning_campaign.py run [--family train] [--budget 150] [--seeds 1,2,3,4]
        [--optimizers sobol-nm,cma] [--controllers a,b] [--jobs 2] [--out results/campaign]
        [--rate 500] [--start DIR]
    python bench/tuning_campaign.py report [--out results/campaign] [--json report.json]

``run`` writes one ``<optimizer>_<controller>_s<seed>.json`` per search (skipping those that
exist, so an interrupted campaign resumes): the best gains, the score of every evaluation in
order, the best gain set's per-plant metrics, wall and CPU seconds. ``--rate`` runs every plant
at that control rate (its band's shipped gains, as ``cfontsm tune --rate``); ``--start DIR``
starts each controller's searches from ``DIR/<controller>.yaml`` (as ``--gains``). ``--jobs`` searches run at
once, one process each (every search evaluates in its own process: a single gain set on 16
plants costs numpy calls, not arithmetic, so two searches use two cores better than one search
split in two). Run it under ``nice``: it is hours of CPU.

``report`` prints, per optimiser and controller, the best score of each seed and their median
and spread; which optimiser has the lower median per controller; and the ranking of the
controllers by median best score with the first three seeds and with all four.

    python bench/tuning_campaign.py ship --optimizer sobol-nm [--seed 1 | --seeds 1,2,3] [--out results/campaign]
        [--to config/gains] [--start-name TEXT]

``ship`` writes each controller's search of that optimiser and seed (without ``--seed``: its best
seed, of ``--seeds`` if given) as the parameter file ``cfontsm tune`` writes for it (the same
command gives the same file from the same start: the gains shipped when it ran, or those the
campaign's ``--start`` held, which ``--start-name`` names in the header).
"""

from __future__ import annotations

import argparse
import json
import multiprocessing
import sys
import time
from pathlib import Path

import numpy as np

from cfontsm_ros.control import CONTROLLERS
from cfontsm_ros.offline.family import Family
from cfontsm_ros.offline.tune import tune


def _job(args):
    family, kind, optimizer, seed, budget, path, rate, start = args
    fam = Family.load(family)
    if rate:
        fam.base = fam.base.at_rate(rate)  # as cfontsm tune --rate
    starts = [str(Path(start) / f"{kind}.yaml")] if start else []
    t0, c0 = time.perf_counter(), time.process_time()
    r = tune(kind, fam.scenarios(), budget, seed, starts, optimizer=optimizer, family=True, workers=1,
             label=f"{optimizer} s{seed} ")
    r.pop("metrics")
    r.update(family=fam.name, budget=budget, rate_hz=rate, start=starts, wall_s=time.perf_counter() - t0,
             cpu_s=time.process_time() - c0)
    Path(path).write_text(json.dumps(r))
    print(f"{path}: score {r['score']:.5g} in {r['wall_s']:.0f} s", flush=True)


def run(args):
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    seeds = [int(s) for s in args.seeds.split(",")]
    kinds = args.controllers.split(",") if args.controllers else list(CONTROLLERS)
    jobs = []
    for group in (seeds[:3], seeds[3:]):  # the first three seeds of everything before any fourth
        for optimizer in args.optimizers.split(","):
            for seed in group:
                for kind in kinds:
                    path = out / f"{optimizer}_{kind}_s{seed}.json"
                    if not path.exists():
                        jobs.append((args.family, kind, optimizer, seed, args.budget, str(path), args.rate, args.start))
    print(f"{len(jobs)} searches to run, {args.jobs} at a time", flush=True)
    with multiprocessing.get_context("fork").Pool(args.jobs, maxtasksperchild=1) as pool:
        for _ in pool.imap_unordered(_job, jobs):
            pass


def _ranking(best: dict, kinds, seeds) -> list[str]:
    med = {k: np.median([best[k][s] for s in seeds if s in best[k]]) for k in kinds}
    return sorted(kinds, key=med.get)


def report(args):
    runs = [json.loads(p.read_text()) for p in sorted(Path(args.out).glob("*.json")) if p.name != "report.json"]
    if not runs:
        sys.exit(f"no results in {args.out}")
    table = {}
    for r in runs:
        table.setdefault(r["optimizer"], {}).setdefault(r["kind"], {})[r["seed"]] = r
    rep = {"budget": sorted({r["budget"] for r in runs}), "family": sorted({r["family"] for r in runs}),
           "optimizers": {}}
    print(f"family {rep['family']}, budget {rep['budget']} evaluations; objective: mean + worst-20 % mean of the"
          " per-plant scores (rad)")
    for opt, by_kind in table.items():
        rep["optimizers"][opt] = {}
        print(f"\n{opt}:")
        print(f"{'controller':<18} {'seeds':>5} {'median':>9} {'min':>9} {'max':>9}  per seed")
        for kind, by_seed in by_kind.items():
            scores = {s: r["score"] for s, r in sorted(by_seed.items())}
            v = np.array(list(scores.values()))
            rep["optimizers"][opt][kind] = {"scores": scores, "median": float(np.median(v)), "min": float(v.min()),
                                            "max": float(v.max()),
                                            "wall_s": {s: r["wall_s"] for s, r in by_seed.items()}}
            print(f"{kind:<18} {len(v):>5} {np.median(v):>9.5f} {v.min():>9.5f} {v.max():>9.5f}  "
                  + " ".join(f"{s}:{x:.5f}" for s, x in scores.items()))
        best = {k: {s: r["score"] for s, r in by_seed.items()} for k, by_seed in by_kind.items()}
        kinds = list(best)
        seeds = sorted({s for b in best.values() for s in b})
        for n in sorted({min(3, len(seeds)), len(seeds)}):
            order = _ranking(best, kinds, seeds[:n])
            rep["optimizers"][opt][f"ranking_{n}_seeds"] = order
            print(f"ranking by median best score, seeds {seeds[:n]}: {' < '.join(order)}")
    opts = list(table)
    if len(opts) == 2:
        a, b = opts
        print(f"\n{a} vs {b}, median best score per controller (lower wins):")
        for kind in table[a]:
            if kind in table[b]:
                ma, mb = rep["optimizers"][a][kind]["median"], rep["optimizers"][b][kind]["median"]
                print(f"  {kind:<18} {ma:.5f} vs {mb:.5f}: {a if ma < mb else b}")
    if args.json:
        Path(args.json).write_text(json.dumps(rep, indent=2))


def ship(args):
    import subprocess

    from cfontsm_ros.offline.tune import objective
    from cfontsm_ros.tools.cli import gains_file

    start = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True).stdout.strip()
    runs = [json.loads(p.read_text()) for p in Path(args.out).glob(f"{args.optimizer}_*.json")]
    seeds = [args.seed] if args.seed is not None else [int(s) for s in args.seeds.split(",")] if args.seeds else None
    for kind in CONTROLLERS:
        mine = [r for r in runs if r["kind"] == kind and (seeds is None or r["seed"] in seeds)]
        if not mine:
            continue
        r = min(mine, key=lambda r: r["score"])
        r["metrics"] = max(r["per_scenario"], key=lambda m: objective(m, 1.0))
        fam = Family.load(r["family"])
        path = Path(args.to) / f"{kind}.yaml"
        rate = f" --rate {r['rate_hz']:g}" if r.get("rate_hz") else ""
        gains = (" --gains F" if args.start_name else f" --gains {r['start'][0]}") if r.get("start") else ""
        command = (f"cfontsm tune --controller {kind} --family {r['family']}{rate} --optimizer {args.optimizer}"
                   f" --budget {r['budget']} --seed {r['seed']}{gains} --out {path}")
        text = gains_file(r, command, f"family {fam.name} ({fam.plants} plants, mean + worst 20 %)", "plant")
        head, body = text.split("controller:", 1)
        which = (f"seed {args.seed}, as for every controller" if args.seed is not None
                 else f"the best of seeds {sorted(x['seed'] for x in mine)}")
        origin = f"F = {args.start_name.format(kind=kind)}" if args.start_name else f"the gains shipped at {start}"
        path.write_text(f"{head}# Started from {origin}; {which}.\n"
                        f"controller:{body}")
        print(f"{path}: seed {r['seed']}, objective {r['score']:.5g}")


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run")
    r.add_argument("--family", default="train")
    r.add_argument("--budget", type=int, default=150)
    r.add_argument("--seeds", default="1,2,3,4")
    r.add_argument("--optimizers", default="sobol-nm,cma")
    r.add_argument("--controllers")
    r.add_argument("--jobs", type=int, default=2)
    r.add_argument("--out", default="results/campaign")
    r.add_argument("--rate", type=float, help="control rate, Hz (default: the family's)")
    r.add_argument("--start", help="directory of <controller>.yaml gain files to start from")
    r.set_defaults(func=run)
    s = sub.add_parser("report")
    s.add_argument("--out", default="results/campaign")
    s.add_argument("--json")
    s.set_defaults(func=report)
    h = sub.add_parser("ship")
    h.add_argument("--optimizer", required=True)
    h.add_argument("--seed", type=int)
    h.add_argument("--seeds", help="the best of these seeds (default: of every seed)")
    h.add_argument("--start-name", help="the start, for the header ({kind}: the controller)")
    h.add_argument("--out", default="results/campaign")
    h.add_argument("--to", default="config/gains")
    h.set_defaults(func=ship)
    args = p.parse_args()
    args.func(args)


if __name__ == "__main__":
    main()
