"""Joint velocity and acceleration from stamped position samples (rad, s -> rad/s, rad/s^2).

Samples may arrive unevenly, twice, late or not at all. The rules, so nothing blows up:

- a sample no newer than ``min_dt`` after the last accepted one (a duplicate, out of order,
  or too close to difference without amplifying encoder noise) is not used;
- after a gap longer than ``max_gap`` the history restarts from the new sample and the
  estimates are zero until two more samples arrive;
- otherwise ``dq`` is the backward difference and ``ddq`` the second divided difference over
  the last three accepted samples (exact for a parabola, whatever the spacing), which is the
  acceleration at the middle sample, i.e. one period ago: the ``ddq(t - L)`` of TDE.
"""

from __future__ import annotations

import numpy as np


class Differentiator:
    """Divided differences of n joint positions with per-sample time stamps."""

    def __init__(self, n: int, min_dt: float, max_gap: float):
        if not 0 < min_dt < max_gap:
            raise ValueError(f"need 0 < min_dt < max_gap, got {min_dt!r}, {max_gap!r}")
        self.n, self.min_dt, self.max_gap = n, float(min_dt), float(max_gap)
        self.reset()

    def reset(self) -> None:
        self.dq = np.zeros(self.n)
        self.ddq = np.zeros(self.n)
        self.count = 0  # accepted samples since the last restart, capped at 3
        self.spacing = 0.0  # s between the last two accepted samples
        self._t = self._t_prev = 0.0  # stamps of the newest and the previous accepted sample
        self._q = self.dq

    def update(self, t: float, q: np.ndarray) -> bool:
        """Offer a sample (q is kept, not copied); True when accepted and estimates changed."""
        if self.count:
            gap = t - self._t
            if gap < self.min_dt:
                return False
            if gap > self.max_gap:
                self.reset()
        if self.count:
            spacing = t - self._t
            v = (q - self._q) / spacing
            if self.count >= 2:
                # second divided difference: (v21 - v10) / ((t2 - t0) / 2)
                self.ddq = (v - self.dq) * (2.0 / (t - self._t_prev))
            self.dq, self.spacing = v, spacing
        self._t_prev, self._t, self._q = self._t, t, q
        self.count = min(self.count + 1, 3)
        return True
