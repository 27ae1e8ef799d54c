"""The stacks on a busy computer: a CPU hog on one of the two cores for the whole run.

    python bench/busy_stack.py [--stacks sim,mit,cia402] [--rates auto,1000] [--duration 20] [--runs 1]
                               [--no-hog] [--json F]

For each stack (``sim``: controller + sim_plant; ``mit`` / ``cia402``: controller +
emulated_arm, the bridge and emulated drives of that protocol) and each rate (``auto``: the
one ``cfontsm check`` finds this computer holds at the start of the run, as ``cfontsm demo``
does by default; or a number, Hz) it runs ``cfontsm demo`` for ``--duration`` s and prints the
rate asked and reached, overruns, the RMSE, and whether the run was ok (no fault, every process
exited 0, the loop at 95 % of its rate or more, overruns in at most 1 % of its ticks), with the
failures named. The hog (``while True: pass``, pinned to the last CPU) starts before the first
run and is stopped by its pid at the end, whatever happened; ``--no-hog`` runs the same on an
idle computer, for the ratio.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time

from with_hog import start_hog, stop_hog

from cfontsm_ros.tools.demo import demo


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--stacks", default="sim,mit,cia402")
    p.add_argument("--rates", default="auto,1000", help="comma-separated: auto or Hz")
    p.add_argument("--duration", type=float, default=20.0)
    p.add_argument("--runs", type=int, default=1, help="runs of each stack and rate")
    p.add_argument("--no-hog", action="store_true", help="no CPU hog (the idle reference)")
    p.add_argument("--json", help="write every run's figures here")
    args = p.parse_args()
    hog = None if args.no_hog else start_hog()
    rows = []
    try:
        time.sleep(1.0)
        for stack in args.stacks.split(","):
            for rate in args.rates.split(","):
                for k in range(args.runs):
                    s = demo(args.duration, plot_dir=None, emulate=None if stack == "sim" else stack,
                             rate_hz="auto" if rate == "auto" else float(rate), state_timeout=0.05)
                    d = s["controller_diagnostics"]
                    rows.append(dict(stack=stack, rate=rate, run=k + 1, target_hz=d.get("target_rate_hz"),
                                     rate_hz=d.get("rate_hz"), overruns=d.get("overruns"), ticks=d.get("ticks"),
                                     rmse_mrad=s.get("rmse_mrad"), ok=s["ok"], failures=s["failures"]))
                    print(json.dumps(rows[-1]), file=sys.stderr, flush=True)
    finally:
        if hog is not None:
            stop_hog(hog)
    print(f"busy stack ({'no hog' if args.no_hog else 'a CPU hog on CPU ' + str(os.cpu_count() - 1)}, "
          f"{args.duration:g} s runs, {time.strftime('%Y-%m-%d %H:%M')})")
    print(f"  {'stack':<7} {'asked':>6} {'target':>7} {'reached':>8} {'overruns':>10} {'RMSE mrad':>16}  ok")
    for r in rows:
        rmse = "/".join(f"{x:.2f}" for x in r["rmse_mrad"]) if r["rmse_mrad"] else "-"
        over = f"{r['overruns']}/{r['ticks']}"
        print(f"  {r['stack']:<7} {r['rate']:>6} {r['target_hz']!s:>7} {r['rate_hz']!s:>8} {over:>10} {rmse:>16}  "
              f"{'yes' if r['ok'] else 'NO: ' + '; '.join(r['failures'])}")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(rows, f, indent=2)


if __name__ == "__main__":
    main()
