"""Joint velocity and acceleration from stamped position samples (rad, s -> rad/s, rad/s^2).

Samples may arrive unevenly, twice, late or not at all. The rules, so nothing blows up:

- a sample no newer than ``min_dt`` after the last accepted one (a duplicate, out of order,
  or too close to difference without amplifying encoder noise) is not used;
- after a gap longer than ``max_gap`` the history restarts from the new sample: ``dq`` is
  the difference across the gap (the mean velocity over it: zero would step the sliding
  variable by the whole velocity) and ``ddq`` is zero until two more samples arrive;
- otherwise ``dq`` is the backward difference and ``ddq`` the second divided difference over
  the last three accepted samples (exact for a parabola, whatever the spacing), which is the
  acceleration at the middle sample, i.e. one period ago: the ``ddq(t - L)`` of TDE.
"""

from __future__ import annotations


class Differentiator:
    """Divided differences of n joint positions with per-sample time stamps.

    Positions in, :attr:`dq` and :attr:`ddq` out as lists of floats: for a few joints a loop in
    plain Python costs less than the numpy calls it would take.
    """

    def __init__(self, n: int, min_dt: float, max_gap: float):
        if not 0 < min_dt < max_gap:
            raise ValueError(f"need 0 < min_dt < max_gap, got {min_dt!r}, {max_gap!r}")
        self.n, self.min_dt, self.max_gap = n, float(min_dt), float(max_gap)
        self.reset()

    def reset(self) -> None:
        self.dq = [0.0] * self.n
        self.ddq = [0.0] * self.n
        self.count = 0  # accepted samples since the last restart, capped at 3
        self.spacing = 0.0  # s between the last two accepted samples
        self._t = self._t_prev = 0.0  # stamps of the newest and the previous accepted sample
        self._q = self.dq

    def update(self, t: float, q) -> bool:
        """Offer a sample (n floats, rad; kept, not copied); True when accepted and the
        estimates changed."""
        if self.count:
            gap = t - self._t
            if gap < self.min_dt:
                return False
            if gap > self.max_gap:
                across = [(a - b) / gap for a, b in zip(q, self._q)]
                self.reset()
                self.dq = across
        if self.count:
            spacing = t - self._t
            v = [(a - b) / spacing for a, b in zip(q, self._q)]
            if self.count >= 2:
                # second divided difference: (v21 - v10) / ((t2 - t0) / 2)
                k = 2.0 / (t - self._t_prev)
                self.ddq = [(a - b) * k for a, b in zip(v, self.dq)]
            self.dq, self.spacing = v, spacing
        self._t_prev, self._t, self._q = self._t, t, q
        self.count = min(self.count + 1, 3)
        return True
