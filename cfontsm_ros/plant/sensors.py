"""Joint encoders: quantisation, optional seeded Gaussian noise, drive-style velocity."""

from __future__ import annotations

import numpy as np


class Encoder:
    """``measure(q, dt) -> q_meas`` (rad); :meth:`velocity` is what a drive reports (rad/s):
    the backward difference of the measured positions over the last period.

    ``resolution`` is the quantisation step in rad (0 = ideal), ``noise_std`` the standard
    deviation (rad) of white noise added before quantisation, drawn from ``seed``.
    """

    def __init__(self, n: int, resolution: float = 0.0, noise_std: float = 0.0, seed: int = 0):
        if resolution < 0 or noise_std < 0:
            raise ValueError(f"encoder resolution and noise must be >= 0, got {resolution}, {noise_std}")
        self.n, self.resolution, self.noise_std, self.seed = n, float(resolution), float(noise_std), seed
        self.reset()

    def reset(self) -> None:
        self._rng = np.random.default_rng(self.seed)
        self._last = self._prev = None
        self._dt = 1.0

    def measure(self, q: np.ndarray, dt: float) -> np.ndarray:
        if self.noise_std:
            q = q + self._rng.normal(0.0, self.noise_std, self.n)
        if self.resolution:
            q = np.round(q / self.resolution) * self.resolution
        self._prev, self._last, self._dt = self._last, q, dt
        return q

    def velocity(self) -> np.ndarray:
        if self._prev is None:
            return np.zeros(self.n)
        return (self._last - self._prev) / self._dt
