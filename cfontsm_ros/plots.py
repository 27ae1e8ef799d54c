"""PNG plots of runs (tracking, errors, torques) and of a comparison (RMSE bars)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def plot_runs(out_dir: Path, title: str, runs: dict, reference: bool = True) -> list[Path]:
    """``tracking.png``, ``errors.png`` and ``torques.png`` for {controller: Run}; without
    ``reference`` (runs with no ``q_d``), ``positions.png`` and ``torques.png``."""
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = []
    figures = (("tracking", "q (rad)"), ("errors", "e = q_d - q (mrad)")) if reference else (("positions", "q (rad)"),)
    for what, ylabel in (*figures, ("torques", "tau_m (N m)")):
        fig, axes = plt.subplots(2, 1, figsize=(10, 6), sharex=True)
        for j, ax in enumerate(axes):
            if what == "tracking":
                first = next(iter(runs.values()))
                ax.plot(first.t, first.q_d[:, j], "k--", lw=1.5, label="reference")
            for kind, run in runs.items():
                y = {"tracking": run.q[:, j], "positions": run.q[:, j], "errors": 1e3 * run.error()[:, j],
                     "torques": run.tau[:, j]}[what]
                ax.plot(run.t, y, lw=0.8, label=kind)
            ax.set_ylabel(f"joint {j + 1}: {ylabel}")
            ax.grid(alpha=0.3)
        axes[0].legend(fontsize=8, ncol=3)
        axes[-1].set_xlabel("t (s)")
        fig.suptitle(f"{title}: {what}")
        fig.tight_layout()
        path = out_dir / f"{what}.png"
        fig.savefig(path, dpi=100)
        plt.close(fig)
        paths.append(path)
    return paths


def plot_summary(path: Path, result: dict) -> Path:
    """Grouped bars of the joint-mean RMSE per scenario and controller (log scale)."""
    scenarios = list(result["scenarios"])
    kinds = list(dict.fromkeys(k for s in result["scenarios"].values() for k in s["controllers"]))
    fig, ax = plt.subplots(figsize=(max(8, 1.6 * len(scenarios)), 4.5))
    width = 0.8 / max(1, len(kinds))
    for i, kind in enumerate(kinds):
        vals = [1e3 * np.mean(result["scenarios"][s]["controllers"].get(kind, {}).get("rmse", [np.nan]))
                for s in scenarios]
        ax.bar(np.arange(len(scenarios)) + i * width, vals, width, label=kind)
    ax.set_xticks(np.arange(len(scenarios)) + 0.4 - width / 2, scenarios, rotation=15)
    ax.set_yscale("log")
    ax.set_ylabel("RMSE, mean of joints (mrad)")
    ax.grid(axis="y", alpha=0.3, which="both")
    ax.legend(fontsize=8, ncol=len(kinds))
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path
