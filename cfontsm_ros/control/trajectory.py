"""Reference trajectories with continuous acceleration.

``sample(t) -> (q_d, dq_d, ddq_d)`` in rad, rad/s, rad/s^2; ``t`` a scalar (arrays of shape
(n,)) or an array of K times (arrays of shape (K, n)). ``at(t)`` is the same at one time
``t`` (s, a float) as three lists of n floats: what the 1 kHz loop calls. ``Sinusoids``,
``Spline`` and ``BlendIn`` compute it in plain Python (on a few joints numpy's per-call cost
is most of the work); the others convert ``sample``.
"""

from __future__ import annotations

import math
from bisect import bisect_right
from functools import cached_property
from pathlib import Path

# make_interp_spline at import: scipy.interpolate loaded by the first trajectory callback would
# hold the control loop for the whole import (a tenth of a second or more)
import numpy as np
from scipy.interpolate import make_interp_spline


class Trajectory:
    """Base: :meth:`at` from ``sample``, for the trajectories that have no faster one."""

    def at(self, t: float) -> tuple[list, list, list]:
        """``(q_d, dq_d, ddq_d)`` at ``t`` (s) as lists of floats (rad, rad/s, rad/s^2)."""
        q, dq, ddq = self.sample(float(t))
        return q.tolist(), dq.tolist(), ddq.tolist()


class Sinusoids(Trajectory):
    """``q_d = offset + sum_i A_i sin(2 pi f_i t + phi_i)``, per joint."""

    def __init__(self, components, offset=0.0, n: int = 2):
        self.offset = np.broadcast_to(np.asarray(offset, float), (n,))
        self._c = [(np.broadcast_to(np.asarray(c["amplitude"], float), (n,)),
                    2 * np.pi * np.broadcast_to(np.asarray(c["frequency_hz"], float), (n,)),
                    np.broadcast_to(np.asarray(c.get("phase", 0.0), float), (n,)))
                   for c in components]
        self._offset = self.offset.tolist()
        self._scalar = [(a.tolist(), w.tolist(), p.tolist()) for a, w, p in self._c]

    def at(self, t: float) -> tuple[list, list, list]:
        n = len(self._offset)
        q, dq, ddq = list(self._offset), [0.0] * n, [0.0] * n
        for a, w, phase in self._scalar:
            for j in range(n):
                arg = w[j] * t + phase[j]
                s = a[j] * math.sin(arg)
                q[j] += s
                dq[j] += a[j] * w[j] * math.cos(arg)
                ddq[j] -= w[j] * w[j] * s
        return q, dq, ddq

    def sample(self, t):
        t = np.asarray(t, float)[..., None]
        q, dq, ddq = self.offset + 0.0 * t, 0.0 * t, 0.0 * t
        for a, w, phase in self._c:
            arg = w * t + phase
            s, c = np.sin(arg), np.cos(arg)
            q, dq, ddq = q + a * s, dq + a * w * c, ddq - a * w**2 * s
        return q, dq, ddq


def sampled_peaks(trajectory, duration: float = 120.0, dt: float = 1e-3) -> tuple[np.ndarray, np.ndarray]:
    """The largest ``|dq_d|`` and ``|ddq_d|`` per joint (rad/s, rad/s^2) of ``trajectory`` over
    its first ``duration`` s, sampled every ``dt`` s (a few seconds of sampling, at start-up)."""
    _, dq, ddq = trajectory.sample(np.arange(0.0, duration, dt))
    return np.abs(dq).max(axis=0), np.abs(ddq).max(axis=0)


def Sinusoid(amplitude, frequency_hz, phase=0.0, offset=0.0):
    """One sinusoid per joint."""
    a = np.asarray(amplitude, float)
    return Sinusoids([dict(amplitude=a, frequency_hz=frequency_hz, phase=phase)], offset, a.size)


def _min_jerk(u, duration: float):
    """The minimum-jerk profile ``10 u^3 - 15 u^4 + 6 u^5`` at phase ``u`` in [0, 1] (a float or
    an array) of a move lasting ``duration`` s, and its first two time derivatives."""
    return (u**3 * (10 - 15 * u + 6 * u**2), 30 * u**2 * (1 - u) ** 2 / duration,
            60 * u * (1 - u) * (1 - 2 * u) / duration**2)


class MinimumJerk(Trajectory):
    """Point to point through ``waypoints`` (rad, one row per point), each move taking
    ``move_s`` seconds on the minimum-jerk profile ``10 u^3 - 15 u^4 + 6 u^5`` (rest to rest),
    followed by ``dwell_s`` at rest; holds the last point."""

    def __init__(self, waypoints, move_s: float, dwell_s: float = 0.0):
        self.points = np.asarray(waypoints, float)
        if self.points.ndim != 2 or len(self.points) < 2:
            raise ValueError("min_jerk needs at least two waypoints, each one value per joint")
        if not move_s > 0 or dwell_s < 0:
            raise ValueError(f"min_jerk needs move_s > 0 and dwell_s >= 0, got {move_s}, {dwell_s}")
        self.move_s, self.dwell_s = float(move_s), float(dwell_s)

    def sample(self, t):
        t = np.asarray(t, float)[..., None]
        period = self.move_s + self.dwell_s
        seg = np.clip(np.floor(t / period).astype(int), 0, len(self.points) - 2)
        u = np.clip((t - seg * period) / self.move_s, 0.0, 1.0)
        u = np.where(t >= (len(self.points) - 1) * period, 1.0, u)
        p0, d = self.points[seg[..., 0]], np.diff(self.points, axis=0)[seg[..., 0]]
        s, ds, dds = _min_jerk(u, self.move_s)
        return p0 + d * s, d * ds, d * dds


def _header_lines(path) -> int:
    first = Path(path).read_text().lstrip().split("\n", 1)[0]
    try:
        [float(x) for x in first.split(",")]
        return 0
    except ValueError:
        return 1



class Spline(Trajectory):
    """Through ``positions`` (rad, one row per point) at ``times`` (s, increasing), starting
    with velocity ``v0`` and acceleration ``a0`` and ending at rest: a quintic spline, so the
    acceleration is continuous, also where it joins the motion before it. Holds the end."""

    def __init__(self, times, positions, v0, a0):
        t = np.asarray(times, float)
        p = np.asarray(positions, float)
        if t.ndim != 1 or len(t) < 2 or p.shape[0] != len(t) or np.any(np.diff(t) <= 0):
            raise ValueError("spline needs >= 2 points with strictly increasing times")
        n = p.shape[1]
        zero = np.zeros(n)
        if len(t) < 3:  # make_interp_spline(k=5) with 4 end conditions needs 2 more knots
            t = np.linspace(t[0], t[-1], 3)
            p = np.vstack([p[0], 0.5 * (p[0] + p[-1]), p[-1]])
        bc = ([(1, np.asarray(v0, float)), (2, np.asarray(a0, float))], [(1, zero), (2, zero)])
        self._s = make_interp_spline(t, p, k=5, bc_type=bc)
        self.t0, self.t1 = float(t[0]), float(t[-1])
        # Per piece (between two distinct knots) and joint, the quintic's Taylor coefficients
        # at the piece's left end, ascending, and those of its two derivatives: (pieces, n, k).
        knots = np.unique(self._s.t)
        self._left, self._width = knots[:-1].tolist(), np.diff(knots)
        c = np.stack([self._s(knots[:-1], nu) / math.factorial(nu) for nu in range(6)], axis=-1)
        self._c0 = c
        self._c1 = c[..., 1:] * np.arange(1, 6)
        self._c2 = self._c1[..., 1:] * np.arange(1, 5)

    @cached_property
    def _pieces(self) -> list:
        """For at(): the coefficients as lists, per piece a (c, c1, c2) per joint (built on the
        first call: an offline run that only samples never needs them)."""
        return [list(zip(*rows)) for rows in zip(self._c0.tolist(), self._c1.tolist(), self._c2.tolist())]

    def sample(self, t):
        tt = np.clip(np.asarray(t, float), self.t0, self.t1)
        moving = (np.asarray(t) < self.t1)[..., None]
        return self._s(tt), self._s(tt, 1) * moving, self._s(tt, 2) * moving

    def peaks(self, samples: int = 64) -> tuple[np.ndarray, np.ndarray]:
        """The largest ``|dq_d|`` and ``|ddq_d|`` per joint (rad/s, rad/s^2) over ``samples``
        points per piece, both ends included (a quintic's peaks are smooth)."""
        x = (self._width[:, None] * np.linspace(0.0, 1.0, samples))[:, None, :]  # (pieces, 1, samples), s
        out = []
        for c in (self._c1, self._c2):  # Horner, over every piece and sample at once
            c = c[..., None]  # (pieces, n, k, 1): samples innermost, where numpy is fast
            y = c[:, :, -1]
            for k in range(c.shape[2] - 2, -1, -1):
                y = y * x + c[:, :, k]
            out.append(np.abs(y).max(axis=(0, 2)))
        return out[0], out[1]

    def at(self, t: float) -> tuple[list, list, list]:
        tt = min(max(t, self.t0), self.t1)
        i = min(max(bisect_right(self._left, tt) - 1, 0), len(self._pieces) - 1)
        x = tt - self._left[i]
        q = [_horner(c, x) for c, _, _ in self._pieces[i]]
        if t >= self.t1:  # at rest at the end
            return q, [0.0] * len(q), [0.0] * len(q)
        return q, [_horner(c1, x) for _, c1, _ in self._pieces[i]], [_horner(c2, x) for _, _, c2 in self._pieces[i]]


def _horner(c: list, x: float) -> float:
    """``sum_k c[k] x^k``."""
    y = 0.0
    for a in reversed(c):
        y = y * x + a
    return y


class CsvTrajectory(Spline):
    """Positions from a CSV file of columns ``t, q1, q2, ...`` (s, rad; a header line is
    allowed), through the quintic :class:`Spline` from rest to rest (the acceleration is
    continuous, zero at both ends); holds the ends."""

    def __init__(self, path):
        data = np.loadtxt(Path(path), delimiter=",", comments="#", ndmin=2,
                          skiprows=_header_lines(path))
        if data.shape[0] < 2 or data.shape[1] < 2 or np.any(np.diff(data[:, 0]) <= 0):
            raise ValueError(f"{path}: need >= 2 rows of t, q1, ..., with increasing t")
        rest = np.zeros(data.shape[1] - 1)
        super().__init__(data[:, 0], data[:, 1:], rest, rest)


class BlendIn(Trajectory):
    """Start ``trajectory`` smoothly from rest at ``q_start`` (rad): over ``ramp_s`` seconds
    from ``t0`` the reference moves from ``q_start`` onto the trajectory with a minimum-jerk
    weight, so position, velocity and acceleration are continuous (zero velocity and
    acceleration at ``t0``)."""

    def __init__(self, trajectory, q_start, t0: float, ramp_s: float):
        self.traj, self.q0 = trajectory, np.asarray(q_start, float)
        self.t0, self.ramp = float(t0), max(float(ramp_s), 1e-9)
        self._q0 = self.q0.tolist()

    def sample(self, t):
        q, dq, ddq = self.traj.sample(t)
        if isinstance(t, (float, int)) and t >= self.t0 + self.ramp:  # blended in: the trajectory
            return q, dq, ddq
        u = np.clip((np.asarray(t, float) - self.t0) / self.ramp, 0.0, 1.0)[..., None]
        w, dw, ddw = _min_jerk(u, self.ramp)
        d = q - self.q0
        return self.q0 + w * d, dw * d + w * dq, ddw * d + 2 * dw * dq + w * ddq

    def at(self, t: float) -> tuple[list, list, list]:
        q, dq, ddq = self.traj.at(t)
        if t >= self.t0 + self.ramp:
            return q, dq, ddq
        w, dw, ddw = _min_jerk(min(max((t - self.t0) / self.ramp, 0.0), 1.0), self.ramp)
        d = [a - b for a, b in zip(q, self._q0)]
        return ([b + w * x for b, x in zip(self._q0, d)], [dw * x + w * v for x, v in zip(d, dq)],
                [ddw * x + 2 * dw * v + w * a for x, v, a in zip(d, dq, ddq)])
