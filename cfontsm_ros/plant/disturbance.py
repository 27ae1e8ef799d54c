"""Lumped disturbance torque ``tau_d(t)`` (N m, joint side): sinusoids plus steps."""

from __future__ import annotations

import math

import numpy as np


class Disturbance:
    """``tau_d(t) = sum_i A_i sin(2 pi f_i t + phi_i) + sum_k v_k [t >= t_k]`` per joint.

    ``sinusoids``: dicts with ``amplitude`` (N m, per joint), ``frequency_hz``, ``phase`` (rad,
    optional). ``steps``: dicts with ``time`` (s) and ``value`` (N m, per joint).
    """

    def __init__(self, sinusoids=(), steps=(), n: int = 2):
        self.n = n
        self._sin = [(_per_joint(s["amplitude"], n), 2 * math.pi * float(s["frequency_hz"]),
                      float(s.get("phase", 0.0))) for s in sinusoids]
        self._steps = sorted((float(s["time"]), _per_joint(s["value"], n)) for s in steps)

    def __call__(self, t: float) -> list[float]:
        d = [0.0] * self.n
        for amp, w, phase in self._sin:
            sw = math.sin(w * t + phase)
            for j in range(self.n):
                d[j] += amp[j] * sw
        for t_k, v in self._steps:
            if t < t_k:
                break
            for j in range(self.n):
                d[j] += v[j]
        return d

    def sample(self, t: np.ndarray) -> np.ndarray:
        """``tau_d`` at each of the times ``t`` (s, shape (K,)), shape (K, n): the same sums,
        in the same order, as a call per time."""
        t = np.asarray(t, float)
        d = np.zeros((t.size, self.n))
        for amp, w, phase in self._sin:
            d += np.sin(w * t + phase)[:, None] * amp
        for t_k, v in self._steps:
            d += (t >= t_k)[:, None] * np.asarray(v)
        return d


def _per_joint(v, n):
    v = [float(x) for x in np.ravel(v)]
    v = v * n if len(v) == 1 else v
    if len(v) != n:
        raise ValueError(f"need 1 or {n} values (one per joint), got {v}")
    return v
