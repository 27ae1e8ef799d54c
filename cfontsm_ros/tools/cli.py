"""``cfontsm``: the package's command line (``demo`` runs ROS 2 nodes; the rest is offline).

    cfontsm check [--rate HZ] [--state-timeout S] [--can mit|cia402] [--json F]
    cfontsm demo [--duration 20] [--json F] [--emulate mit|cia402] [--record DIR]
    cfontsm plot BAG [--out DIR]
    cfontsm compare --scenario nominal [--scenario FILE ...] [--family test ...] [--controllers a,b] --out DIR [--json F]
    cfontsm tune --controller NAME (--scenario FILE ... | --family train) --budget N --seed S --out FILE
    cfontsm identify --excite sim|mit|cia402|arm --record BAG [--duration 60] [bounds]
    cfontsm identify BAG --out my_arm.yaml
"""

from __future__ import annotations

import argparse
import json
import os
import shlex
import sys
from pathlib import Path

import yaml

from ..config import load_parameters
from ..control import CONTROLLERS, ControlError
from ..offline.family import Family
from ..offline.scenario import Scenario


def _kinds(text):
    if not text:
        return None
    kinds = text.split(",")
    for kind in kinds:
        if kind not in CONTROLLERS:
            raise ValueError(f"unknown controller '{kind}'; expected some of {','.join(CONTROLLERS)}")
    return kinds


def _rate(text: str) -> float:
    """A ``--rate`` in Hz: finite and > 0 (0 would read as "not given")."""
    try:
        hz = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}' is not a rate in Hz") from None
    if not 0.0 < hz < float("inf"):
        raise argparse.ArgumentTypeError(f"{text} Hz: a rate must be finite and > 0")
    return hz


def _rate_or_auto(text: str):
    return text if text == "auto" else _rate(text)


def _yaml(path, load):
    """``load(path)``, a YAML syntax error in the file as one line naming it and where."""
    try:
        return load(path)
    except yaml.YAMLError as exc:
        mark, context = getattr(exc, "problem_mark", None), getattr(exc, "context", None)
        where = f"line {mark.line + 1}, column {mark.column + 1}: " if mark else ""
        what = getattr(exc, "problem", None) or " ".join(str(exc).split())
        raise ValueError(f"{path}: {where}{what}{f' ({context})' if context else ''}") from None


def _inputs(args) -> list[Scenario]:
    """The scenarios, with each ``--gains`` file read once to find its errors before any run."""
    for f in args.gains:
        _yaml(f, lambda path: load_parameters(path, "controller"))
    scenarios = [_yaml(s, Scenario.load) for s in args.scenario or ()]
    return [sc.at_rate(args.rate) for sc in scenarios] if args.rate else scenarios


def _families(args) -> list[Family]:
    families = [_yaml(f, Family.load) for f in args.family or ()]
    for f in families if args.rate else ():
        f.base = f.base.at_rate(args.rate)  # every plant at that rate; delays in periods stay periods
    return families


def _writable(option: str, path, directory: bool = False) -> None:
    """Fail before the computing, not after, if ``path`` cannot be written: a file needs a
    writable directory to go in; a directory (made with its parents when written) a writable
    nearest existing ancestor."""
    if not path:  # none, or (demo --out "") no plots
        return
    d = Path(path).absolute()
    if directory:
        while not d.exists():
            d = d.parent
    elif d.is_dir():
        raise ValueError(f"{option} {path}: is a directory")
    else:
        d = d.parent
        if not d.exists():
            raise ValueError(f"{option} {path}: no directory {d}")
    if not d.is_dir():
        raise ValueError(f"{option} {path}: {d} is not a directory")
    if not os.access(d, os.W_OK | os.X_OK):
        raise ValueError(f"{option} {path}: {d} is not writable")


def _out_dir(path) -> None:
    """``--out``, checked and made now (it would be anyway), so ``--json`` may go in it."""
    _writable("--out", path, directory=True)
    if path:
        Path(path).mkdir(parents=True, exist_ok=True)


def _compare(args) -> int:
    from ..offline.compare import compare, compare_family

    scenarios, families = _inputs(args), _families(args)
    if not (scenarios or families):
        raise ValueError("give at least one --scenario or --family")
    _out_dir(args.out)
    _writable("--json", args.json)
    kinds = _kinds(args.controllers)
    result = compare(scenarios, kinds, args.gains, args.out) if scenarios else {}
    if families:
        result["families"] = {f.name: compare_family(f, kinds, args.gains, args.out, args.workers) for f in families}
    if args.json:
        Path(args.json).write_text(json.dumps(result, indent=2))
    return 0


def gains_file(r: dict, command: str, where: str, unit: str = "scenario", tde_torque: str | None = None) -> str:
    """The parameter file ``cfontsm tune`` writes for its result ``r``: a header saying the
    command, what it was tuned on and how, then every gain; with ``tde_torque``, the node's
    parameter of that name as the scenarios had it (the gains hold only with it)."""
    m, kind = r["metrics"], r["kind"]
    header = [
        f"# Gains of the {kind} controller (ROS 2 parameter file; --params-file).",
        f"# Made by: {command}",
        f"# Tuned on {where} by {r['optimizer']} with seed {r['seed']} and"
        f" {r['runs']} evaluations: objective {r['start_score']:.4g} at the start -> {r['score']:.4g};",
        f"# worst {unit}: RMSE {[round(x, 7) for x in m['rmse']]} rad, chattering"
        f" {[round(x, 3) for x in m['chattering']]} N m, saturated {m['time_saturated']} s.",
    ]
    gains = {k: [float(f"{x:.6g}") for x in v] for k, v in r["gains"].items()}
    body = {"controller": {"ros__parameters": {**({"tde_torque": tde_torque} if tde_torque else {}), kind: gains}}}
    return "\n".join(header) + "\n" + yaml.safe_dump(body, sort_keys=False, default_flow_style=None)


def _tune(args) -> int:
    from ..offline.tune import tune

    _kinds(args.controller)
    scenarios, families = _inputs(args), _families(args)
    if bool(scenarios) == bool(families) or len(families) > 1:
        raise ValueError("give one or more --scenario, or one --family")
    _writable("--out", args.out)
    _writable("--json", args.json)
    on = families[0].scenarios() if families else scenarios
    tde = {"effort" if s.tde_effort else "command" for s in on}
    if len(tde) > 1:  # one gain file, one tde_torque for the node
        raise ValueError("the scenarios differ in sensors.tde_torque: tune on scenarios of one kind")
    r = tune(args.controller, on, args.budget, args.seed, args.gains, optimizer=args.optimizer,
             family=bool(families), workers=args.workers)
    command = "cfontsm " + " ".join(shlex.quote(a) for a in args.argv)
    where = (f"family {families[0].name} ({families[0].plants} plants, mean + worst 20 %)" if families
             else f"{', '.join(s.name for s in scenarios)} (worst of them)")
    Path(args.out).write_text(gains_file(r, command, where, "plant" if families else "scenario", tde.pop()))
    if args.json:
        Path(args.json).write_text(json.dumps({k: v for k, v in r.items() if k != "metrics"}, indent=2))
    if r["improved"]:
        print(f"{args.controller}: objective {r['start_score']:.4g} -> {r['score']:.4g}; wrote {args.out}")
    else:
        print(f"{args.controller}: found nothing better than the starting gains (objective {r['start_score']:.4g}) in "
              f"{r['runs']} evaluations; wrote them unchanged to {args.out}")
    return 0


def _demo(args) -> int:
    from .demo import demo
    from .observer import stop_on_signals

    if args.domain_id is not None:  # else ros_env() takes one of its own, never this shell's
        os.environ["CFONTSM_DOMAIN_ID"] = str(args.domain_id)
    _out_dir(args.out)
    _writable("--json", args.json)
    if args.record and Path(args.record).exists():
        raise ValueError(f"--record {args.record}: exists (a bag goes into a new directory)")
    _writable("--record", args.record, directory=True)
    with stop_on_signals():  # Ctrl-C or SIGTERM: the nodes are stopped, then "interrupted"
        s = demo(args.duration, args.json, args.out, args.params, args.controller, args.state_timeout, args.emulate,
                 args.feedback, rate_hz=args.rate, record=args.record)
    return 0 if s["ok"] else 1


def _check(args) -> int:
    from .check import run
    _writable("--json", args.json)
    for f in args.params:
        _yaml(f, lambda path: load_parameters(path, "controller"))
    return run(args)


def _identify(args) -> int:
    from . import identify
    from .observer import stop_on_signals

    torque = tuple(args.torque_limit)
    if args.excite:
        if args.bag:
            raise ValueError(f"--excite records a new bag (--record); {args.bag} is one to fit: one or the other")
        if not args.record:
            raise ValueError("--excite needs --record DIR, the bag to write")
        _writable("--record", args.record, directory=True)
        from ..offline.excitation import Bounds
        bounds = Bounds(tuple(args.lower), tuple(args.upper), tuple(args.max_velocity), tuple(args.max_acceleration))
        if args.domain_id is not None:
            os.environ["CFONTSM_DOMAIN_ID"] = str(args.domain_id)
        with stop_on_signals():
            s = identify.excite(args.excite, args.record, bounds, torque, args.duration, args.period, args.harmonics,
                                args.seed, args.params, args.plant_param, args.feedback, args.state_timeout,
                                args.priority, args.rate)
        if s["ok"]:
            print(f"recorded {s['bag']}; next: cfontsm identify {shlex.quote(s['bag'])} --out my_arm.yaml")
        return 0 if s["ok"] else 1
    if not args.bag or not args.out:
        raise ValueError("give a bag to fit and --out FILE (the scenario to write), or --excite to record one")
    _writable("--out", args.out)
    identify.fit(args.bag, args.out, args.plot, args.assume, args.cutoff_hz, torque, args.name,
                 "cfontsm " + " ".join(shlex.quote(a) for a in args.argv))
    return 0


def _plot(args) -> int:
    from ..records.bag_reader import plot_bag

    for path in plot_bag(args.bag, args.out):
        print(path)
    return 0


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="cfontsm", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="command", required=True)
    d = sub.add_parser("demo", help="sim_plant + controller over ROS 2 on loopback, measured")
    d.add_argument("--duration", type=float, default=20.0, help="s (default 20)")
    d.add_argument("--controller", choices=list(CONTROLLERS), help="controller_type (default: config)")
    d.add_argument("--params", action="append", default=[], help="extra controller parameter file")
    d.add_argument("--out", default="demo_out", help="directory for the plots (default demo_out)")
    d.add_argument("--state-timeout", type=float, default=0.05,
                   help="controller state_timeout, s (default 0.05: a shared VM can stall a process"
                        " for 20 ms; on the arm keep the node's 0.02)")
    d.add_argument("--json", help="write the summary to this JSON file")
    d.add_argument("--emulate", choices=["mit", "cia402"],
                   help="instead of sim_plant: emulated_arm (bridge + drive_emulator of this protocol on a"
                        " virtual CAN bus)")
    d.add_argument("--feedback", choices=["link", "motor", "both"], default="link",
                   help="with --emulate: the drives' encoders see the link (dual loop, default), the motor (the"
                        " bridge estimates the link angle; the controller takes the motor-feedback gains of its rate"
                        " band: config/gains/500hz/motor_feedback.yaml at 500 Hz, config/motor_feedback.yaml else)"
                        " or both (cia402: a link encoder beside the motor's)")
    d.add_argument("--rate", default="auto", type=_rate_or_auto,
                   help="controller (and plant or bridge) rate, Hz; auto (default): the highest of the config's and"
                        " 500 and 250 Hz that cfontsm check finds this computer holds now")
    d.add_argument("--record", help="write the run's topics to this rosbag2 (MCAP) directory")
    d.add_argument("--domain-id", type=int, choices=range(102), metavar="0-101",
                   help="ROS_DOMAIN_ID of the run (default: a random one, never this shell's)")
    d.set_defaults(func=_demo)
    k = sub.add_parser("check", help="whether this computer holds the configured loop (a few seconds); exit 1 if not")
    k.add_argument("--rate", type=_rate, help="rate_hz to check (default: config/controller.yaml's)")
    k.add_argument("--state-timeout", type=float, help="state_timeout to check, s (default: the config's)")
    k.add_argument("--controller", choices=list(CONTROLLERS), help="controller_type (default: the config's)")
    k.add_argument("--params", action="append", default=[], help="controller parameter file over the config")
    k.add_argument("--seconds", type=float, default=3.0, help="measured per rate tried (default 3)")
    k.add_argument("--can", choices=["mit", "cia402"], help="also the bridge's cycle with emulated drives")
    k.add_argument("--json", help="write the figures and verdicts to this JSON file")
    k.set_defaults(func=_check)
    b = sub.add_parser("plot", help="tracking, error and torque plots from a recorded bag (without a"
                                    " /controller/reference, as in a plant's: positions and torques)")
    b.add_argument("bag", help="rosbag2 directory (cfontsm demo --record, or a node's record parameter; its"
                               " topics under any one namespace)")
    b.add_argument("--out", default="plots", help="directory for the plots (default plots)")
    b.set_defaults(func=_plot)
    c = sub.add_parser("compare", help="every controller on every scenario: table, CSV, plots")
    c.add_argument("--scenario", action="append",
                   help="scenario YAML, or the name of a shipped one (repeat for more)")
    c.add_argument("--family", action="append",
                   help="family YAML, or the name of a shipped one (train, test): every plant, with median / p90 /"
                        " worst RMSE, wins and paired bootstrap intervals (repeat for more)")
    c.add_argument("--workers", type=int, help="processes for the family runs (default: one per core)")
    c.add_argument("--controllers", help=f"comma-separated subset of {','.join(CONTROLLERS)}")
    c.add_argument("--gains", action="append", default=[],
                   help="parameter file with gains (repeatable); the order: the shipped gains, a scenario's"
                        " controllers: overrides, these files (the last wins), as cfontsm tune's searched gains")
    c.add_argument("--rate", type=_rate, help="run every scenario at this control rate, Hz (its gains: that rate"
                                              " band's shipped ones)")
    c.add_argument("--out", help="directory for CSV time series and PNG plots")
    c.add_argument("--json", help="write the metrics to this JSON file")
    c.set_defaults(func=_compare)
    t = sub.add_parser("tune", help="search one controller's gains (same method for all)")
    t.add_argument("--controller", required=True, choices=list(CONTROLLERS))
    t.add_argument("--scenario", action="append",
                   help="scenario YAML or shipped name; repeat to tune for the worst of several")
    t.add_argument("--family", action="append",
                   help="family YAML or shipped name (train): tune for the mean plus the worst 20 %% of its plants")
    t.add_argument("--optimizer", choices=["sobol-nm", "cma"], default="sobol-nm",
                   help="sobol-nm (default): Sobol design then Nelder-Mead; cma: CMA-ES (needs pip install cma)")
    t.add_argument("--workers", type=int, help="processes for the runs (default: one per core)")
    t.add_argument("--json", help="write the search (every evaluation's score, the best's per-run metrics) here")
    t.add_argument("--budget", type=int, default=120,
                   help="evaluations, each one run per scenario (default 120)")
    t.add_argument("--seed", type=int, default=1)
    t.add_argument("--rate", type=_rate, help="tune at this control rate, Hz (every scenario's period 1 / rate)")
    t.add_argument("--gains", action="append", default=[],
                   help="start from these gains (over the shipped ones); the order of a run's gains as in"
                        " compare: the shipped gains, a scenario's controllers: overrides, these files, the"
                        " searched gains")
    t.add_argument("--out", required=True, help="gains YAML to write")
    t.set_defaults(func=_tune)
    i = sub.add_parser("identify", help="identification: the excitation experiment (--excite), or the fit of a"
                                        " recorded one (BAG)")
    i.add_argument("bag", nargs="?", help="bag of an experiment (cfontsm identify --excite) to fit the model from")
    i.add_argument("--out", help="with BAG: the scenario file to write, plant.model the identified arm")
    i.add_argument("--plot", help="with BAG: the torque plot (default: beside --out, <name>_torques.png)")
    i.add_argument("--assume", help="with BAG: a scenario file whose plant.model gives what the run cannot tell"
                                    " (without motor angles J1, Dm, Ks, Ds; default: our reference arm's)")
    i.add_argument("--cutoff-hz", type=float, default=5.0, help="the fit's zero-phase low-pass, Hz (default 5)")
    i.add_argument("--name", help="with BAG: the scenario's name (default: --out's stem)")
    i.add_argument("--excite", choices=["sim", "mit", "cia402", "arm"],
                   help="run the experiment: on sim_plant, on emulated_arm (mit, cia402), or on the arm through"
                        " the bridge already running (arm)")
    i.add_argument("--record", help="with --excite: the new bag directory to record into")
    i.add_argument("--duration", type=float, default=60.0, help="s of excitation (default 60)")
    i.add_argument("--period", type=float, default=10.0, help="s, the excitation's period (default 10)")
    i.add_argument("--harmonics", type=int, default=10, help="harmonics of 1 / period (default 10)")
    i.add_argument("--seed", type=int, default=0, help="the design's random seed")
    two = dict(nargs=2, type=float, metavar=("JOINT1", "JOINT2"))
    i.add_argument("--lower", default=[-2.4, -1.2], help="rad, the excitation's box (default -2.4 -1.2)", **two)
    i.add_argument("--upper", default=[-0.7, 1.2], help="rad (default -0.7 1.2)", **two)
    i.add_argument("--max-velocity", default=[2.5, 3.0], help="rad/s (default 2.5 3.0)", **two)
    i.add_argument("--max-acceleration", default=[15.0, 20.0], help="rad/s^2 (default 15 20)", **two)
    i.add_argument("--torque-limit", default=[20.0, 10.0], help="N m: the controller's clamp, and the scenario's"
                                                                " (default 20 10)", **two)
    i.add_argument("--params", action="append", default=[], help="with --excite: extra controller parameter file")
    i.add_argument("--plant-param", action="append", default=[], metavar="NAME:=VALUE",
                   help="with --excite sim|mit|cia402: a parameter of sim_plant or emulated_arm (repeatable),"
                        " e.g. plant_file:=truth.yaml")
    i.add_argument("--feedback", choices=["link", "motor", "both"], default="link",
                   help="with --excite mit|cia402: what the emulated drives' encoders see (both: cia402 only, a link"
                        " encoder beside the motor's, so the cable is identified too)")
    i.add_argument("--state-timeout", type=float, default=0.05, help="s, as cfontsm demo's (default 0.05)")
    i.add_argument("--priority", type=int, default=0, choices=range(100), metavar="0-99",
                   help="with --excite: SCHED_FIFO priority of the controller's and the plant's loops (their"
                        " thread_priority and middleware_priority; the recorder a tenth of it); 0: normal")
    i.add_argument("--rate", default="auto", type=_rate_or_auto,
                   help="with --excite: the controller's (and sim_plant's or the emulated bridge's) rate, Hz; auto"
                        " (default): as cfontsm demo's, the highest of the config's and 500 and 250 Hz that cfontsm"
                        " check finds this computer holds now")
    i.add_argument("--domain-id", type=int, choices=range(102), metavar="0-101",
                   help="ROS_DOMAIN_ID of the run (default: a random one, never this shell's)")
    i.set_defaults(func=_identify)
    argv = sys.argv[1:] if argv is None else list(argv)
    args = p.parse_args(argv)
    args.argv = argv
    try:
        return args.func(args)
    except KeyboardInterrupt:
        print(f"cfontsm {args.command}: interrupted", file=sys.stderr)
        return 130
    except (ControlError, ValueError, KeyError, OSError, RuntimeError) as exc:
        print(f"cfontsm {args.command}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
