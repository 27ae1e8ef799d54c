"""The offline comparison: every controller on every scenario or family, tables, CSV, plots, JSON."""

from __future__ import annotations

import csv
import sys
import time
from pathlib import Path

import numpy as np

from ..control import CONTROLLERS
from . import paired
from .family import Family
from .lockstep import evaluate
from .scenario import Scenario, run_one
from .sim import Run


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


def compare_family(family: Family, kinds: list[str] | None, gain_files=(), out_dir=None, workers=None,
                   reference: str = "cfontsm") -> dict:
    """Every controller on every plant of ``family`` (the same plants and noise seeds for each):
    per controller the median, p90 and worst per-plant RMSE and its wins, and each controller's
    paired differences from ``reference`` (:mod:`.paired`); a table on stdout, a box plot
    ``<out_dir>/<family>_rmse.png``. Returns the JSON-ready result with every per-plant figure."""
    kinds = kinds or list(CONTROLLERS)
    scenarios = family.scenarios()
    result = {"name": family.name, "description": family.description, "seed": family.seed,
              "ranges": family.ranges, "metrics_window": list(family.base.metrics_window),
              "plants": [{"name": sc.name, "seed": family.seed + i, "draws": family.draws(i)}
                         for i, sc in enumerate(scenarios)],
              "controllers": {}}
    rmse = {}
    for kind in kinds:
        t0 = time.perf_counter()
        ms = evaluate(kind, [{}], scenarios, gain_files, workers)[0]
        print(f"{family.name} / {kind}: {len(ms)} plants in {time.perf_counter() - t0:.1f} s", file=sys.stderr, flush=True)
        rmse[kind] = paired.plant_rmse(ms)
        result["controllers"][kind] = {"summary": paired.summary(rmse[kind]), "plants": ms}
    for kind, n in paired.wins(rmse).items():
        result["controllers"][kind]["wins"] = n
    ref = reference if reference in rmse else kinds[0]
    result["paired"] = {"reference": ref, "against": {k: paired.paired(rmse[ref], rmse[k]) for k in kinds if k != ref}}
    print(family_table(result))
    if out_dir is not None:
        from .plots import plot_family
        plot_family(Path(out_dir) / f"{family.name}_rmse.png", result)
    return result


def family_table(result: dict) -> str:
    """The family's summary and paired differences as text tables (mrad)."""
    n = len(result["plants"])
    lines = [f"\nfamily {result['name']}: {result['description']} ({n} plants, per-plant RMSE = mean of the"
             f" joints over {result['metrics_window']} s)",
             f"{'controller':<18} {'median':>8} {'p90':>8} {'worst':>8} {'mean':>8} {'wins':>5} {'diverged':>8}",
             f"{'':<18} {'mrad':>8} {'mrad':>8} {'mrad':>8} {'mrad':>8}"]
    for kind, c in result["controllers"].items():
        s = c["summary"]
        lines.append(f"{kind:<18} {1e3 * s['median']:>8.3f} {1e3 * s['p90']:>8.3f} {1e3 * s['worst']:>8.3f}"
                     f" {1e3 * s['mean']:>8.3f} {c['wins']:>5} {s['diverged']:>8}")
    p = result["paired"]
    lines.append(f"\n{p['reference']} minus each (mrad; negative: {p['reference']} lower), paired bootstrap 95 % CI"
                 " (* the CI excludes zero):")
    for kind, d in p["against"].items():
        cells = [f"{name} {1e3 * d[name]['difference']:+.3f} [{1e3 * d[name]['ci'][0]:+.3f}, {1e3 * d[name]['ci'][1]:+.3f}]"
                 f"{'*' if d[name]['excludes_zero'] else ' '}" for name in ("median", "worst", "mean")]
        lines.append(f"  vs {kind:<18} " + "  ".join(cells))
    return "\n".join(lines)
