"""``cfontsm demo``: sim_plant and controller as two processes on loopback, measured from
the topics: RMSE per joint, loop statistics, a plot and optionally a JSON summary."""

from __future__ import annotations

import json
import os
import sys
from pathlib import Path

from ..config import config_dir, motor_feedback_file
from ..records.analysis import analyse, plot_analysis
from .check import auto_rate, configured
from .observer import PLANT_STATUS, Observer, enable_nodes
from .processes import check_alive, ros_env, stall_args, start_node, stop_node

PLOTS = ("tracking.png", "errors.png", "torques.png")


def _check_alive(names, procs) -> None:
    dead = [f"{n} exited with {p.returncode}: {p.stdout.read().strip()[-500:] if p.stdout else ''}"
            for n, p in zip(names, procs) if p.poll() is not None]
    if dead:
        raise RuntimeError("; ".join(dead))


def demo(duration: float = 20.0, json_path=None, plot_dir="demo_out", controller_params=(),
         controller_type: str | None = None, state_timeout: float = 0.05, emulate: str | None = None,
         feedback: str = "link", arm_params=(), rate_hz: float | None = None, record=None) -> dict:
    """Run controller + sim_plant, or with ``emulate`` (mit | cia402) controller +
    emulated_arm (bridge + drive_emulator on a virtual CAN bus), and measure them from the
    topics. ``feedback``: what the emulated drives' encoders see (link, motor or both; with motor the
    bridge estimates the link angle and the controller takes the motor-feedback gains of its
    rate band, :func:`~cfontsm_ros.config.motor_feedback_file`, before ``controller_params``); ``rate_hz``
    overrides the controller's and the bridge's rate; ``record``: a bag directory for the run's
    topics (the ``recorder`` node)."""
    if not duration > 0:
        raise ValueError(f"--duration {duration:g}: must be > 0 s")
    ros_env()
    if rate_hz == "auto":
        rate_hz, state_timeout = auto_rate(controller_params, controller_type, state_timeout, emulate)
    cfg = config_dir()
    if plot_dir:  # a run that fails before its plots must not leave the last run's
        for name in PLOTS:
            Path(plot_dir, name).unlink(missing_ok=True)
    if emulate:
        # the same allowance for a stalled process as the controller's state_timeout
        arm = [f"feedback:={feedback}", *stall_args(state_timeout)]
        arm += [f"bridge:rate_hz:={float(rate_hz)}"] if rate_hz else []
        procs, names = [start_node("emulated_arm", [cfg / f"hardware_{emulate}.yaml", *arm_params], arm)], ["emulated_arm"]
    else:  # the same allowance for a stalled controller as for a stalled plant; the plant at the loop's rate
        plant = [f"command_timeout:={state_timeout}"] + ([f"rate_hz:={float(rate_hz)}"] if rate_hz else [])
        procs, names = [start_node("sim_plant", [cfg / "sim_plant.yaml"], plant)], ["sim_plant"]
    extra = [f"state_timeout:={state_timeout}"] + ([f"rate_hz:={float(rate_hz)}"] if rate_hz else [])
    if emulate and feedback == "motor":  # the motor-feedback gains of the loop's rate band
        rate = float(rate_hz) if rate_hz else configured(controller_params)[0]
        controller_params = [motor_feedback_file(rate), *controller_params]
    if controller_type:
        extra.append(f"controller_type:={controller_type}")
    procs.insert(0, start_node("controller", [cfg / "controller.yaml", *controller_params], extra))
    names.insert(0, "controller")
    if record:  # stopped last, so it keeps the nodes' last messages
        topics = ["joint_states", "motor_torque_cmd", "controller/reference", "controller/state", "/diagnostics"]
        topics += ["motor_states", "drive_emulator/plant_state"] if emulate else []  # with the emulator's ground truth
        procs.append(start_node("recorder", extra=[f"path:={Path(record).resolve()}",
                                                   f"topics:=[{','.join(topics)}]"]))
        names.append("recorder")
    rec = None
    try:
        rec = Observer()
        if not rec.spin_for(30.0, until=lambda: len(rec.raw["joint_states"]) > 50):
            check_alive(names, procs)
            raise RuntimeError(f"no joint_states from {names[1]} within 30 s")
        enable_nodes(rec, ["bridge", "controller"] if emulate else ["controller"],
                     check=lambda: check_alive(names, procs), heard_by=PLANT_STATUS["can" if emulate else "sim"],
                     started=True)
        rec.decode()
        for v in rec.data.values():
            v.clear()
        print(f"running for {duration:g} s (domain {os.environ['ROS_DOMAIN_ID']}, loopback only)",
              file=sys.stderr)
        for k in range(int(duration)):
            rec.spin_for(1.0)
            print(f"  {k + 1} / {duration:g} s", file=sys.stderr, flush=True)
        rec.spin_for(duration - int(duration))
        rec.spin_for(1.5, until=lambda: "controller: loop" in rec.diagnostics)
        diag = dict(rec.diagnostics.get("controller: loop", {}))
        plant_diag = dict(rec.diagnostics.get(PLANT_STATUS["can" if emulate else "sim"], {}))
        drives_diag = dict(rec.diagnostics.get("drive_emulator: drives", {}))
    finally:
        codes = {name: stop_node(p) for name, p in zip(names, procs)}
        if rec is not None:
            rec.close()
    failures = [f"controller ended in mode {diag.get('mode')}: {diag.get('cause')}"] if diag.get("mode") != "running" else []
    if emulate and plant_diag.get("mode") != "running":
        failures.append(f"bridge ended in mode {plant_diag.get('mode')}: {plant_diag.get('cause')}")
    failures += loop_failures(diag)
    failures += [f"{name} exited with {code}" for name, code in codes.items() if code != 0]
    for line in failures:
        print(f"FAILED: {line}", file=sys.stderr)
    summary = dict(ok=not failures, failures=failures, duration_s=duration, controller_diagnostics=typed(diag),
                   exit_codes=codes, **{("bridge" if emulate else "sim_plant") + "_diagnostics": typed(plant_diag)})
    if emulate:
        summary["drives_diagnostics"] = typed(drives_diag)  # the emulated arm's: plant time lost to stalls
    t_from = min(duration / 2, 5.0)
    try:
        res = analyse(rec.decode(), t_from)
    except RuntimeError as exc:
        if not failures:
            raise
        print(f"FAILED: nothing to measure: {exc}", file=sys.stderr)
        res = None
    if res is not None:
        summary.update(rmse_mrad=[1e3 * x for x in res["rmse"]],
                       max_abs_error_mrad=[1e3 * x for x in res["max_abs_error"]],
                       **{k: res[k] for k in ("command_rate_hz", "joint_state_rate_hz", "samples")})
        window = f"after the first {t_from:g} s" + (f"; {res['samples']} samples, up to the failure" if failures else "")
        print(f"RMSE per joint: {[f'{x:.3f} mrad' for x in summary['rmse_mrad']]}; max |e| "
              f"{[f'{x:.3f} mrad' for x in summary['max_abs_error_mrad']]} ({window})")
        print(f"motor_torque_cmd {res['command_rate_hz']:.1f} Hz, joint_states {res['joint_state_rate_hz']:.1f} Hz")
    print(f"controller: {diag.get('rate_hz', '?')} Hz of {diag.get('target_rate_hz', '?')}, period p99 "
          f"{diag.get('period_p99_ms', '?')} ms, compute p99 {diag.get('compute_p99_us', '?')} µs, overruns (ticks over a "
          f"period) {diag.get('overruns', '?')} of {diag.get('ticks', '?')}, mode {diag.get('mode', '?')}; "
          f"exit codes {codes}")
    if plot_dir and res is not None:
        title = f"controller + bridge + {emulate} drive emulator" if emulate else "controller + sim_plant"
        fault = next((f for f in failures if f.startswith(("controller ended", "bridge ended"))), "")
        summary["plots"] = [str(p) for p in plot_analysis(res, plot_dir, f"demo: {title} over ROS 2", t_from, fault)]
        print(f"plots: {', '.join(summary['plots'])}")
    if json_path:
        Path(json_path).write_text(json.dumps(summary, indent=2))
    return summary


# A run whose loop fell under this share of its rate, or overran its period in more than
# this share of its ticks, did not run as configured: the figures measured are not the
# controller's at that rate (cfontsm check tells what the computer holds).
MIN_RATE_SHARE = 0.95
MAX_OVERRUN_SHARE = 0.01


def loop_failures(diag: dict) -> list[str]:
    """Why the controller's loop, from its last diagnostics, did not keep its rate, if it did not."""
    try:
        rate, target = float(diag["rate_hz"]), float(diag["target_rate_hz"])
        overruns, ticks = int(diag["overruns"]), int(diag["ticks"])
    except (KeyError, ValueError):
        return ["no loop diagnostics from the controller"]
    out = []
    if rate < MIN_RATE_SHARE * target:
        out.append(f"controller loop at {rate:.0f} Hz, under {MIN_RATE_SHARE:.0%} of its {target:g} Hz "
                   "(cfontsm check: what this computer holds)")
    if ticks and overruns > MAX_OVERRUN_SHARE * ticks:
        out.append(f"controller loop overran its period in {overruns} of {ticks} ticks "
                   f"(over {MAX_OVERRUN_SHARE:.0%})")
    return out


def typed(values: dict) -> dict:
    """Diagnostics values (text on the wire) as numbers and booleans where they are ones."""
    out = {}
    for k, v in values.items():
        if isinstance(v, str):
            if v in ("True", "False", "true", "false"):
                v = v.lower() == "true"
            else:
                for kind in (int, float):
                    try:
                        v = kind(v)
                        break
                    except ValueError:
                        pass
        out[k] = v
    return out
