"""Actuator between the command and the plant: torque limit, then an optional delay or lag."""

from __future__ import annotations

import math

import numpy as np

MODES = ("none", "delay", "lag")


class Actuator:
    """``apply(tau_cmd, dt) -> tau_m`` (N m, joint side).

    ``mode``: ``none`` (the clamped command), ``delay`` (the clamped command of
    ``delay_steps`` periods earlier, then a first-order lag of time constant ``lag_s`` s if
    ``lag_s`` > 0: a loop delay ahead of a drive's current loop) or ``lag`` (the lag alone).
    """

    def __init__(self, limit, mode: str = "none", lag_s: float = 0.0, delay_steps: int = 1):
        if mode not in MODES:
            raise ValueError(f"actuator mode must be one of {MODES}, got {mode!r}")
        if mode == "lag" and not lag_s > 0:
            raise ValueError(f"actuator lag_s must be > 0 s for mode 'lag', got {lag_s!r}")
        if not lag_s >= 0:
            raise ValueError(f"actuator lag_s must be >= 0 s, got {lag_s!r}")
        if mode == "delay" and not (int(delay_steps) == delay_steps and delay_steps >= 1):
            raise ValueError(f"actuator delay_steps must be an integer >= 1, got {delay_steps!r}")
        self.limit = np.asarray(limit, float)
        self._neg_limit = -self.limit
        self.mode, self.lag_s, self.delay_steps = mode, float(lag_s), int(delay_steps)
        self.reset()

    def reset(self) -> None:
        self._held = np.zeros_like(self.limit)
        self._queue = [np.zeros_like(self.limit)] * self.delay_steps

    def apply(self, tau_cmd, dt: float) -> np.ndarray:
        tau = np.minimum(np.maximum(tau_cmd, self._neg_limit), self.limit)
        if self.mode == "delay":
            self._queue.append(tau)
            tau = self._queue.pop(0)
        if self.mode == "lag" or self.mode == "delay" and self.lag_s > 0:
            self._held = self._held + (1.0 - math.exp(-dt / self.lag_s)) * (tau - self._held)
            tau = self._held
        return tau
