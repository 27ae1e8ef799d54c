"""Reference trajectories: ``sample(t) -> (q_d, dq_d, ddq_d)`` in rad, rad/s, rad/s^2."""

from __future__ import annotations

import numpy as np


class Sinusoid:
    """``q_d = offset + amplitude sin(2 pi f t + phase)`` per joint."""

    def __init__(self, amplitude, frequency_hz, phase=0.0, offset=0.0):
        self.amplitude = np.asarray(amplitude, float)
        self.w = 2.0 * np.pi * np.asarray(frequency_hz, float)
        self.phase = np.broadcast_to(np.asarray(phase, float), self.amplitude.shape)
        self.offset = np.broadcast_to(np.asarray(offset, float), self.amplitude.shape)

    def sample(self, t: float):
        arg = self.w * t + self.phase
        s, c = np.sin(arg), np.cos(arg)
        a = self.amplitude
        return self.offset + a * s, a * self.w * c, -a * self.w**2 * s
