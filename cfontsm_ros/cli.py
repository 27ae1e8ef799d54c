"""``cfontsm``: the package's command line (offline tools; no ROS needed)."""

from __future__ import annotations

import argparse
import json
import sys

import numpy as np

from .config import controller_gains
from .control import CONTROLLERS, ControlError, make_controller
from .plant import RigidArmPlant
from .sim import rmse, simulate
from .trajectory import Sinusoid


def _simulate(args) -> int:
    kinds = args.controllers.split(",") if args.controllers else list(CONTROLLERS)
    for kind in kinds:
        if kind not in CONTROLLERS:
            raise ValueError(f"unknown controller '{kind}'; expected some of {','.join(CONTROLLERS)}")
    ref = Sinusoid(amplitude=[0.5, 0.4], frequency_hz=[0.25, 0.4])
    window = slice(int(round(args.duration / 2 / args.dt)), None)  # second half: steady state
    res = np.deg2rad(args.encoder_resolution_deg)
    out = {"duration_s": args.duration, "dt_s": args.dt, "plant": "rigid 2-link reference arm",
           "metrics_window_s": [args.duration / 2, args.duration], "controllers": {}}
    print(f"{'controller':<18} {'RMSE q1 (rad)':>14} {'RMSE q2 (rad)':>14} {'max|e| (rad)':>13}"
          f" {'RMS tau (N m)':>14}  diverged")
    for kind in kinds:
        ctrl = make_controller(kind, controller_gains(kind, args.gains), 2, args.dt)
        run = simulate(ctrl, RigidArmPlant(), ref, args.duration, args.dt, encoder_resolution=res)
        e = run.error()[window]
        r = rmse(e)
        m = np.abs(e).max(axis=0) if len(e) else np.full(2, np.nan)
        tau_rms = np.sqrt(np.mean(run.tau**2, axis=0)) if len(run.tau) else np.full(2, np.nan)
        print(f"{kind:<18} {r[0]:>14.3e} {r[1]:>14.3e} {m.max():>13.3e} {tau_rms.max():>14.3f}"
              f"  {run.diverged}{' (' + run.reason + ')' if run.diverged else ''}")
        out["controllers"][kind] = {"rmse": r.tolist(), "max_abs_error": m.tolist(),
                                    "rms_torque": tau_rms.tolist(), "diverged": run.diverged}
    if args.json:
        with open(args.json, "w") as f:
            json.dump(out, f, indent=2)
    return 0


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="cfontsm", description=__doc__)
    sub = p.add_subparsers(dest="command", required=True)
    s = sub.add_parser("simulate", help="offline closed loop of the controllers on the rigid arm")
    s.add_argument("--controllers", help=f"comma-separated subset of {','.join(CONTROLLERS)}")
    s.add_argument("--duration", type=float, default=10.0, help="s (default 10)")
    s.add_argument("--dt", type=float, default=1e-3, help="control period, s (default 0.001)")
    s.add_argument("--encoder-resolution-deg", type=float, default=0.009,
                   help="encoder quantisation step in degrees, 0 = ideal (default 0.009)")
    s.add_argument("--gains", help="controller.yaml to take the gains from (default: shipped)")
    s.add_argument("--json", help="write the metrics to this JSON file")
    s.set_defaults(func=_simulate)
    args = p.parse_args(argv)
    try:
        return args.func(args)
    except (ControlError, ValueError, KeyError, OSError) as exc:
        print(f"cfontsm {args.command}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
