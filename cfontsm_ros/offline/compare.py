"""The offline comparison: every controller on every scenario, tables, CSV, plots, JSON."""

from __future__ import annotations

import csv
import sys
import time
from pathlib import Path

import numpy as np

from ..control import CONTROLLERS
from .metrics import metrics
from .scenario import Scenario
from .sim import Run, simulate


def run_one(scenario: Scenario, kind: str, gain_files=(), gains=None, label="") -> tuple[Run, dict]:
    ctrl = scenario.controller(kind, gain_files, gains)
    plant = scenario.make_plant()
    run = simulate(ctrl, plant, scenario.make_reference(), scenario.duration,
                   scenario.dt, encoder=scenario.make_encoder(), actuator=scenario.make_actuator(),
                   label=label, feedback=scenario.make_feedback(plant), tde_effort=scenario.tde_effort)
    return run, metrics(run, scenario.metrics_window, scenario.dt)


def write_csv(path: Path, run: Run) -> None:
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["t", "q_d1", "q_d2", "q1", "q2", "tau1", "tau2", "s1", "s2"])
        rows = np.column_stack([run.t, run.q_d, run.q, run.tau, run.s])
        w.writerows(np.round(rows, 9).tolist())


def compare(scenarios: list[Scenario], kinds: list[str] | None, gain_files=(), out_dir=None) -> dict:
    """Run the matrix; print a table per scenario; write CSV and plots under ``out_dir``."""
    named = {}
    for sc in scenarios:  # results, CSV and plots are by name: one would replace the other
        if sc.name in named:
            raise ValueError(f"two scenarios named {sc.name!r}: {named[sc.name].path} and {sc.path}")
        named[sc.name] = sc
    result = {"scenarios": {}}
    todo = [(sc, k) for sc in scenarios for k in (kinds or list(sc.controllers or CONTROLLERS))]
    runs = {}
    for i, (sc, kind) in enumerate(todo, 1):
        t0 = time.perf_counter()
        run, m = run_one(sc, kind, gain_files, label=f"{sc.name}/{kind}")
        print(f"[{i}/{len(todo)}] {sc.name} / {kind}: {time.perf_counter() - t0:.1f} s"
              f"{' DIVERGED: ' + run.reason if run.diverged else ''}", file=sys.stderr, flush=True)
        entry = result["scenarios"].setdefault(
            sc.name, {"description": sc.description, "metrics_window": list(sc.metrics_window),
                      "controllers": {}})
        entry["controllers"][kind] = m
        runs.setdefault(sc.name, {})[kind] = run
        if out_dir is not None:
            d = Path(out_dir) / sc.name
            d.mkdir(parents=True, exist_ok=True)
            write_csv(d / f"{kind}.csv", run)
    for name, entry in result["scenarios"].items():
        print(table(name, entry))
    if out_dir is not None:
        from .plots import plot_runs, plot_summary
        for name, by_kind in runs.items():
            plot_runs(Path(out_dir) / name, name, by_kind, window=named[name].metrics_window)
        plot_summary(Path(out_dir) / "rmse.png", result)
    return result


def table(name: str, entry: dict) -> str:
    """One scenario's metrics as a text table (errors in mrad, the unit they live in)."""
    lines = [f"\n{name}: {entry['description']} (metrics over {entry['metrics_window']} s)",
             f"{'controller':<18} {'RMSE q1':>8} {'RMSE q2':>8} {'max|e|':>8} {'ITAE':>8}"
             f" {'RMS tau':>8} {'chatter':>8} {'sat s':>6}",
             f"{'':<18} {'mrad':>8} {'mrad':>8} {'mrad':>8} {'mrad s2':>8} {'N m':>8}"
             f" {'N m':>8} {'':>6}",
             "(max|e|, RMS tau, chatter: the larger joint; ITAE, sat s: both joints summed; "
             "* lowest mean RMSE)"]
    best = min((np.mean(m["rmse"]) for m in entry["controllers"].values() if not m["diverged"]),
               default=np.nan)
    for kind, m in entry["controllers"].items():
        mark = " *" if np.mean(m["rmse"]) == best else ""
        div = "  DIVERGED (metrics before it)" if m["diverged"] else ""
        lines.append(
            f"{kind:<18} {1e3 * m['rmse'][0]:>8.3f} {1e3 * m['rmse'][1]:>8.3f}"
            f" {1e3 * max(m['max_abs_error']):>8.3f} {1e3 * sum(m['itae']):>8.2f}"
            f" {max(m['rms_torque']):>8.3f} {max(m['chattering']):>8.3f}"
            f" {sum(m['time_saturated']):>6.2f}{mark}{div}")
    return "\n".join(lines)
