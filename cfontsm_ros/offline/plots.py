"""PNG plots of runs and of a comparison, as a control engineer reads them: one panel per
joint, linear axes, errors over the scored window with the RMSE in the legend, the excluded
start shaded, a fault marked.

Figures are drawn with matplotlib's object API (``Figure``, no pyplot), so importing this
module leaves the importer's matplotlib backend alone.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

MRAD = 1e3


def _save(fig: Figure, path: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    return path


def _window_of(run, window):
    return (float(run.t[0]), float(run.t[-1])) if window is None else window


def _marks(ax, window, t_end: float, fault: tuple | None) -> None:
    """Shade what the score leaves out; a red line where the run faulted."""
    lo, hi = window
    if lo > 0:
        ax.axvspan(0.0, lo, color="0.85", zorder=0, label="not scored")
    if hi < t_end:
        ax.axvspan(hi, t_end, color="0.85", zorder=0)
    if fault is not None:
        ax.axvline(fault[0], color="red", lw=1.2, label=f"fault: {fault[1][:60]}")


def plot_runs(out_dir: Path, title: str, runs: dict, window=None, fault=None, reference: bool = True) -> list[Path]:
    """Plots of {name: Run} (one or several controllers on one scenario), one panel per joint:

    - ``tracking.png``: the reference and the run's joint angle (rad); of several runs, the
      reference alone (their angles are indistinguishable from it at this scale);
    - ``errors.png``: ``e = q_d - q`` (mrad), the y range that of the scored ``window``
      (s, default the whole run), each run's RMSE over it in the legend;
    - ``torques.png``: the commanded torque (N m).

    ``fault``: ``(t, cause)`` marks where a run faulted. Without ``reference`` (runs with no
    ``q_d``): ``positions.png`` and ``torques.png``.
    """
    out_dir.mkdir(parents=True, exist_ok=True)
    first = next(iter(runs.values()))
    window = _window_of(first, window)
    t_end = max(float(r.t[-1]) for r in runs.values() if len(r.t))
    n = first.q.shape[1]
    paths = []
    figures = ("tracking", "errors", "torques") if reference else ("positions", "torques")
    for what in figures:
        fig = Figure(figsize=(10, 2.6 * n + 0.6))
        axes = fig.subplots(n, 1, sharex=True, squeeze=False)[:, 0]
        for j, ax in enumerate(axes):
            if what == "tracking":
                ax.plot(first.t, first.q_d[:, j], "k--", lw=1.6, label="reference q_d")
            scored = []
            for name, run in runs.items():
                if what == "tracking" and len(runs) > 1:
                    break  # several runs' q lie on the reference at this scale: errors.png tells them apart
                sel = (run.t >= window[0]) & (run.t <= window[1])
                if what == "errors":
                    e = MRAD * run.error()[:, j]
                    rmse = float(np.sqrt(np.mean(e[sel] ** 2))) if sel.any() else float("nan")
                    ax.plot(run.t, e, lw=0.8, label=f"{name}: RMSE {rmse:.3g} mrad")
                    scored.append(np.abs(e[sel]))
                else:
                    y = run.tau[:, j] if what == "torques" else run.q[:, j]
                    ax.plot(run.t, y, lw=0.8, label=name if what != "tracking" else f"{name} q")
            if what == "errors":
                peak = max((float(x.max()) for x in scored if x.size and np.isfinite(x).all()), default=0.0)
                if peak > 0:  # the scored window's range: the start-up transient may go off the panel
                    ax.set_ylim(-1.15 * peak, 1.15 * peak)
            _marks(ax, window, t_end, fault)
            ax.set_ylabel({"tracking": f"q{j + 1} (rad)", "positions": f"q{j + 1} (rad)",
                           "errors": f"e{j + 1} (mrad)", "torques": f"tau{j + 1} (N m)"}[what])
            ax.grid(alpha=0.3)
            ax.legend(fontsize=8, loc="upper right", ncol=1 if len(runs) < 3 else 2)
        axes[-1].set_xlabel("t (s)")
        fig.suptitle(f"{title}: {what}" + (f" (scored {window[0]:g}-{window[1]:g} s)" if what == "errors" else ""))
        paths.append(_save(fig, out_dir / f"{what}.png"))
    return paths


def plot_summary(path: Path, result: dict) -> Path:
    """Grouped bars of the RMSE (mrad) per scenario and controller, one panel per joint, linear
    axes; a diverged run's bar is hatched and labelled, the axis scaled to the others."""
    scenarios = list(result["scenarios"])
    kinds = list(dict.fromkeys(k for s in result["scenarios"].values() for k in s["controllers"]))
    n = len(next(iter(next(iter(result["scenarios"].values()))["controllers"].values()))["rmse"])
    fig = Figure(figsize=(max(8, 1.8 * len(scenarios)), 3.2 * n + 0.6))
    axes = fig.subplots(n, 1, squeeze=False)[:, 0]
    width = 0.8 / max(1, len(kinds))
    x = np.arange(len(scenarios))
    for j, ax in enumerate(axes):
        top = 0.0
        for i, kind in enumerate(kinds):
            ms = [result["scenarios"][s]["controllers"].get(kind) for s in scenarios]
            vals = np.array([MRAD * m["rmse"][j] if m else np.nan for m in ms])
            diverged = np.array([bool(m and m["diverged"]) for m in ms])
            ok = np.isfinite(vals) & ~diverged
            top = max(top, float(vals[ok].max()) if ok.any() else 0.0)
            bars = ax.bar(x + i * width, np.where(diverged, np.nan, vals), width, label=kind)
            for k in np.flatnonzero(diverged):
                ax.text(x[k] + i * width, 0.0, "diverged", rotation=90, ha="center", va="bottom", fontsize=7,
                        color=bars.patches[0].get_facecolor())
        ax.set_ylim(0.0, 1.15 * top if top > 0 else 1.0)
        ax.set_xticks(x + 0.4 - width / 2, scenarios, rotation=15)
        ax.set_ylabel(f"RMSE joint {j + 1} (mrad)")
        ax.grid(axis="y", alpha=0.3)
        ax.legend(fontsize=8, ncol=min(len(kinds), 5))
    fig.suptitle("RMSE over each scenario's metrics window, per joint")
    return _save(fig, path)


def plot_family(path: Path, result: dict) -> Path:
    """A box per controller of the per-plant RMSE (mrad, log axis) over a family, every plant a
    dot; diverged runs are counted under the box, not drawn."""
    kinds = list(result["controllers"])
    fig = Figure(figsize=(1.6 * len(kinds) + 2, 4.2))
    ax = fig.subplots()
    data = []
    for kind in kinds:
        r = np.array([np.inf if m["diverged"] else np.mean(m["rmse"]) for m in result["controllers"][kind]["plants"]])
        data.append(MRAD * r[np.isfinite(r)])
    ax.boxplot(data, whis=(0, 100), widths=0.5)
    rng = np.random.default_rng(0)
    for i, d in enumerate(data, 1):
        ax.plot(i + rng.uniform(-0.12, 0.12, d.size), d, ".", color="0.35", ms=4)
    labels = [f"{k}\n({result['controllers'][k]['summary']['diverged']} diverged)"
              if result["controllers"][k]["summary"]["diverged"] else k for k in kinds]
    ax.set_xticks(range(1, len(kinds) + 1), labels)
    ax.set_yscale("log")
    ax.set_ylabel("RMSE per plant, mean of joints (mrad)")
    ax.grid(axis="y", alpha=0.3, which="both")
    ax.set_title(f"family {result['name']}: {len(result['plants'])} plants (whiskers: best and worst)")
    return _save(fig, path)
