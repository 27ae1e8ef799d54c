"""Benchmark: cost per step and accuracy of the streaming fractional operators over 1 hour.

    python bench/fractional_cost.py [--seconds 3600] [--dt 0.001]

Prints, for a Derivative and an Integral on 2 signals:
- per-step cost (p50, p99, in µs) after 1 s, 1 min and 1 h of history; beside it, timed step
  by step in alternation, an operator with 1 s of history, and the ratio of the two (target
  for 1 h: <= 1.5), which cancels the machine's load drifting over the hour; and, as the
  reference, one full-history GL step (np.dot over the whole history) at the same lengths;
- the largest relative deviation from the exact full-history GL sum over the whole run
  (target <= 1e-3), relative to ``dt^-a sum_j |w_j| |x_{k-j}|`` (the size of the sum; for the
  positive signal and the integral this is the pointwise relative error), computed by FFT.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from scipy.signal import fftconvolve

from cfontsm_ros.control.fractional import Derivative, Integral, gl_weights


def signals(t):
    """Two inputs like sig(e)^b of a tracking error: one positive, one zero-mean."""
    rng = np.random.default_rng(0)
    pos = 0.2 + 0.1 * np.sin(2 * np.pi * 0.5 * t) + 0.05 * np.sin(2 * np.pi * 3.1 * t)
    zero_mean = 0.1 * np.sin(2 * np.pi * 0.2 * t) + 0.01 * rng.normal(size=t.size)
    return np.column_stack([pos, zero_mean])


def run(make_op, x, checkpoints, block=4000, short=1000):
    """Stream x through one operator; at each checkpoint time a block of its steps.

    The block alternates each step with an operator of the same kind that has seen only the
    last ``short`` samples (1 s at 1 kHz), so both are timed under the same machine load.
    Returns the outputs and {checkpoint: (µs of the long-history op, µs of the short one)}.
    """
    op = make_op()
    y = np.empty_like(x)
    timings = {}
    clock = time.perf_counter_ns
    k = 0
    for c in checkpoints:
        for j in range(k, c):
            y[j] = op.step(x[j])
        k = c
        ref = make_op()
        for xi in x[max(0, c - short):c]:
            ref.step(xi)
        ns = np.empty((block, 2))
        for i in range(block):
            t0 = clock()
            y[k] = op.step(x[k])
            t1 = clock()
            ref.step(x[k])
            ns[i] = t1 - t0, clock() - t1
            k += 1
        timings[c] = ns / 1e3
    for j in range(k, len(x)):
        y[j] = op.step(x[j])
    return y, timings


def naive_step_cost(history, repeats=200):
    """µs for one full-history GL step on 2 signals (dot over the whole buffer)."""
    w = np.random.default_rng(1).normal(size=history)
    buf = np.random.default_rng(2).normal(size=(history, 2))
    reps = max(3, min(repeats, int(2e7 // history)))
    t0 = time.perf_counter_ns()
    for _ in range(reps):
        w @ buf
    return (time.perf_counter_ns() - t0) / reps / 1e3


def deviation(x, y, order, dt):
    w = gl_weights(order, len(x))
    worst = []
    for i in range(x.shape[1]):
        ref = fftconvolve(w, x[:, i])[: len(x)] * dt**-order
        size = fftconvolve(np.abs(w), np.abs(x[:, i]))[: len(x)] * dt**-order
        worst.append(float(np.max(np.abs(y[:, i] - ref) / size)))
    return worst


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--seconds", type=float, default=3600.0, help="run length (default 3600)")
    p.add_argument("--dt", type=float, default=1e-3)
    args = p.parse_args()
    dt = args.dt
    n = int(round(args.seconds / dt))
    marks = [m for m in (1.0, 60.0, 3600.0) if m <= args.seconds]
    # the last block ends at n: start it one block before the end
    checkpoints = sorted({min(int(round(m / dt)), n - 4000) for m in marks})
    x = signals(np.arange(n) * dt)
    print(f"{n} steps of dt = {dt} s ({args.seconds:g} s), 2 signals")
    run(lambda: Derivative(0.5, dt, 2), x[:20000], [])  # warm up caches and clocks
    ok = True
    for name, make_op, order in (("Derivative(0.6)", lambda: Derivative(0.6, dt, 2), 0.6),
                                 ("Integral(0.3)", lambda: Integral(0.3, dt, 2), -0.3)):
        t0 = time.perf_counter()
        y, timings = run(make_op, x, checkpoints)
        wall = time.perf_counter() - t0
        print(f"\n{name}: {wall:.1f} s wall for the run")
        print(f"  {'history':>9} {'p50 µs':>7} {'p99 µs':>7} {'1 s-history op p50':>19}"
              f" {'ratio':>6} {'full-GL µs':>11} {'full/ours':>9}")
        p50 = {}
        for c, m in zip(checkpoints, marks):
            us = timings[c]
            p50[m] = np.percentile(us[:, 0], 50)
            same_time_short = np.percentile(us[:, 1], 50)
            full = naive_step_cost(c)
            print(f"  {m:>8g}s {p50[m]:>7.2f} {np.percentile(us[:, 0], 99):>7.2f}"
                  f" {same_time_short:>19.2f} {p50[m] / same_time_short:>6.3f} {full:>11.1f}"
                  f" {full / p50[m]:>9.1f}")
        last = timings[checkpoints[-1]]
        ratio = np.percentile(last[:, 0], 50) / np.percentile(last[:, 1], 50)
        dev = deviation(x, y, order, dt)
        ok &= ratio <= 1.5 and max(dev) <= 1e-3
        print(f"  cost ratio {marks[-1]:g} s / 1 s of history, timed side by side: {ratio:.3f}"
              f" (target <= 1.5); across the run (p50 at {marks[-1]:g} s / p50 at 1 s):"
              f" {p50[marks[-1]] / p50[marks[0]]:.3f}")
        print(f"  max relative deviation from full-history GL: positive signal {dev[0]:.2e},"
              f" zero-mean signal {dev[1]:.2e} (target <= 1e-3)")
    print("\nall targets met" if ok else "\nTARGET MISSED")


if __name__ == "__main__":
    main()
