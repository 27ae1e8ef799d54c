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
    Other names are ignored (a joint_states may carry more joints), or with ``strict`` an
    error (a command to a joint that is not there).

    The index is cached per distinct name list, so the per-tick cost is one comparison.
    """

    def __init__(self, joints, strict: bool = False):
        self.joints = list(joints)
        self.strict = strict
        if not self.joints or len(set(self.joints)) != len(self.joints):
            raise ValueError(f"joints must be distinct names, got {self.joints}")
        self._names: tuple | None = None
        self._index: np.ndarray | None = None
        self._order: tuple[int, ...] = ()

    def index(self, names) -> np.ndarray:
        """Indices of the configured joints in ``names``; ValueError naming what is missing."""
        self.order(names)
        return self._index

    def order(self, names) -> tuple[int, ...]:
        """As :meth:`index`, as a tuple of ints (for picking from plain sequences)."""
        names = tuple(names)
        if names != self._names:
            missing = [j for j in self.joints if j not in names]
            if missing:
                raise ValueError(f"joint(s) {missing} missing from {list(names)}")
            unknown = [j for j in names if j not in self.joints] if self.strict else ()
            if unknown:
                raise ValueError(f"unknown joint(s) {unknown}; the joints are {self.joints}")
            if len(set(names)) != len(names):
                raise ValueError(f"duplicate joint names in {list(names)}")
            self._order = tuple(names.index(j) for j in self.joints)
            self._index = np.array(self._order)
            self._names = names
        return self._order


def check_state(jmap: JointMap, names, position, velocity, stamp: float, now: float,
                timeout: float, last_stamp: float | None, effort=()) -> tuple:
    """Validate one JointState; return ``(q, dq or None, effort or None)`` for the configured
    joints, lists of floats (effort: the torque the drives report applied, N m).

    Raises ValueError with the cause: inconsistent lengths, missing joints, non-finite
    values, a stamp older than ``timeout`` s or in the future, or older than the last one.
    """
    n = len(names)
    if len(position) != n or len(velocity) not in (0, n) or len(effort) not in (0, n):
        raise ValueError(f"inconsistent lengths: {n} names, {len(position)} positions, "
                         f"{len(velocity)} velocities, {len(effort)} efforts")
    order = jmap.order(names)
    age = now - stamp
    if not math.isfinite(stamp) or age > timeout:
        raise ValueError(f"joint state is stale: {age * 1e3:.1f} ms old (limit {timeout * 1e3:.0f} ms)")
    if age < -timeout:
        raise ValueError(f"joint state stamp {-age * 1e3:.1f} ms in the future")
    if last_stamp is not None and stamp < last_stamp:
        raise ValueError(f"joint state stamp went back by {(last_stamp - stamp) * 1e3:.3f} ms")
    # Plain Python: a message's arrays are a few floats, and numpy calls cost more here.
    try:
        q = [float(position[i]) for i in order]
        dq = [float(velocity[i]) for i in order] if len(velocity) else None
        tau = [float(effort[i]) for i in order] if len(effort) else None
    except TypeError as exc:  # a message's fields are float arrays; plain lists may hold anything
        raise ValueError(f"joint state values must be numbers: {exc}") from None
    if not math.isfinite(sum(q) + (sum(dq) if dq else 0.0) + (sum(tau) if tau else 0.0)):
        for name, row in (("position", q), ("velocity", dq), ("effort", tau)):  # which one
            if row and not all(map(math.isfinite, row)):
                raise ValueError(f"non-finite {name} {row} for {jmap.joints}")
    return q, dq, tau


def check_limit(joints, x, limits, quantity: str, bound: str, unit: str) -> None:
    """ValueError naming the joint where ``|x|`` exceeds its limit (``x`` and ``limits`` one
    per joint, in ``unit``; a limit of 0 means none): a NaN first, else the largest excess. For
    example the following error ``e`` against ``tracking_error_limit``."""
    over = [j for j, (v, lim) in enumerate(zip(x, limits)) if lim and not abs(v) <= lim]
    if over:
        j = next((i for i in over if x[i] != x[i]), max(over, key=lambda i: abs(x[i]) - limits[i]))
        raise ValueError(f"{quantity} {x[j]:+.3f} {unit} on {joints[j]} over {bound} {limits[j]:g} {unit}")
