"""Rolling statistics of a periodic loop: rate, period jitter, compute time, overruns."""

from __future__ import annotations

import math

import numpy as np


class LoopStats:
    """Rolling statistics of a periodic loop over the last ``window`` ticks (times in s):
    achieved rate, period p50/p99/max and p99 deviation from the nominal period, compute time
    (tick start to output ready) and whole-tick time p99, overruns (ticks longer than the
    period), and optionally the input-to-output latency."""

    def __init__(self, period: float, window: int = 10000):
        self.period = period
        self._buf = np.full((window, 4), np.nan)  # period, compute, tick, latency
        self._i = 0
        self.count = 0
        self.overruns = 0
        self._last_start: float | None = None

    def tick(self, start: float, ready: float, end: float, latency: float = math.nan) -> None:
        row = self._buf[self._i % len(self._buf)]
        row[0] = start - self._last_start if self._last_start is not None else math.nan
        row[1], row[2], row[3] = ready - start, end - start, latency
        self._last_start = start
        self._i += 1
        self.count += 1
        self.overruns += end - start > self.period

    def summary(self) -> dict:
        b = self._buf[: min(self._i, len(self._buf))]
        out = {"ticks": self.count, "overruns": self.overruns}

        def pct(col, q, scale):
            v = b[:, col][np.isfinite(b[:, col])]
            return float(np.percentile(v, q) * scale) if v.size else 0.0

        p = b[:, 0][np.isfinite(b[:, 0])]
        out.update(
            rate_hz=float(1.0 / p.mean()) if p.size else 0.0,
            period_p50_ms=pct(0, 50, 1e3), period_p99_ms=pct(0, 99, 1e3), period_max_ms=pct(0, 100, 1e3),
            period_dev_p99_us=float(np.percentile(np.abs(p - self.period), 99) * 1e6) if p.size else 0.0,
            compute_p50_us=pct(1, 50, 1e6), compute_p99_us=pct(1, 99, 1e6), tick_p99_us=pct(2, 99, 1e6),
            latency_p50_ms=pct(3, 50, 1e3), latency_p99_ms=pct(3, 99, 1e3))
        return out
