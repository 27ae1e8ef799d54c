"""Safety logic between messages and a controller: joint matching, input checks, modes.

No ROS here: the nodes hand in plain names, arrays and times (s) and act on the answers.
"""

from __future__ import annotations

import enum
import math

import numpy as np


class Mode(enum.Enum):
    DISABLED = "disabled"
    RUNNING = "running"
    FAULT = "fault"


class JointMap:
    """Picks the configured joints out of a message's ``name`` list, by name, never by order.

    The index is cached per distinct name list, so the per-tick cost is one fancy index.
    """

    def __init__(self, joints):
        self.joints = list(joints)
        if not self.joints or len(set(self.joints)) != len(self.joints):
            raise ValueError(f"joints must be distinct names, got {self.joints}")
        self._names: tuple | None = None
        self._index: np.ndarray | None = None

    def index(self, names) -> np.ndarray:
        """Indices of the configured joints in ``names``; ValueError naming what is missing."""
        names = tuple(names)
        if names != self._names:
            missing = [j for j in self.joints if j not in names]
            if missing:
                raise ValueError(f"joint(s) {missing} missing from {list(names)}")
            if len(set(names)) != len(names):
                raise ValueError(f"duplicate joint names in {list(names)}")
            self._index = np.array([names.index(j) for j in self.joints])
            self._names = names
        return self._index


def check_state(jmap: JointMap, names, position, velocity, stamp: float, now: float,
                timeout: float, last_stamp: float | None) -> tuple[np.ndarray, np.ndarray | None]:
    """Validate one JointState; return ``(q, dq or None)`` for the configured joints.

    Raises ValueError with the cause: inconsistent lengths, missing joints, non-finite
    values, a stamp older than ``timeout`` s or in the future, or older than the last one.
    """
    n = len(names)
    if len(position) != n or (len(velocity) not in (0, n)):
        raise ValueError(f"inconsistent lengths: {n} names, {len(position)} positions, "
                         f"{len(velocity)} velocities")
    idx = jmap.index(names)
    age = now - stamp
    if not math.isfinite(stamp) or age > timeout:
        raise ValueError(f"joint state is stale: {age * 1e3:.1f} ms old (limit {timeout * 1e3:.0f} ms)")
    if age < -timeout:
        raise ValueError(f"joint state stamp {-age * 1e3:.1f} ms in the future")
    if last_stamp is not None and stamp < last_stamp:
        raise ValueError(f"joint state stamp went back by {(last_stamp - stamp) * 1e3:.3f} ms")
    q = np.asarray(position, float)[idx]
    if not np.isfinite(q).all():
        raise ValueError(f"non-finite position {q.tolist()} for {jmap.joints}")
    dq = None
    if len(velocity):
        dq = np.asarray(velocity, float)[idx]
        if not np.isfinite(dq).all():
            raise ValueError(f"non-finite velocity {dq.tolist()} for {jmap.joints}")
    return q, dq


class LoopStats:
    """Rolling statistics of a periodic loop: achieved rate, period and compute percentiles,
    overruns (ticks whose compute took longer than the period). Times in seconds."""

    def __init__(self, period: float, window: int = 2000):
        self.period = period
        self._periods = np.zeros(window)
        self._compute = np.zeros(window)
        self._i = 0
        self.count = 0
        self.overruns = 0
        self._last_start: float | None = None

    def tick(self, start: float, end: float) -> None:
        w = self._periods.size
        if self._last_start is not None:
            self._periods[self._i % w] = start - self._last_start
        self._compute[self._i % w] = end - start
        self._last_start = start
        self._i += 1
        self.count += 1
        if end - start > self.period:
            self.overruns += 1

    def summary(self) -> dict:
        n = min(self._i, self._periods.size)
        if n < 2:
            return {"rate_hz": 0.0, "period_p50_ms": 0.0, "period_p99_ms": 0.0,
                    "compute_p99_us": 0.0, "overruns": self.overruns, "ticks": self.count}
        p = self._periods[:n] if self._i <= self._periods.size else self._periods
        c = self._compute[:n] if self._i <= self._compute.size else self._compute
        p = p[p > 0]
        return {"rate_hz": float(1.0 / np.mean(p)), "period_p50_ms": float(np.percentile(p, 50) * 1e3),
                "period_p99_ms": float(np.percentile(p, 99) * 1e3),
                "compute_p99_us": float(np.percentile(c, 99) * 1e6),
                "overruns": self.overruns, "ticks": self.count}
