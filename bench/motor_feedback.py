"""Benchmark: the emulated arm on motor encoders only, the link angle estimated by the bridge.

    python bench/motor_feedback.py [--runs 3] [--duration 20] [--protocol mit] [--link] [--priority 50]
                                   [--state-timeout 0.05] [--rate 500] [--params F]

Runs ``cfontsm demo --emulate PROTOCOL --feedback motor`` (the controller with the
motor-feedback gains of its rate band: ``config/motor_feedback.yaml`` at 1 kHz) ``--runs``
times, beside a ``recorder`` of the joint states, the reference and the emulator's ground
truth (``drive_emulator/plant_state``, the plant's link angle at 100 Hz); with ``--link`` a
``--feedback link`` run (a joint encoder) after each, for comparison; with ``--priority N`` the
controller and the emulated arm run with ``thread_priority`` and ``middleware_priority`` N
(SCHED_FIFO, the checklist's step 6, for a computer other jobs share), and the recorder at a
tenth of N, so that it keeps up with the 1 kHz topics; ``--state-timeout`` is the demo's (the
controller's, the bridge's feedback and command timeouts); ``--rate`` the controller's and the
bridge's (default: the config's, 1 kHz); ``--params`` a controller parameter file over those
gains (another gain set to compare). Per run: whether it ended running, the controller's
rate and overruns, the load average over the run (the machine is shared), the tracking RMSE of
the true link angle against the reference (mrad, after the first 5 s), the demo's own RMSE (of
what the controller saw: the estimate), and the estimate's RMS error against the truth. Prints
one line per run.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
from pathlib import Path

import numpy as np
from rosbags.rosbag2 import Reader

from cfontsm_ros.offline.sim import rmse
from cfontsm_ros.records.bag_writer import TYPESTORE
from cfontsm_ros.tools.demo import demo
from cfontsm_ros.tools.processes import start_node, stop_node

TOPICS = ["joint_states", "controller/reference", "drive_emulator/plant_state"]


def _series(bag, name: str) -> tuple[np.ndarray, np.ndarray]:
    """Stamps (s) and positions of the JointState topic ending in ``name``, sorted."""
    t, x = [], []
    with Reader(Path(bag)) as reader:
        conns = [c for c in reader.connections if c.topic.endswith(name)]
        for conn, _, raw in reader.messages(connections=conns) if conns else ():
            m = TYPESTORE.deserialize_cdr(raw, conn.msgtype)
            t.append(m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec)
            x.append(np.array(m.position))
    order = np.argsort(t)
    return np.array(t)[order], np.array(x)[order]


def truth_figures(bag, t_from: float = 5.0, gap: float = 0.01) -> dict:
    """Tracking RMSE of the true link angle against the reference, and the estimate's RMS error
    against the true link angle (mrad per joint), at the ground truth's stamps where the
    reference and the joint states both have samples within ``gap`` s on either side (a
    recorder that fell behind drops messages: no interpolation across its gaps)."""
    t_true, q_true = _series(bag, "plant_state")
    t_ref, q_ref = _series(bag, "reference")
    t_js, q_js = _series(bag, "joint_states")
    if len(t_ref) < 10 or len(t_true) < 10 or len(t_js) < 10:
        return {}

    def bracketed(ts):
        i = np.clip(np.searchsorted(ts, t_true), 1, len(ts) - 1)
        return (t_true - ts[i - 1] < gap) & (ts[i] - t_true < gap) & (t_true >= ts[0]) & (t_true <= ts[-1])

    sel = bracketed(t_ref) & bracketed(t_js) & (t_true >= t_ref[0] + t_from)
    t = t_true[sel]
    if len(t) < 10:
        return {}

    def at(ts, xs):
        return np.column_stack([np.interp(t, ts, xs[:, j]) for j in range(xs.shape[1])])

    e_track = at(t_ref, q_ref) - q_true[sel]
    e_est = at(t_js, q_js) - q_true[sel]
    return {"true_rmse_mrad": (1e3 * rmse(e_track)).tolist(), "estimate_rms_error_mrad": (1e3 * rmse(e_est)).tolist(),
            "truth_samples": len(t)}


def one(protocol: str, feedback: str, duration: float, out: Path, k: int, priority: int, timeout: float,
        rate: float | None = None, extra=()) -> dict:
    bag = out / f"{feedback}_{k}"
    params = []
    if priority:
        params.append(out / "priority.yaml")
        params[0].write_text(f"/**:\n  ros__parameters:\n    thread_priority: {priority}\n"
                             f"    middleware_priority: {priority}\n")
    low = max(1, priority // 10) if priority else 0
    recorder = start_node("recorder", extra=[f"path:={bag}", f"topics:=[{','.join(TOPICS)}]",
                                             f"thread_priority:={low}", f"middleware_priority:={low}"])
    load0 = os.getloadavg()[0]
    try:
        s = demo(duration, plot_dir=None, controller_params=[*params, *extra], state_timeout=timeout, emulate=protocol,
                 feedback=feedback, arm_params=params, rate_hz=rate)
    finally:
        stop_node(recorder)
    s["load"] = (load0 + os.getloadavg()[0]) / 2
    s.update(truth_figures(bag))
    return s


def line(k: int, feedback: str, s: dict) -> str:
    d = s.get("controller_diagnostics", {})
    f = lambda v: "/".join(f"{x:.2f}" for x in v) if v else "-"  # noqa: E731
    return (f"run {k} {feedback:5s} {'ok    ' if s['ok'] else 'FAILED'} controller {d.get('rate_hz', '?')} Hz, "
            f"overruns {d.get('overruns', '?')}/{d.get('ticks', '?')}, load {s['load']:.1f}; true RMSE "
            f"{f(s.get('true_rmse_mrad'))} mrad, demo RMSE {f(s.get('rmse_mrad'))} mrad, estimate error "
            f"{f(s.get('estimate_rms_error_mrad'))} mrad ({s.get('truth_samples', 0)} samples)"
            + ("" if s["ok"] else f"; {'; '.join(s['failures'])}"))


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--runs", type=int, default=3)
    p.add_argument("--duration", type=float, default=20.0, help="s per run (default 20)")
    p.add_argument("--protocol", choices=["mit", "cia402"], default="mit")
    p.add_argument("--link", action="store_true", help="a --feedback link run after each, for comparison")
    p.add_argument("--priority", type=int, default=0, help="SCHED_FIFO priority of the loops (default 0: normal)")
    p.add_argument("--state-timeout", type=float, default=0.05, help="s, the demo's (default 0.05)")
    p.add_argument("--rate", type=float, default=None, help="Hz, the controller's and the bridge's (default: the config's)")
    p.add_argument("--params", action="append", default=[], help="a controller parameter file over the gains (repeatable)")
    args = p.parse_args()
    out = Path(tempfile.mkdtemp(prefix="motor_feedback_"))
    failed = 0
    for k in range(1, args.runs + 1):
        for feedback in ("motor", "link") if args.link else ("motor",):
            s = one(args.protocol, feedback, args.duration, out, k, args.priority, args.state_timeout, args.rate,
                    args.params)
            failed += not s["ok"]
            print(line(k, feedback, s), flush=True)
    print(f"bags in {out}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
