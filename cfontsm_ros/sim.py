"""Offline closed loop: controller + plant model + reference, sampled every dt, no ROS.

The controller sees the plant's position at each tick (optionally quantised like an
encoder) and its torque is held over the next period. A run that raises a control error or
leaves finite numbers stops there and is reported as diverged with the part before it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .control import Controller, ControlError


@dataclass
class Run:
    t: np.ndarray      # s, (K,)
    q: np.ndarray      # rad, (K, n), measured
    q_d: np.ndarray    # rad, (K, n)
    tau: np.ndarray    # N m, (K, n), command applied over [t_k, t_k + dt)
    s: np.ndarray      # sliding variable, (K, n) (zeros for controllers without one)
    diverged: bool
    reason: str = ""

    def error(self) -> np.ndarray:
        return self.q_d - self.q


def simulate(controller: Controller, plant, reference, duration: float, dt: float,
             encoder_resolution: float = 0.0, divergence_limit: float = 10.0) -> Run:
    """Run ``duration`` s; stop early when |e| exceeds ``divergence_limit`` rad."""
    k_max = int(round(duration / dt))
    n = controller.n
    t = np.arange(k_max) * dt
    q_log, qd_log = np.zeros((k_max, n)), np.zeros((k_max, n))
    tau_log, s_log = np.zeros((k_max, n)), np.zeros((k_max, n))
    controller.reset()
    plant.reset()
    reason = ""
    k = 0
    for k in range(k_max):
        q = plant.q
        if encoder_resolution > 0:
            q = np.round(q / encoder_resolution) * encoder_resolution
        q_d, dq_d, ddq_d = reference.sample(t[k])
        try:
            tau = controller.update(t[k], q, q_d, dq_d, ddq_d)
        except ControlError as exc:
            reason = str(exc)
            break
        q_log[k], qd_log[k], tau_log[k] = q, q_d, tau
        if "s" in controller.signals:
            s_log[k] = controller.signals["s"]
        plant.step(tau, dt)
        if not (np.all(np.isfinite(plant.q)) and np.max(np.abs(q_d - q)) < divergence_limit):
            reason = f"tracking error over {divergence_limit} rad or non-finite state"
            k += 1
            break
    else:
        k = k_max
    return Run(t[:k], q_log[:k], qd_log[:k], tau_log[:k], s_log[:k], bool(reason), reason)


def rmse(err: np.ndarray) -> np.ndarray:
    """Root mean square per joint over the rows of ``err``."""
    return np.sqrt(np.mean(err**2, axis=0)) if len(err) else np.full(err.shape[1], np.nan)
