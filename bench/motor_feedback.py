"""Benchmark: the emulated arm on motor encoders only, the link angle estimated by the bridge.

    python bench/motor_feedback.py [--runs 3] [--duration 20] [--protocol mit] [--link]

Runs ``cfontsm demo --emulate PROTOCOL --feedback motor`` (the controller with
``config/motor_feedback.yaml``'s gains) ``--runs`` times, recording each run with the
emulator's ground truth (``drive_emulator/plant_state``, the plant's link angle at 100 Hz);
with ``--link`` a ``--feedback link`` run (a joint encoder) after each, for comparison. Per
run: whether it ended running, the controller's rate and overruns, the load average over the
run (the machine is shared), the tracking RMSE of the true link angle against the reference
(mrad, after the first 5 s), the demo's own RMSE (of what the controller saw: the estimate),
and the estimate's RMS error against the truth. Prints one line per run.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
from pathlib import Path

import numpy as np
from rosbags.rosbag2 import Reader

from cfontsm_ros.records.bag_writer import TYPESTORE
from cfontsm_ros.tools.demo import demo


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


def truth_figures(bag, t_from: float = 5.0) -> dict:
    """Tracking RMSE of the true link angle against the reference, and the estimate's RMS error
    against the true link angle (mrad per joint), at the ground truth's stamps."""
    t_true, q_true = _series(bag, "plant_state")
    t_ref, q_ref = _series(bag, "reference")
    t_js, q_js = _series(bag, "joint_states")
    if len(t_ref) < 10 or len(t_true) < 10:
        return {}
    sel = (t_true >= t_ref[0] + t_from) & (t_true <= t_ref[-1])
    t = t_true[sel]

    def at(ts, xs):
        return np.column_stack([np.interp(t, ts, xs[:, j]) for j in range(xs.shape[1])])

    e_track = at(t_ref, q_ref) - q_true[sel]
    e_est = at(t_js, q_js) - q_true[sel]
    return {"true_rmse_mrad": (1e3 * np.sqrt(np.mean(e_track**2, axis=0))).tolist(),
            "estimate_rms_error_mrad": (1e3 * np.sqrt(np.mean(e_est**2, axis=0))).tolist()}


def one(protocol: str, feedback: str, duration: float, out: Path, k: int) -> dict:
    bag = out / f"{feedback}_{k}"
    load0 = os.getloadavg()[0]
    s = demo(duration, plot_dir=None, emulate=protocol, feedback=feedback, record=bag)
    s["load"] = (load0 + os.getloadavg()[0]) / 2
    s.update(truth_figures(bag))
    return s


def line(k: int, feedback: str, s: dict) -> str:
    d = s.get("controller_diagnostics", {})
    f = lambda v: "/".join(f"{x:.2f}" for x in v) if v else "-"  # noqa: E731
    return (f"run {k} {feedback:5s} {'ok    ' if s['ok'] else 'FAILED'} controller {d.get('rate_hz', '?')} Hz, "
            f"overruns {d.get('overruns', '?')}/{d.get('ticks', '?')}, load {s['load']:.1f}; true RMSE "
            f"{f(s.get('true_rmse_mrad'))} mrad, demo RMSE {f(s.get('rmse_mrad'))} mrad, estimate error "
            f"{f(s.get('estimate_rms_error_mrad'))} mrad" + ("" if s["ok"] else f"; {'; '.join(s['failures'])}"))


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--runs", type=int, default=3)
    p.add_argument("--duration", type=float, default=20.0, help="s per run (default 20)")
    p.add_argument("--protocol", choices=["mit", "cia402"], default="mit")
    p.add_argument("--link", action="store_true", help="a --feedback link run after each, for comparison")
    args = p.parse_args()
    out = Path(tempfile.mkdtemp(prefix="motor_feedback_"))
    failed = 0
    for k in range(1, args.runs + 1):
        for feedback in ("motor", "link") if args.link else ("motor",):
            s = one(args.protocol, feedback, args.duration, out, k)
            failed += not s["ok"]
            print(line(k, feedback, s), flush=True)
    print(f"bags in {out}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
