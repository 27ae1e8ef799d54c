"""Run a command with one CPU kept busy, as a user's arm computer is never idle.

    python bench/with_hog.py [--cpu N] -- COMMAND [ARGS...]

A CPU hog (``while True: pass``, pinned to CPU N, default the last) starts first; the command
runs; the hog is stopped by its pid whatever the command did; the exit code is the command's.
For example the test suite on a busy machine: ``python bench/with_hog.py -- python -m pytest -q``,
or CI's whole run: ``python bench/with_hog.py -- .ci/run``.
"""

from __future__ import annotations

import argparse
import os
import signal
import subprocess
import sys
import time


def start_hog(cpu: int | None = None) -> subprocess.Popen:
    """The hog process, pinned to ``cpu`` (default the last CPU)."""
    hog = subprocess.Popen([sys.executable, "-c", "while True: pass"])
    os.sched_setaffinity(hog.pid, {os.cpu_count() - 1 if cpu is None else cpu})
    return hog


def stop_hog(hog: subprocess.Popen) -> None:
    os.kill(hog.pid, signal.SIGTERM)
    hog.wait()


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--cpu", type=int, help="the CPU kept busy (default the last)")
    p.add_argument("command", nargs=argparse.REMAINDER, help="-- then the command")
    args = p.parse_args()
    command = args.command[1:] if args.command[:1] == ["--"] else args.command
    if not command:
        p.error("give the command after --")
    hog = start_hog(args.cpu)
    t0 = time.monotonic()
    try:
        code = subprocess.call(command)
    finally:
        stop_hog(hog)
    print(f"with_hog: {' '.join(command)} exited {code} after {time.monotonic() - t0:.0f} s with CPU "
          f"{os.cpu_count() - 1 if args.cpu is None else args.cpu} busy", file=sys.stderr)
    return code


if __name__ == "__main__":
    sys.exit(main())
