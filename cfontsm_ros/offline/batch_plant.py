"""B plants, their actuators and encoders advanced in lockstep through numpy: the batched
form of :class:`~cfontsm_ros.plant.CableDrivenArm`, :class:`~cfontsm_ros.plant.Actuator` and
:class:`~cfontsm_ros.plant.Encoder`, for evaluating a gain set on a family of plants.

Each is built from the scalar objects (one per plant) and computes what they compute, with the
same operations in the same order, column by column: arrays are (2, B), joints by plants (rad,
rad/s, N m). ``test/test_lockstep.py`` checks them against the scalar forms.
"""

from __future__ import annotations

import math

import numpy as np

from ..plant import Actuator, CableDrivenArm, Encoder


def _column(values) -> np.ndarray:
    return np.ascontiguousarray(np.array(values, float).T)  # B rows of 2 -> (2, B); strided operands cost 2-5x


class BatchArm:
    """The cable-driven arm's eqs., RK4 with the plants' substeps, on B plants at once.

    The disturbance of each plant is sampled up front at the step start times it would see
    (``tau_d`` held over each step, as the scalar plant does).
    """

    def __init__(self, plants: list[CableDrivenArm], dt: float, steps: int):
        if len({p.substeps for p in plants}) != 1:
            raise ValueError("the plants of one batch must have one number of substeps")
        self.substeps = plants[0].substeps
        c = [p.cable for p in plants]
        k = [p.arm.constants() for p in plants]
        self._ks, self._ds = _column([x.Ks for x in c]), _column([x.Ds for x in c])
        self._fc, self._fv = _column([x.Fc for x in c]), _column([x.Fv for x in c])
        self._dm, self._ij = _column([x.Dm for x in c]), 1.0 / _column([x.J for x in c])
        self._iv = np.array([1.0 / x.v_eps for x in c])
        self._m22, self._m11_0, self._p, self._g1, self._g2 = (
            np.array([x[name] for x in k]) for name in ("m22", "m11_0", "p", "g1", "g2"))
        # the plant's clock: t accumulates dt per step, as CableDrivenArm.step does
        t = np.concatenate(([0.0], np.cumsum(np.full(steps - 1, dt)))) + plants[0].t
        zero = np.zeros((steps, 2))
        self._td = np.stack([p.disturbance.sample(t) if p.disturbance is not None else zero
                             for p in plants], axis=2)  # (steps, 2, B)
        b = len(plants)
        self.x = np.ascontiguousarray(np.array([p.state for p in plants]).T).reshape(4, 2, b)  # q, dq, th, dth
        self.k = 0
        self._2p, self._neg_p = 2.0 * self._p, -self._p
        self._joint = [np.empty((2, b)) for _ in range(3)]
        self._plant = [np.empty(b) for _ in range(7)]
        self._stages = [np.empty((4, 2, b)) for _ in range(4)]
        self._y = np.empty((4, 2, b))

    @property
    def q(self) -> np.ndarray:
        return self.x[0]

    def _f(self, x, tm, td, out):
        """The state derivative into ``out`` (4, 2, B), with the scalar form's operations in
        its order; in place, since on few plants numpy's cost is per call."""
        q, dq, th, dth = x
        ts, r, a = self._joint
        c2, h, m12, m11, g12, det, w = self._plant
        np.subtract(th, q, out=ts)
        ts *= self._ks
        np.subtract(dth, dq, out=a)
        a *= self._ds
        ts += a
        q1, q2 = q
        dq1, dq2 = dq
        np.cos(q2, out=c2)
        np.multiply(self._p, c2, out=m12)
        m12 += self._m22                      # m22 + p c2
        np.multiply(self._2p, c2, out=m11)
        m11 += self._m11_0
        m11 += self._m22                      # m11_0 + 2 p c2 + m22
        np.sin(q2, out=h)
        h *= self._neg_p                      # -p sin q2
        np.add(q1, q2, out=g12)
        np.cos(g12, out=g12)
        g12 *= self._g2
        r1, r2 = r
        np.multiply(dq1, 2.0, out=w)
        w += dq2
        np.multiply(h, w, out=w)
        w *= dq2
        np.subtract(ts[0], w, out=r1)         # ts1 - h (2 dq1 + dq2) dq2
        np.cos(q1, out=w)
        np.multiply(self._g1, w, out=w)
        r1 -= w
        r1 -= g12
        np.multiply(h, dq1, out=w)
        w *= dq1
        np.add(ts[1], w, out=r2)              # ts2 + h dq1 dq1
        r2 -= g12
        np.multiply(dq, self._iv, out=a)
        np.tanh(a, out=a)
        a *= self._fc
        r -= a
        np.multiply(self._fv, dq, out=a)
        r -= a
        r -= td
        np.multiply(m11, self._m22, out=det)
        np.multiply(m12, m12, out=w)
        det -= w
        o1, o2 = out[1]
        np.multiply(self._m22, r1, out=o1)
        np.multiply(m12, r2, out=w)
        o1 -= w
        o1 /= det
        np.multiply(m11, r2, out=o2)
        np.multiply(m12, r1, out=w)
        o2 -= w
        o2 /= det
        out[0], out[2] = dq, dth
        o = out[3]
        np.subtract(tm, ts, out=o)
        np.multiply(self._dm, dth, out=a)
        o -= a
        o *= self._ij
        return out

    def step(self, tau_m: np.ndarray, dt: float) -> None:
        """Advance every plant dt seconds with its column of ``tau_m`` (N m) held."""
        f, td, h = self._f, self._td[self.k], dt / self.substeps
        hh, h6 = 0.5 * h, h / 6.0
        x, (k1, k2, k3, k4), y = self.x, self._stages, self._y
        for _ in range(self.substeps):
            f(x, tau_m, td, k1)
            np.multiply(k1, hh, out=y)
            y += x
            f(y, tau_m, td, k2)
            np.multiply(k2, hh, out=y)
            y += x
            f(y, tau_m, td, k3)
            np.multiply(k3, h, out=y)
            y += x
            f(y, tau_m, td, k4)
            np.add(k2, k3, out=y)             # x + h6 (k1 + 2 (k2 + k3) + k4)
            y *= 2.0
            np.add(k1, y, out=y)
            y += k4
            y *= h6
            x += y
        self.k += 1


class BatchActuator:
    """The actuators of B plants: limit, then each one's delay (periods) and lag."""

    def __init__(self, actuators: list[Actuator], dt: float):
        self._limit = _column([a.limit for a in actuators])
        self._delay = np.array([a.delay_steps if a.mode == "delay" else 0 for a in actuators])
        lagged = [a.mode == "lag" or a.mode == "delay" and a.lag_s > 0 for a in actuators]
        self._lagged = np.array(lagged)
        self._gain = np.array([1.0 - math.exp(-dt / a.lag_s) if on else 0.0 for a, on in zip(actuators, lagged)])
        self._queue = np.zeros((int(self._delay.max()) + 1,) + self._limit.shape)
        self._held = np.zeros_like(self._limit)
        self._columns = np.arange(len(actuators))
        self._k = 0

    def apply(self, tau_cmd: np.ndarray) -> np.ndarray:
        tau = np.minimum(np.maximum(tau_cmd, -self._limit), self._limit)
        n = len(self._queue)
        self._queue[self._k % n] = tau
        tau = self._queue[(self._k - self._delay) % n, :, self._columns].T  # zeros before the first
        self._k += 1
        if self._lagged.any():
            self._held = self._held + self._gain * (tau - self._held)
            tau = np.where(self._lagged, self._held, tau)
        return tau


class BatchEncoder:
    """The encoders of B plants: each one's seeded noise (drawn up front, the same stream as
    its scalar form's), then quantisation."""

    def __init__(self, encoders: list[Encoder], steps: int):
        self._noise = np.zeros((steps, 2, len(encoders)))
        for i, e in enumerate(encoders):
            if e.noise_std:  # Encoder draws n per measurement from default_rng(seed), as here
                self._noise[:, :, i] = np.random.default_rng(e.seed).normal(0.0, e.noise_std, (steps, e.n))
        res = np.array([e.resolution for e in encoders])
        self._quantised = res > 0
        self._res = np.where(self._quantised, res, 1.0)
        self._k = 0

    def measure(self, q: np.ndarray) -> np.ndarray:
        q = q + self._noise[self._k]
        self._k += 1
        return np.where(self._quantised, np.round(q / self._res) * self._res, q)
