"""Fair gain search: the same optimiser, objective, box and budget for every controller.

Gains are searched in a unit cube (log scale for gains, linear for orders and exponents;
inertia-like gains per joint, the others shared by both joints). The budget is a number of
evaluations, each one gain set run on every scenario (or every plant of a family); the first is
the start point (the shipped gains, with ``gain_files`` over them, exactly as given). Then:

- ``sobol-nm``: a scrambled Sobol design over the whole box for half the budget, then
  Nelder–Mead from the best point for the rest;
- ``cma``: CMA-ES from the start point, step 0.3 of the box, its default population, bounded
  to the box, until the budget is spent. It needs the ``cma`` package, which is not a dependency
  (``pip install cma``): at the budgets tried it lost to ``sobol-nm`` (docs/comparison.md), and
  is kept so that the comparison can be rerun.

Command and seed fix the result. Per run the score is ``mean RMSE (rad) + 1e-5 mean chattering
(N m) + 0.1 saturated fraction``, 10 more for a diverged run (:func:`objective`); over several
scenarios the worst of them; over a family (:func:`family_objective`) the mean over its plants
plus the mean of its worst 20 % (so a gain set that is good on most plants and fragile on a few
loses). Each run merges the gains as ``cfontsm compare`` does
(:meth:`~cfontsm_ros.offline.scenario.Scenario.controller`): the shipped gains, a scenario's ``controllers:``
overrides, ``gain_files``, then the searched gains; so the gains not searched
(``tde_cutoff_hz``) keep a scenario's override unless a gain file sets them, and the torque limit
is the plant's. The result holds every gain (a complete parameter file): the searched ones
over the shipped gains and ``gain_files``; a scenario's override of a gain not searched is not
in it, and ``cfontsm compare --gains`` with the file replaces that override. Runs go through
:func:`~cfontsm_ros.offline.lockstep.evaluate` (a batch of gain sets at once where the method
allows: the Sobol design, a CMA-ES or DE generation).
"""

from __future__ import annotations

import sys

import numpy as np
from scipy.optimize import minimize
from scipy.stats import qmc

from ..config import controller_gains
from .lockstep import evaluate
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


OPTIMIZERS = ("sobol-nm", "cma")
WORST_FRACTION = 0.2


def objective(m: dict, window_s: float) -> float:
    score = float(np.mean(m["rmse"]) + 1e-5 * np.mean(m["chattering"])
                  + 0.1 * np.mean(m["time_saturated"]) / window_s)
    return score + 10.0 if m["diverged"] or not np.isfinite(score) else score


def worst_objective(scores: list[float]) -> float:
    """Over several scenarios: the worst one's score."""
    return max(scores)


def family_objective(scores: list[float]) -> float:
    """Over a family's plants: the mean score plus the mean of the worst 20 % (at least one)."""
    s = np.sort(np.asarray(scores, float))
    k = max(1, int(np.ceil(WORST_FRACTION * s.size)))
    return float(s.mean() + s[-k:].mean())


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


class _Search:
    """The evaluations of one search: a budget, the history, batched runs."""

    def __init__(self, kind, scenarios, budget, gain_files, aggregate, workers, label):
        self.kind, self.scenarios, self.budget, self.gain_files = kind, scenarios, budget, gain_files
        self.aggregate, self.workers, self.label = aggregate, workers, label
        self.history = []  # (score, gains, per-scenario metrics)

    def left(self) -> int:
        return self.budget - len(self.history)

    def run(self, gain_sets: list[dict]) -> list[float]:
        """Score each gain set (no more than the budget left; the rest score inf)."""
        todo = gain_sets[:max(0, self.left())]
        scores = []
        if todo:
            searched = [{k: g[k] for k in SEARCH[self.kind]} for g in todo]
            for g, ms in zip(todo, evaluate(self.kind, searched, self.scenarios, self.gain_files, self.workers)):
                score = self.aggregate([objective(m, sc.metrics_window[1] - sc.metrics_window[0])
                                        for m, sc in zip(ms, self.scenarios)])
                self.history.append((score, g, ms))
                scores.append(score)
                best = min(h[0] for h in self.history)
                print(f"  {self.label}{self.kind} run {len(self.history)}/{self.budget}: {score:.4g} (best {best:.4g})",
                      file=sys.stderr, flush=True)
        return scores + [np.inf] * (len(gain_sets) - len(todo))

    def best(self) -> int:
        return min(range(len(self.history)), key=lambda i: self.history[i][0])


def tune(kind: str, scenarios: list[Scenario], budget: int, seed: int, gain_files=(), *,
         optimizer: str = "sobol-nm", family: bool = False, workers: int | None = None, label: str = "") -> dict:
    """Search ``kind``'s gains on ``scenarios`` (a family's plants if ``family``) with ``budget``
    evaluations by ``optimizer``; return the best found, its per-scenario metrics, and the
    score of every evaluation in order (``trace``)."""
    if budget < 4:
        raise ValueError(f"budget must be at least 4 evaluations, got {budget}")
    if optimizer not in OPTIMIZERS:
        raise ValueError(f"optimizer must be one of {OPTIMIZERS}, got {optimizer!r}")
    space = _Space(kind)
    rates = {1.0 / sc.dt for sc in scenarios}
    if len(rates) > 1:
        raise ValueError(f"the scenarios tuned on together need one control period, got rates {sorted(rates)} Hz")
    base = controller_gains(kind, gain_files, rate_hz=rates.pop())
    search = _Search(kind, scenarios, budget, gain_files, family_objective if family else worst_objective,
                     workers, label)
    start = {k: np.broadcast_to(np.asarray(v, float), (2,)).tolist() for k, v in base.items()}
    search.run([start])  # the start, as given
    u0 = space.from_gains(start)
    {"sobol-nm": _sobol_nm, "cma": _cma}[optimizer](search, space, base, u0, seed)
    i = search.best()
    score, gains, ms = search.history[i]
    worst = max(range(len(ms)), key=lambda j: objective(ms[j], 1.0))
    return {"kind": kind, "score": score, "gains": gains, "metrics": ms[worst], "per_scenario": ms,
            "runs": len(search.history), "start_score": search.history[0][0], "improved": i > 0,
            "optimizer": optimizer, "seed": seed, "trace": [h[0] for h in search.history]}


def _sobol_nm(search, space, base, u0, seed):
    sobol = qmc.Sobol(len(space.rows), scramble=True, seed=seed)
    search.run([space.to_gains(u, base) for u in sobol.random(search.budget // 2 - 1)])
    best_u = space.from_gains(search.history[search.best()][1])
    if search.left() > 0:
        simplex = [best_u] + [np.clip(best_u + 0.1 * e * (1 - 2 * (best_u[i] > 0.9)), 0, 1)
                              for i, e in enumerate(np.eye(len(best_u)))]
        minimize(lambda u: search.run([space.to_gains(u, base)])[0] if search.left() > 0 else np.inf,
                 best_u, method="Nelder-Mead", bounds=[(0, 1)] * len(best_u),
                 options={"maxfev": search.left(), "initial_simplex": np.array(simplex),
                          "xatol": 1e-4, "fatol": 1e-9})


def _cma(search, space, base, u0, seed):
    try:
        import cma
    except ImportError:
        raise RuntimeError("--optimizer cma needs the cma package (pip install cma)") from None

    es = cma.CMAEvolutionStrategy(u0, 0.3, {"bounds": [0.0, 1.0], "seed": seed + 1, "verbose": -9})
    while search.left() > 0 and not es.stop():
        us = es.ask()
        scores = search.run([space.to_gains(np.asarray(u), base) for u in us])
        if np.isinf(scores).any():  # the budget ended inside this generation
            break
        es.tell(us, scores)

