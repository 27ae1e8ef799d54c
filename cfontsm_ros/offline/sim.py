"""Offline closed loop: controller + plant model + reference, sampled every dt, no ROS.

Per period: the encoder measures the plant's joint angles (or, with :class:`MotorFeedback`,
the motor angles, from which the link angles are estimated), the controller computes a torque
from them and the reference, the actuator applies it (limit, delay or lag), and the plant
advances dt with it held. A run whose controller raises a control error (a non-finite
measurement included), whose plant overflows, or whose error exceeds ``divergence_limit``
(checked every 10 periods) stops there and is reported as diverged, with everything logged before.
"""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass

import numpy as np

from ..control import ControlError, Controller
from ..control.link_estimate import LinkEstimator


@dataclass
class Run:
    t: np.ndarray          # s, (K,)
    q: np.ndarray          # rad, (K, n), true joint angles at t
    q_d: np.ndarray        # rad, (K, n)
    tau: np.ndarray        # N m, (K, n), controller output held over [t, t + dt)
    s: np.ndarray          # sliding variable (zeros for controllers without one), (K, n)
    saturated: np.ndarray  # bool, (K, n), controller output at its torque limit
    diverged: bool
    reason: str = ""
    th: np.ndarray | None = None     # rad, (K, n), true motor angles at t (``log_motor``)
    tau_m: np.ndarray | None = None  # N m, (K, n), torque applied over [t, t + dt) (``log_motor``)

    def error(self) -> np.ndarray:
        return self.q_d - self.q


class MotorFeedback:
    """What a controller gets where only the motors' encoders measure: ``encoder`` on the
    plant's motor angles ``th``, made link angles by ``estimator`` from them and the torque
    applied over the last period."""

    def __init__(self, encoder, estimator: LinkEstimator):
        self.encoder, self.estimator = encoder, estimator

    def measure(self, t: float, plant, tau_applied, dt: float) -> np.ndarray:
        th = self.encoder.measure(plant.th, dt)
        return np.array(self.estimator.update(t, th.tolist(), list(tau_applied))[0])


def simulate(controller: Controller, plant, reference, duration: float, dt: float, *,
             encoder=None, actuator=None, divergence_limit: float = 10.0,
             label: str = "", log_motor: bool = False, feedback: MotorFeedback | None = None,
             tde_effort: bool = False) -> Run:
    """Run ``duration`` s from the plant's current state; the controller is reset first.

    ``plant`` has ``q`` and ``step(tau, dt)``; ``encoder`` (``measure(q, dt)``) and
    ``actuator`` (``apply(tau, dt)``) are optional. A ``label`` prints progress on stderr.
    ``log_motor`` also logs the plant's motor angles ``th`` and the torque applied (what an
    identification experiment records). ``feedback`` (:class:`MotorFeedback`) measures in
    place of ``encoder``. ``tde_effort``: the controller is told the torque applied over the
    last period (as the node's ``tde_torque: effort`` takes it from the joint state), else it
    takes its own last output.
    """
    k_max = int(round(duration / dt))
    n = controller.n
    t = np.arange(k_max) * dt
    qd_all, dqd_all, ddqd_all = reference.sample(t)
    q_log, tau_log, s_log = np.zeros((k_max, n)), np.zeros((k_max, n)), np.zeros((k_max, n))
    sat_log = np.zeros((k_max, n), dtype=bool)
    th_log, applied_log = (np.zeros((k_max, n)), np.zeros((k_max, n))) if log_motor else (None, None)
    has_s = "s" in controller.signals
    controller.reset()
    reason, k, report = "", 0, time.monotonic() + 5.0
    if feedback is not None:
        feedback.estimator.reset()
    u = np.zeros(n)
    refs = zip(qd_all, dqd_all, ddqd_all)
    for k, (q_d, dq_d, ddq_d) in enumerate(refs):
        q = plant.q
        if k % 10 == 0 and not np.max(np.abs(q_d - q)) < divergence_limit:  # NaN fails too
            reason = f"tracking error over {divergence_limit} rad or non-finite state at t = {t[k]:.3f} s"
            break
        if feedback is not None:
            q_meas = feedback.measure(t[k], plant, u, dt)
        else:
            q_meas = encoder.measure(q, dt) if encoder is not None else q
        try:
            tau = controller.update(t[k], q_meas, q_d, dq_d, ddq_d, tau_applied=u if tde_effort else None)
        except ControlError as exc:
            reason = f"{type(exc).__name__} at t = {t[k]:.3f} s: {exc}"
            break
        q_log[k], tau_log[k], sat_log[k] = q, tau, controller.saturated
        if has_s:
            s_log[k] = controller.signals["s"]
        u = actuator.apply(tau, dt) if actuator is not None else tau
        if log_motor:
            th_log[k], applied_log[k] = plant.th, u
        try:
            plant.step(u, dt)
        except (ArithmeticError, ValueError) as exc:  # math on an overflowed state
            reason = f"plant state non-finite at t = {t[k]:.3f} s ({exc})"
            k += 1
            break
        if label and k % 1000 == 0 and time.monotonic() > report:
            print(f"  {label}: {t[k]:.1f} / {duration:.1f} s", file=sys.stderr, flush=True)
            report = time.monotonic() + 5.0
    else:
        k = k_max
    return Run(t[:k], q_log[:k], qd_all[:k], tau_log[:k], s_log[:k], sat_log[:k], bool(reason), reason,
               *((th_log[:k], applied_log[:k]) if log_motor else ()))


def rmse(err: np.ndarray) -> np.ndarray:
    """Root mean square per joint over the rows of ``err`` (NaN when there are none)."""
    return np.sqrt(np.mean(err**2, axis=0)) if len(err) else np.full(err.shape[1], np.nan)
