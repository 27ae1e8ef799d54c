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
        self._t = np.full(3, np.nan)  # accepted stamps, newest last
        self._q = np.zeros((3, n))
        self.dq = np.zeros(n)
        self.ddq = np.zeros(n)
        self.count = 0  # accepted samples since the last restart, capped at 3
        self.spacing = 0.0  # s between the last two accepted samples

    def reset(self) -> None:
        self._t[:] = np.nan
        self.dq = np.zeros(self.n)
        self.ddq = np.zeros(self.n)
        self.count = 0

    def update(self, t: float, q: np.ndarray) -> bool:
        """Offer a sample; return True when it was accepted and the estimates changed."""
        if self.count:
            gap = t - self._t[2]
            if gap < self.min_dt:
                return False
            if gap > self.max_gap:
                self.reset()
        self._t[:2] = self._t[1:]
        self._q[:2] = self._q[1:]
        self._t[2], self._q[2] = t, q
        self.count = min(self.count + 1, 3)
        if self.count >= 2:
            t0, t1, t2 = self._t
            self.spacing = t2 - t1
            v21 = (self._q[2] - self._q[1]) / (t2 - t1)
            if self.count == 3:
                v10 = (self._q[1] - self._q[0]) / (t1 - t0)
                self.ddq = 2.0 * (v21 - v10) / (t2 - t0)
            self.dq = v21
        return True
