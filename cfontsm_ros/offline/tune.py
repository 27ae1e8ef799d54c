"""Fair gain search: the same optimiser, objective and budget for every controller.

Gains are searched in a unit cube (log scale for gains, linear for orders and exponents;
inertia-like gains per joint, the others shared by both joints). The budget is a number of
closed-loop runs of the scenario: the start point (the shipped gains, with ``gain_files`` over
them, exactly as given: one evaluation), then a scrambled Sobol design over the whole box for half the
budget, then Nelder–Mead from the best point for the rest. Command and seed fix the result. The
objective is ``mean RMSE (rad) + 1e-5 mean chattering (N m) + 0.1 saturated fraction`` and
10 more for a diverged run; given several scenarios, the worst of them (so gains that are good
on one and fragile on another lose). Each run merges the gains as ``cfontsm compare`` does
(:meth:`~cfontsm_ros.offline.scenario.Scenario.controller`): the shipped gains, a scenario's ``controllers:``
overrides, ``gain_files``, then the searched gains; so the gains not searched
(``tde_cutoff_hz``) keep a scenario's override unless a gain file sets them, and the torque limit
is the plant's. The result holds every gain (a complete parameter file): the searched ones
over the shipped gains and ``gain_files``; a scenario's override of a gain not searched is not
in it, and ``cfontsm compare --gains`` with the file replaces that override.
"""

from __future__ import annotations

import sys

import numpy as np
from scipy.optimize import minimize
from scipy.stats import qmc

from ..config import controller_gains
from .compare import run_one
from .scenario import Scenario

# name: (low, high, log scale, one value per joint)
_TDE = {"mbar": (0.005, 0.3, True, True)}
_REACH = {"k1": (1.0, 300.0, True, False), "k2": (0.1, 300.0, True, False),
          "gamma": (0.05, 0.95, False, False)}
_FRAC = (0.05, 0.95, False, False)
SEARCH = {
    "cfontsm": {**_TDE, "a1": (0.05, 100.0, True, False), "lambda1": _FRAC, "b1": _FRAC,
                "a2": (0.05, 100.0, True, False), "lambda2": _FRAC, "b2": _FRAC, **_REACH},
    "fontsm_integral": {**_TDE, "a": (0.05, 100.0, True, False), "lambda": _FRAC, "b": _FRAC, **_REACH},
    "fontsm_derivative": {**_TDE, "a": (0.05, 100.0, True, False), "lambda": _FRAC, "b": _FRAC, **_REACH},
    "tdc_pd": {**_TDE, "kp": (10.0, 1e4, True, False), "kd": (1.0, 300.0, True, False)},
    "pid": {"kp": (1.0, 3000.0, True, True), "ki": (0.1, 1e4, True, True),
            "kd": (0.01, 100.0, True, True), "i_clamp": (0.1, 20.0, True, False)},
}


def objective(m: dict, window_s: float) -> float:
    score = float(np.mean(m["rmse"]) + 1e-5 * np.mean(m["chattering"])
                  + 0.1 * np.mean(m["time_saturated"]) / window_s)
    return score + 10.0 if m["diverged"] or not np.isfinite(score) else score


class _Space:
    """Map between gains and the unit cube."""

    def __init__(self, kind: str, n: int = 2):
        self.rows = [(name, lo, hi, log, j if per else None)
                     for name, (lo, hi, log, per) in SEARCH[kind].items()
                     for j in (range(n) if per else [None])]
        self.n = n

    def to_gains(self, u: np.ndarray, base: dict) -> dict:
        g = {k: np.array(np.broadcast_to(np.asarray(v, float), (self.n,))) for k, v in base.items()}
        for (name, lo, hi, log, j), x in zip(self.rows, np.clip(u, 0.0, 1.0)):
            val = lo * (hi / lo) ** x if log else lo + (hi - lo) * x
            if j is None:
                g[name][:] = val
            else:
                g[name][j] = val
        return {k: [float(x) for x in v] for k, v in g.items()}

    def from_gains(self, gains: dict) -> np.ndarray:
        u = []
        for name, lo, hi, log, j in self.rows:
            v = np.broadcast_to(np.asarray(gains[name], float), (self.n,))
            v = float(v[j] if j is not None else np.mean(v))
            u.append(np.log(v / lo) / np.log(hi / lo) if log else (v - lo) / (hi - lo))
        return np.clip(np.array(u), 0.0, 1.0)


def tune(kind: str, scenarios: list[Scenario], budget: int, seed: int, gain_files=()) -> dict:
    """Search ``kind``'s gains on ``scenarios`` with ``budget`` evaluations (each runs every
    scenario once); return the best found, with the metrics of its worst scenario."""
    if budget < 4:
        raise ValueError(f"budget must be at least 4 evaluations, got {budget}")
    space = _Space(kind)
    rates = {1.0 / sc.dt for sc in scenarios}
    if len(rates) > 1:
        raise ValueError(f"the scenarios tuned on together need one control period, got rates {sorted(rates)} Hz")
    rate = rates.pop()
    base = controller_gains(kind, gain_files, rate_hz=rate)
    history = []

    def evaluate(u, gains=None):
        if len(history) >= budget:
            return min(h[0] for h in history)  # budget spent: no more runs
        gains = gains or space.to_gains(u, base)
        searched = {k: gains[k] for k in SEARCH[kind]}
        score, m = max(((objective(m, sc.metrics_window[1] - sc.metrics_window[0]), m)
                        for sc in scenarios for m in [run_one(sc, kind, gain_files, searched)[1]]),
                       key=lambda x: x[0])
        history.append((score, gains, m))
        best = min(h[0] for h in history)
        print(f"  {kind} run {len(history)}/{budget}: {score:.4g} (best {best:.4g})",
              file=sys.stderr, flush=True)
        return score

    evaluate(None, {k: np.broadcast_to(np.asarray(v, float), (2,)).tolist() for k, v in base.items()})  # the start, as given
    sobol = qmc.Sobol(len(space.rows), scramble=True, seed=seed)
    for u in sobol.random(budget // 2 - 1):
        evaluate(u)
    best_u = None
    best_score = min(h[0] for h in history)
    for (score, gains, _m) in history:
        if score == best_score:
            best_u = space.from_gains(gains)
            break
    remaining = budget - len(history)
    if remaining > 0:
        simplex = [best_u] + [np.clip(best_u + 0.1 * e * (1 - 2 * (best_u[i] > 0.9)), 0, 1)
                              for i, e in enumerate(np.eye(len(best_u)))]
        minimize(evaluate, best_u, method="Nelder-Mead", bounds=[(0, 1)] * len(best_u),
                 options={"maxfev": remaining, "initial_simplex": np.array(simplex),
                          "xatol": 1e-4, "fatol": 1e-9})
    best = min(range(len(history)), key=lambda i: history[i][0])
    score, gains, m = history[best]
    return {"kind": kind, "score": score, "gains": gains, "metrics": m, "runs": len(history),
            "start_score": history[0][0], "improved": best > 0}
