"""``cfontsm identify``: the identification experiment on the arm (or a stand-in) and the fit
of its model from the recorded bag.

The experiment (:func:`excite`): an excitation designed for the regressor inside the bounds
given (:mod:`cfontsm_ros.offline.excitation`), written as a scenario file, followed by the
``controller`` with soft TDC gains (``config/identification.yaml``) as its ``reference.file``,
on ``sim_plant``, ``emulated_arm`` or the arm's running ``bridge``, and recorded by a
``recorder`` into a bag. The nodes enforce the bounds: the controller refuses a reference
over ``trajectory.max_velocity`` / ``max_acceleration``, faults over ``velocity_limit`` and
its tracking-error limit, and clamps its torque to the torque limit; on the arm the bridge
keeps its own soft position limits, velocity and torque limits.

The fit (:func:`fit`): :mod:`cfontsm_ros.offline.identify` on the bag, a report, a plot of the
measured and predicted torque, a scenario file whose ``plant.model`` is the identified arm
(the rest as ``nominal``), with the shipped TDE gains' ``Mbar`` checked against its ``M(q)``,
and the bridge's link-estimate parameters.
"""

from __future__ import annotations

import datetime
import os
import shutil
import sys
import tempfile
from pathlib import Path

import yaml

from ..config import config_dir, controller_gains
from ..control import CONTROLLERS
from ..offline import excitation, identify
from ..offline.arm_model import ArmModel, tde_check
from ..offline.scenario import Scenario
from .observer import PLANT_STATUS, Observer, enable_nodes
from .processes import check_alive, ros_env, stall_args, start_node, stop_node

TARGETS = ("sim", "mit", "cia402", "arm")
# what the fit reads (the reference bounds the run), and no more: a recorder that falls behind drops messages
TOPICS = ["joint_states", "motor_states", "controller/reference", "diagnostics"]


def excite(target: str, record, bounds: excitation.Bounds, torque_limit, duration: float = 60.0, period: float = 10.0,
           harmonics: int = 10, seed: int = 0, controller_params=(), plant_params=(), feedback: str = "link",
           state_timeout: float = 0.05, priority: int = 0, rate_hz: float | str | None = None) -> dict:
    """Run the experiment on ``target`` (``sim``: sim_plant; ``mit`` / ``cia402``: emulated_arm
    with ``feedback``; ``arm``: the bridge already running) for ``duration`` s and record it in
    the new bag directory ``record``, the excitation's scenario file in it as ``excitation.yaml``.
    ``plant_params``: ``name:=value`` for sim_plant or emulated_arm (e.g. ``plant_file:=...``).
    ``priority``: SCHED_FIFO ``thread_priority`` and ``middleware_priority`` of the controller and
    the plant it starts (the recorder at a tenth of it, so it keeps up), 0: normal scheduling.
    ``rate_hz``: the controller's and the plant's or emulated bridge's rate (on ``arm`` the
    controller's; the bridge keeps its hardware file's), ``"auto"`` the highest that ``cfontsm
    check`` finds this computer holds now, as the demo's, None the config's.
    Returns a summary (``ok``, ``failures``, ``bag``, the design's figures)."""
    if target not in TARGETS:
        raise ValueError(f"--excite {target!r}: one of {list(TARGETS)}")
    if not duration >= 2 * period:
        raise ValueError(f"--duration {duration:g}: at least two periods of the excitation ({2 * period:g} s)")
    record = Path(record).resolve()
    if record.exists():
        raise ValueError(f"--record {record}: exists (a bag goes into a new directory)")
    exc = excitation.design(bounds, period, harmonics, seed=seed)
    print(f"excitation: {harmonics} harmonics of {1 / period:g} Hz, regressor condition number {exc.condition:.3g}; "
          f"peaks per joint: {_rounded(exc.peaks)}", file=sys.stderr)
    tmp = Path(tempfile.mkdtemp(prefix="cfontsm_excite_"))
    exc_file = tmp / "excitation.yaml"
    exc_file.write_text(yaml.safe_dump(excitation.scenario(exc, duration, torque_limit=torque_limit), sort_keys=False))
    ros_env()
    cfg = config_dir()
    kind = "tdc_pd"
    controller_files = [cfg / "controller.yaml", cfg / "identification.yaml", *controller_params]
    if rate_hz == "auto":
        from .check import auto_rate
        rate_hz, state_timeout = auto_rate(controller_files[1:], kind, state_timeout,
                                           target if target in ("mit", "cia402") else None)
    rate = [f"rate_hz:={float(rate_hz)}"] if rate_hz else []
    names, procs = [], []
    loop = [f"thread_priority:={priority}", f"middleware_priority:={priority}"] if priority else []
    plant_params = [*loop, *plant_params]
    if target == "sim":
        names.append("sim_plant")
        procs.append(start_node("sim_plant", [cfg / "sim_plant.yaml"], [f"command_timeout:={state_timeout}", *rate,
                                                                        *plant_params]))
    elif target in ("mit", "cia402"):
        names.append("emulated_arm")
        procs.append(start_node("emulated_arm", [cfg / f"hardware_{target}.yaml"], [
            f"feedback:={feedback}", *stall_args(state_timeout), *[f"bridge:{r}" for r in rate], *plant_params]))
    ctrl = [f"reference.file:={exc_file}", f"state_timeout:={state_timeout}", *rate,
            f"trajectory.max_velocity:={max(bounds.velocity)}", f"trajectory.max_acceleration:={max(bounds.acceleration)}",
            f"velocity_limit:={max(bounds.velocity)}", f"{kind}.torque_limit:={[float(x) for x in torque_limit]}", *loop]
    names.insert(0, "controller")
    procs.insert(0, start_node("controller", controller_files, ctrl))
    names.append("recorder")
    low = [f"thread_priority:={max(1, priority // 10)}", f"middleware_priority:={max(1, priority // 10)}"]
    procs.append(start_node("recorder", extra=[f"path:={record}", f"topics:=[{','.join(TOPICS)}]",
                                               *(low if priority else [])]))
    rec, diag = None, {}
    status = PLANT_STATUS["sim" if target == "sim" else "can"]
    try:
        rec = Observer(record=False)
        if not rec.spin_for(30.0, until=lambda: status in rec.diagnostics):
            check_alive(names, procs)
            raise RuntimeError(f"no diagnostics '{status}' within 30 s: is the {status.split(':')[0]} up?")
        # the recorder listens before the motion starts (it is the only subscriber of the reference)
        if not rec.spin_for(20.0, until=lambda: rec.node.count_subscribers("/controller/reference") > 0):
            check_alive(names, procs)
            raise RuntimeError("the recorder did not subscribe within 20 s")
        enable_nodes(rec, ["controller"] if target == "sim" else ["bridge", "controller"],
                     check=lambda: check_alive(names, procs), heard_by=status, started=target in ("mit", "cia402"))
        print(f"exciting for {duration:g} s (domain {os.environ['ROS_DOMAIN_ID']}), recording into {record}",
              file=sys.stderr)
        for k in range(int(duration)):
            rec.spin_for(1.0)
            d = rec.diagnostics.get("controller: loop", {})
            print(f"  {k + 1} / {duration:g} s: controller {d.get('mode', '?')}, {d.get('rate_hz', '?')} Hz"
                  + (f", {d['cause']}" if d.get("cause") else ""), file=sys.stderr, flush=True)
            if d.get("mode") == "fault":
                break
        rec.spin_for(duration - int(duration))
        rec.spin_for(1.5, until=lambda: "controller: loop" in rec.diagnostics)
        diag = dict(rec.diagnostics.get("controller: loop", {}))
    finally:  # the controller first: its last commands are zero torque
        codes = {name: stop_node(p) for name, p in zip(names, procs)}
        if rec is not None:
            rec.close()
        if record.is_dir():
            shutil.copy(exc_file, record / "excitation.yaml")
        shutil.rmtree(tmp, ignore_errors=True)
    failures = [] if diag.get("mode") == "running" else [f"controller ended in mode {diag.get('mode')}: {diag.get('cause')}"]
    failures += [f"{name} exited with {code}" for name, code in codes.items() if code != 0]
    for line in failures:
        print(f"FAILED: {line}", file=sys.stderr)
    if failures and record.is_dir():
        print(f"{record} holds the run up to there: cfontsm identify {record} fits what it has", file=sys.stderr)
    return dict(ok=not failures, failures=failures, bag=str(record), condition=exc.condition, peaks=exc.peaks,
                exit_codes=codes)


def _rounded(peaks: dict) -> dict:
    return {k: [round(x, 3) for x in v] for k, v in peaks.items()}


def fit(bag, out, plot_path=None, assumed_file=None, cutoff_hz: float = 5.0, torque_limit=(20.0, 10.0),
        name: str | None = None, command: str = "") -> identify.Identification:
    """Identify the arm from ``bag``; print the report and the Mbar checks; write the scenario
    file ``out`` (``plant.model``, and ``sensors.feedback: motor`` where the run's link angles
    were estimated from motor angles), the torque plot (default beside ``out``) and, where motor
    angles were recorded, ``<out>_link_estimate.yaml`` (the bridge's ``link_estimate.*``)."""
    from ..records.experiment import read_experiment

    out = Path(out)
    assumed = ArmModel.reference()
    if assumed_file:
        plant = Scenario.load(assumed_file).plant
        if not plant.get("model"):
            raise ValueError(f"--assume {assumed_file}: no plant.model in it")
        assumed = ArmModel.from_mapping(plant["model"])
    record, feedback = read_experiment(bag)
    if feedback == "estimated":
        print(f"{bag}: the joint states were estimated from motor angles (bridge feedback: motor): fitting the "
              "motor angles as a rigid arm", file=sys.stderr)
    r = identify.identify(record, assumed, cutoff_hz)
    text = identify.report(r)
    checks = mbar_checks(r.model)
    print(text)
    print("\n".join(checks))
    plot_path = Path(plot_path) if plot_path else out.with_name(out.stem + "_torques.png")
    print(f"plot: {identify.plot(r, plot_path)}")
    sc = yaml.safe_load((config_dir() / "scenarios" / "nominal.yaml").read_text())
    sc.update(name=name or out.stem, description=f"the arm identified from {Path(bag).name} "
                                                 f"({datetime.date.today().isoformat()}), nominal's reference")
    sc["plant"] = {"model": r.model.to_mapping(), "torque_limit": [float(x) for x in torque_limit],
                   "actuator": sc["plant"]["actuator"]}
    if feedback == "estimated":  # the arm runs on motor encoders: tune it so
        sc["sensors"].update(feedback="motor", tde_torque="effort")
    header = [f"# Made by: {command}" if command else "# Made by cfontsm identify"]
    header += [f"# {line}" for line in (text + "\n" + "\n".join(checks)).splitlines()]
    out.write_text("\n".join(header) + "\n" + yaml.safe_dump(sc, sort_keys=False, default_flow_style=None))
    Scenario.load(out)  # what it wrote reads back as a scenario
    print(f"wrote {out}")
    if r.drive is not None:
        bridge = out.with_name(out.stem + "_link_estimate.yaml")
        c = r.model.cable
        params = {k: [float(f"{x:.6g}") for x in getattr(c, k)] for k in ("J", "Dm", "Ks", "Ds")}
        bridge.write_text(f"# The identified drive and cable of {out.name}, for the bridge's link-angle estimate on motor\n"
                          "# encoders (feedback: motor): a second --params-file of the bridge.\n"
                          + yaml.safe_dump({"bridge": {"ros__parameters": {"link_estimate": params}}},
                                           default_flow_style=None))
        print(f"wrote {bridge}")
    return r


def mbar_checks(model: ArmModel) -> list[str]:
    """One line per TDE controller: its shipped ``Mbar`` against the model's ``M(q) + J``."""
    lines = []
    for kind, cls in CONTROLLERS.items():
        if "mbar" not in {g.name for g in cls.GAINS}:
            continue
        mbar = controller_gains(kind)["mbar"]
        c = tde_check(model.arm, model.cable, mbar)
        lines.append(f"Mbar of the shipped {kind} gains {[round(x, 5) for x in mbar]}: max ||I - (M(q) + J)^-1 Mbar|| = "
                     f"{c['norm_max']:.3f} at q2 = {c['q2_at']:.2f} rad ({'ok, < 1' if c['ok'] else 'NOT < 1'}); "
                     f"0 < Mbar < 2 min (M + J)_ii = {[round(x, 4) for x in c['upper']]}")
    return lines
