"""Statistics of a comparison over a family: per controller the median, 90th percentile and
worst per-plant RMSE, win counts, and paired differences with bootstrap confidence intervals.

A plant's RMSE is the mean over the joints (rad); a diverged run counts as infinitely bad.
The controllers ran on the same plants with the same noise seeds, so the comparisons are paired:
the bootstrap resamples plants (with replacement) and recomputes each statistic of both
controllers on the same resample. Intervals are percentile intervals.
"""

from __future__ import annotations

import numpy as np

STATISTICS = {
    "median": lambda x: np.median(x, axis=-1),
    "p90": lambda x: np.percentile(x, 90, axis=-1),
    "worst": lambda x: np.max(x, axis=-1),
    "mean": lambda x: np.mean(x, axis=-1),
}


def plant_rmse(metrics: list[dict]) -> np.ndarray:
    """Mean-over-joints RMSE per plant (rad); inf where the run diverged."""
    return np.array([np.inf if m["diverged"] else float(np.mean(m["rmse"])) for m in metrics])


def summary(rmse: np.ndarray) -> dict:
    with np.errstate(invalid="ignore"):  # percentiles between inf and inf
        return {name: float(f(rmse)) for name, f in STATISTICS.items()} | {"diverged": int(np.isinf(rmse).sum())}


def wins(by_kind: dict[str, np.ndarray]) -> dict[str, int]:
    """Per controller, the plants where its RMSE is the lowest (a tie counts for each)."""
    kinds = list(by_kind)
    table = np.array([by_kind[k] for k in kinds])
    best = table.min(axis=0)
    return {k: int(np.sum(table[i] == best)) for i, k in enumerate(kinds)}


def paired(a: np.ndarray, b: np.ndarray, resamples: int = 10000, seed: int = 0, level: float = 0.95) -> dict:
    """Statistic of ``a`` minus the same of ``b`` (rad; negative: ``a`` lower), with a paired
    bootstrap interval at ``level``; ``excludes_zero`` when the whole interval is on one side."""
    rng = np.random.default_rng(seed)
    idx = rng.integers(0, a.size, (resamples, a.size))
    out = {}
    with np.errstate(invalid="ignore"):
        for name, f in STATISTICS.items():
            d = f(a[idx]) - f(b[idx])
            lo, hi = np.percentile(d, [50 * (1 - level), 50 * (1 + level)])
            est = float(f(a) - f(b))
            out[name] = {"difference": est, "ci": [float(lo), float(hi)],
                         "excludes_zero": bool(lo > 0 or hi < 0)}
    return out
