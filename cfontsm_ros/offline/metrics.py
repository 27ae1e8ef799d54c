"""Tracking and effort metrics of a run, per joint, over a time window."""

from __future__ import annotations

import numpy as np

from .sim import Run, rmse


def metrics(run: Run, window: tuple[float, float], dt: float) -> dict:
    """Per joint: ``rmse`` and ``max_abs_error`` (rad), ``itae`` (integral of t |e|, rad s^2,
    t from the run's start), ``rms_torque`` (N m), ``chattering`` (RMS of the torque change per
    step, N m), ``time_saturated`` (s at the torque limit). Over ``window`` (s), or over the
    part before divergence when the run stopped before the window began."""
    sel = (run.t >= window[0]) & (run.t <= window[1])
    if not sel.any():
        sel = np.ones_like(run.t, dtype=bool)
    e, tau, t = run.error()[sel], run.tau[sel], run.t[sel]
    n = run.q.shape[1]
    if len(e) == 0:
        nan = [float("nan")] * n
        return dict(rmse=nan, max_abs_error=nan, itae=nan, rms_torque=nan, chattering=nan,
                    time_saturated=nan, diverged=run.diverged, reason=run.reason, samples=0)
    dtau = np.diff(tau, axis=0)
    return dict(
        rmse=rmse(e).tolist(),
        max_abs_error=np.max(np.abs(e), axis=0).tolist(),
        itae=(np.sum(t[:, None] * np.abs(e), axis=0) * dt).tolist(),
        rms_torque=np.sqrt(np.mean(tau**2, axis=0)).tolist(),
        chattering=(np.sqrt(np.mean(dtau**2, axis=0)) if len(dtau) else np.zeros(n)).tolist(),
        time_saturated=(np.sum(run.saturated[sel], axis=0) * dt).tolist(),
        diverged=run.diverged,
        reason=run.reason,
        samples=int(sel.sum()),
    )
