"""Benchmark: evaluating one gain set on a family of plants, the inner loop of tuning.

    python bench/family_speed.py [--family test] [--controller cfontsm] [--workers 1,2]

Prints the load (``/proc/loadavg``), then for one scalar run (``simulate``, one plant) and for the
lockstep evaluation of the whole family (:func:`~cfontsm_ros.offline.lockstep.evaluate`) over
each number of worker processes: wall and CPU seconds, the aggregate simulated time over wall
time, and its ratio to the single scalar run's. Target: >= 100x real time aggregate for a
32-plant, 10 s family on a 2-core machine. The machine may be shared: read the figures with the
load printed beside them.
"""

from __future__ import annotations

import argparse
import os
import time

from cfontsm_ros.offline.compare import run_one
from cfontsm_ros.offline.family import Family
from cfontsm_ros.offline.lockstep import evaluate


def _timed(f):
    w, c = time.perf_counter(), time.process_time()
    f()
    return time.perf_counter() - w, time.process_time() - c


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--family", default="test")
    p.add_argument("--controller", default="cfontsm")
    p.add_argument("--workers", default="1,2")
    args = p.parse_args()
    fam = Family.load(args.family)
    scs = fam.scenarios()
    sim_s = sum(sc.duration for sc in scs)
    print(f"load average {open('/proc/loadavg').read().split()[:3]} on {os.cpu_count()} cores")
    print(f"family {fam.name}: {fam.plants} plants x {scs[0].duration:g} s = {sim_s:g} s simulated; {args.controller}")
    wall, cpu = _timed(lambda: run_one(scs[0], args.controller))
    single = scs[0].duration / wall
    print(f"{'one scalar run (simulate)':<34} wall {wall:6.2f} s  cpu {cpu:6.2f} s  {single:7.1f}x real time")
    evaluate(args.controller, [{}], scs[:2], workers=max(int(w) for w in args.workers.split(",")))  # fork the pools
    for w in (int(x) for x in args.workers.split(",")):
        wall, cpu = _timed(lambda w=w: evaluate(args.controller, [{}], scs, workers=w))
        print(f"{f'family, lockstep, {w} worker(s)':<34} wall {wall:6.2f} s  cpu {cpu:6.2f} s  {sim_s / wall:7.1f}x"
              f" real time aggregate = {sim_s / wall / single:.1f}x the single run")
    print(f"load average {open('/proc/loadavg').read().split()[:3]} (after)")


if __name__ == "__main__":
    main()
