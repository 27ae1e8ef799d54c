"""Many closed-loop runs at once: :func:`~cfontsm_ros.offline.sim.simulate` on B columns (a
gain set and a scenario each) advanced in lockstep through numpy, over worker processes.

One period, per column, as ``simulate`` does it for a scenario with link-side encoders and the
TDE on the controller's own output (:func:`batchable`): the encoder measures, the controller computes,
the actuator applies, the plant advances; the divergence check every 10 periods and a control
error (a non-finite measurement or torque) stop a column, whose metrics are then those of the
part before, as a scalar run's. The columns of one call share the period and the duration.

On a few columns numpy's cost is its calls, not its arithmetic (about 0.3 ms a period whether
B is 1 or 32), so wide batches pay: :func:`evaluate` puts every (gain set, scenario) pair of a
call into one batch per worker. ``bench/family_speed.py`` measures it. A scenario this form
does not model (motor-side feedback, the TDE on the applied torque) runs on its own through
``simulate`` there.
"""

from __future__ import annotations

import multiprocessing
import os
from concurrent.futures import ProcessPoolExecutor

import numpy as np

from .batch_control import BatchController
from .batch_plant import BatchActuator, BatchArm, BatchEncoder
from .metrics import metrics
from .scenario import Scenario, run_one
from .sim import Run


def batchable(sc: Scenario) -> bool:
    """Whether :func:`simulate_columns` models ``sc``: the encoders on the links
    (``sensors.feedback: link``) and the TDE on the controller's own output
    (``sensors.tde_torque: command``)."""
    return sc.sensors.get("feedback", "link") == "link" and not sc.tde_effort


def simulate_columns(kind: str, columns: list[tuple[dict, Scenario]], gain_files=(),
                     divergence_limit: float = 10.0) -> list[dict]:
    """Run ``kind`` with each column's gains (searched gains over the merge of
    :meth:`Scenario.controller`) on its scenario; return each column's :func:`metrics`."""
    scenarios = [sc for _, sc in columns]
    if not all(batchable(sc) for sc in scenarios):
        raise ValueError(f"not modelled in lockstep: {[sc.name for sc in scenarios if not batchable(sc)]} "
                         "(motor-side feedback or the TDE on the applied torque): run them with simulate")
    dt, duration = scenarios[0].dt, scenarios[0].duration
    if any(sc.dt != dt or sc.duration != duration for sc in scenarios):
        raise ValueError("the scenarios of one batch must share dt and duration")
    merged = {}  # per scenario, the gains a run merges under the searched ones (files read once)
    for sc in scenarios:
        if id(sc) not in merged:
            merged[id(sc)] = dict(sc.controller(kind, gain_files).gains)
    law = BatchController(kind, [{**merged[id(sc)], **g} for g, sc in columns], dt)
    k_max = int(round(duration / dt))
    t = np.arange(k_max) * dt
    plant = BatchArm([sc.make_plant() for sc in scenarios], dt, k_max)
    actuator = BatchActuator([sc.make_actuator() for sc in scenarios], dt)
    encoder = BatchEncoder([sc.make_encoder() for sc in scenarios], k_max)
    refs = [sc.make_reference().sample(t) for sc in scenarios]
    q_d, dq_d, ddq_d = (np.stack([r[i] for r in refs], axis=2) for i in range(3))  # (K, 2, B)
    b = len(columns)
    q_log, tau_log = np.zeros((k_max, 2, b)), np.zeros((k_max, 2, b))
    sat_log = np.zeros((k_max, 2, b), bool)
    stop, reasons = np.full(b, k_max), [""] * b
    running = np.ones(b, bool)
    with np.errstate(all="ignore"):  # a column that diverged goes on in garbage, unseen
        for k in range(k_max):
            q = plant.q
            if k % 10 == 0:
                bad = running & ~(np.max(np.abs(q_d[k] - q), axis=0) < divergence_limit)
                for c in np.flatnonzero(bad):
                    reasons[c] = f"tracking error over {divergence_limit} rad or non-finite state at t = {t[k]:.3f} s"
                stop[bad], running[bad] = k, False
            tau, ok = law.update(t[k], encoder.measure(q), q_d[k], dq_d[k], ddq_d[k])
            bad = running & ~ok
            for c in np.flatnonzero(bad):
                reasons[c] = f"non-finite measurement or torque at t = {t[k]:.3f} s"
            stop[bad], running[bad] = k, False
            q_log[k], tau_log[k], sat_log[k] = q, tau, law.saturated
            plant.step(actuator.apply(tau), dt)
    out = []
    for c, sc in enumerate(scenarios):
        k = stop[c]
        run = Run(t[:k], q_log[:k, :, c], q_d[:k, :, c], tau_log[:k, :, c], np.zeros((k, 2)),
                  sat_log[:k, :, c], bool(reasons[c]), reasons[c])
        out.append(metrics(run, sc.metrics_window, dt))
    return out


MAX_COLUMNS = 256  # per batch: past this the arithmetic dominates, and memory grows (~1 MB per column and 10 s)
_POOL: dict = {}


def _pool(workers: int) -> ProcessPoolExecutor:
    """One pool per worker count, kept for the process's life (forking costs ~0.1 s a call)."""
    if workers not in _POOL:
        _POOL[workers] = ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("fork"))
    return _POOL[workers]


def default_workers() -> int:
    """Worker processes: CFONTSM_WORKERS, else one per core this process may use."""
    return int(os.environ.get("CFONTSM_WORKERS") or len(os.sched_getaffinity(0)))


def evaluate(kind: str, gain_sets: list[dict], scenarios: list[Scenario], gain_files=(),
             workers: int | None = None) -> list[list[dict]]:
    """The metrics of every gain set (searched gains, as :meth:`Scenario.controller` takes)
    on every scenario: ``result[i][j]`` is gain set i on scenario j. The pairs are split in
    contiguous chunks over ``workers`` processes (default :func:`default_workers`; 1 = in this
    process), each chunk one lockstep batch (of at most :data:`MAX_COLUMNS`) per (dt, duration)
    the scenarios have; a pair whose scenario is not :func:`batchable` is a chunk of its own,
    run by ``simulate``."""
    workers = default_workers() if workers is None else int(workers)
    columns = [(g, sc) for g in gain_sets for sc in scenarios]
    groups: dict = {}
    tasks = []
    for i, (_, sc) in enumerate(columns):
        if batchable(sc):
            groups.setdefault((sc.dt, sc.duration), []).append(i)
        else:
            tasks.append([i])
    for idx in groups.values():
        per = min(MAX_COLUMNS, -(-len(idx) // max(1, min(workers, len(idx)))))
        tasks += [idx[i:i + per] for i in range(0, len(idx), per)]
    jobs = [(kind, [columns[i] for i in task], tuple(gain_files)) for task in tasks]
    if workers <= 1 or len(jobs) == 1:
        results = [_run_job(job) for job in jobs]
    else:
        results = list(_pool(workers).map(_run_job, jobs))
    flat = [None] * len(columns)
    for task, res in zip(tasks, results):
        for i, m in zip(task, res):
            flat[i] = m
    n = len(scenarios)
    return [flat[i * n:(i + 1) * n] for i in range(len(gain_sets))]


def _run_job(job):
    kind, columns, gain_files = job
    if len(columns) == 1 and not batchable(columns[0][1]):
        gains, sc = columns[0]
        return [run_one(sc, kind, gain_files, gains)[1]]
    return simulate_columns(*job)
