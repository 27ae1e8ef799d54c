"""Time delay estimation (TDE) of the lumped dynamics N in ``Mbar ddq + N = tau_m`` (eq. 8).

``N_hat(t) = tau_m(t - L) - Mbar ddq(t - L)``, L one sample: the torque really applied over
the last period (after saturation, N m) and the acceleration one sample ago (rad/s^2, from
:class:`Differentiator`). ``Mbar`` (kg m^2, diagonal) must satisfy ``0 < Mbar < 2 M`` for the
estimation error to contract; smaller is safer, larger rejects disturbances better.

Optional low-pass: ``N_hat`` goes through a first-order filter of cutoff ``cutoff_hz``
(0 = off). Encoder quantisation q_res makes the raw ``ddq`` jump by ``q_res / dt^2`` (157
rad/s^2 for 0.009 degrees at 1 kHz), which ``Mbar`` turns into torque noise; the filter
divides that noise but delays the estimate by about ``1 / (2 pi cutoff_hz)``, so N_hat lags
the true N and the usable ``Mbar`` range shrinks. Typical cutoffs are 20-100 Hz at 1 kHz. The
filter acts on the whole estimate, so torque and acceleration stay aligned in time.
"""

from __future__ import annotations

import math

import numpy as np


class TimeDelayEstimator:
    """TDE of N per joint, updated when a new position sample was accepted, else held.

    Per-joint sequences in, :attr:`n_hat` a list of floats (N m).
    """

    def __init__(self, n: int):
        self.n = n
        self.reset()
        self._gain_for = (None, None)  # (rate, sample_dt) the cached filter gain is for

    def reset(self) -> None:
        self.n_hat = [0.0] * self.n

    @staticmethod
    def filter_rate(cutoff_hz) -> list:
        """``2 pi cutoff`` in rad/s per joint, infinite (no filter) where the cutoff is 0."""
        return [2.0 * math.pi * c if c > 0.0 else math.inf for c in np.asarray(cutoff_hz, float).tolist()]

    def update(self, mbar, tau_applied, ddq, sample_dt: float, rate, first: bool) -> list:
        """New estimate from the last applied torque and ``ddq``; ``first`` skips the filter.

        ``rate`` comes from :meth:`filter_rate`; the filter gain over ``sample_dt`` seconds is
        ``1 - exp(-rate sample_dt)``.
        """
        raw = [t - m * a for m, t, a in zip(mbar, tau_applied, ddq)]
        if first:
            self.n_hat = raw
        else:
            r, dt = self._gain_for
            if r is not rate or abs(sample_dt - dt) > 1e-9:  # stamps usually come evenly
                self._gain = [-math.expm1(-w * sample_dt) for w in rate]
                self._gain_for = (rate, sample_dt)
            self.n_hat = [n + g * (x - n) for n, g, x in zip(self.n_hat, self._gain, raw)]
        return self.n_hat
