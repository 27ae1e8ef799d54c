"""Tracking error and rates of a run from its recorded topics (live or from a bag), and its plots."""

from __future__ import annotations

from pathlib import Path

import numpy as np


def analyse(data: dict, t_from: float) -> dict:
    """RMSE and rates from recorded topics; errors taken at the reference stamps, from
    t_from seconds after the first reference on."""
    ref = data["reference"]
    js = data["joint_states"]
    cmd = data["motor_torque_cmd"]
    if len(ref) < 10 or len(js) < 10:
        raise RuntimeError(f"too little data: {len(ref)} references, {len(js)} joint states")
    t_r = np.array([r[0] for r in ref])
    q_d = np.array([r[2] for r in ref])
    t_j = np.array([r[0] for r in js])
    q = np.array([r[2] for r in js])
    order = np.argsort(t_j)
    t_j, q = t_j[order], q[order]
    sel = t_r >= t_r[0] + t_from
    q_at = np.column_stack([np.interp(t_r, t_j, q[:, i]) for i in range(q.shape[1])])
    e = (q_d - q_at)[sel]
    if not len(e):
        raise RuntimeError(f"no reference after the first {t_from:g} s: the controller stopped running"
                           f" ({len(ref)} references over {t_r[-1] - t_r[0]:.2f} s)")
    t_c = np.array([c[1] for c in cmd])
    t_js = np.array([r[1] for r in js])
    n = q.shape[1]
    if cmd:
        tau = np.column_stack([np.interp(t_r, np.array([c[0] for c in cmd]), np.array([c[2][i] for c in cmd]))
                               for i in range(n)])
    else:  # a record without commands (an identification experiment's): no torque to show
        tau = np.full((len(t_r), n), np.nan)
    return {
        "rmse": np.sqrt(np.mean(e**2, axis=0)).tolist(),
        "max_abs_error": np.max(np.abs(e), axis=0).tolist(),
        "command_rate_hz": float((len(t_c) - 1) / (t_c[-1] - t_c[0])) if len(t_c) > 1 else 0.0,
        "joint_state_rate_hz": float((len(t_js) - 1) / (t_js[-1] - t_js[0])),
        "samples": int(sel.sum()),
        "t": (t_r - t_r[0]).tolist(), "q_d": q_d.tolist(), "q": q_at.tolist(), "tau": tau.tolist(),
    }


def plot_analysis(res: dict, out_dir, title: str, t_from: float = 0.0, fault: str = "") -> list:
    """The offline comparison's tracking, error and torque plots from :func:`analyse`'s result:
    the first ``t_from`` s shaded as not scored, and ``fault`` (a cause) marked where the
    reference ends."""
    from ..offline.plots import plot_runs
    from ..offline.sim import Run
    t = np.array(res["t"])
    n = np.array(res["q"]).shape[1]
    run = Run(t, np.array(res["q"]), np.array(res["q_d"]), np.array(res["tau"]),
              np.zeros((len(t), n)), np.zeros((len(t), n), bool), bool(fault))
    return plot_runs(Path(out_dir), title, {"controller": run}, window=(t_from, float(t[-1])),
                     fault=(float(t[-1]), fault) if fault else None)
