"""The five control laws on B columns at once (numpy, lockstep): the batched form of
:mod:`cfontsm_ros.control.controllers`, for evaluating gain sets on families of plants.

The per-tick form in ``control/`` is the law the nodes run and the reference; this one repeats
its arithmetic, operation for operation, with arrays of shape (2, B) (joints by columns) in
place of lists of floats, so that every column computes what one scalar controller would given
the same samples. ``test/test_lockstep.py`` checks the two equal to 1e-12 N m on every step of
whole runs. Each column has its own gain set: the gains are taken from scalar controllers built
(and validated) from them. Only evenly stamped samples (every ``dt``, as the offline simulator
gives) are handled: the differentiator's gap rules never apply there.
"""

from __future__ import annotations

import math

import numpy as np

from ..control import CONTROLLERS, make_controller
from ..control.controllers import CFONTSM, PID, TDCPD, FONTSMDerivative, FONTSMIntegral
from ..control.fractional import DEFAULT_HORIZON, DEFAULT_TOL, DEFAULT_WINDOW, coefficients, mode_rates
from ..control.gains import validate
from ..control.tde import TimeDelayEstimator

_TERMS = {CFONTSM: ("derivative", "integral"), FONTSMIntegral: ("integral",),
          FONTSMDerivative: ("derivative",), TDCPD: (), PID: ()}
_TERM_GAINS = {CFONTSM: {"derivative": ("a1", "lambda1", "b1"), "integral": ("a2", "lambda2", "b2")},
               FONTSMIntegral: {"integral": ("a", "lambda", "b")},
               FONTSMDerivative: {"derivative": ("a", "lambda", "b")}}


def _sig(x: np.ndarray, b) -> np.ndarray:
    return np.copysign(np.abs(x) ** b, x)


class BatchGL:
    """:class:`~cfontsm_ros.control.fractional.GrunwaldLetnikov` on S signals, each with its
    own order and scale; one state row per signal, ``[x_out, window oldest..newest, modes]``,
    updated as the scalar operator updates its flat state."""

    def __init__(self, orders: np.ndarray, scales: np.ndarray, dt: float, window: int = DEFAULT_WINDOW,
                 tol: float = DEFAULT_TOL, horizon: int = DEFAULT_HORIZON):
        self.nw = window
        self._rates = mode_rates(window, tol, horizon)
        cache = {}
        for key in zip(orders.tolist(), scales.tolist()):
            if key not in cache:
                cache[key] = coefficients(key[0], key[1], dt, window, tol, horizon)
        self._coef = np.stack([cache[key] for key in zip(orders.tolist(), scales.tolist())], axis=1)
        self._w0 = self._coef[0, :, window].copy()
        self._w0_rate = self._coef[1, :, window].copy()
        self._state = np.zeros((orders.size, self._coef.shape[2]))
        self.reset()

    def reset(self) -> None:
        self._state[:] = 0.0
        self._last = np.zeros(self._state.shape[0])

    def step(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """One sample per signal (S,); returns (outputs, rates)."""
        st, nw = self._state, self.nw
        modes = st[:, nw + 1:]
        modes *= self._rates
        modes += st[:, :1]
        st[:, :nw - 1] = st[:, 1:nw]
        st[:, nw - 1] = self._last
        history = np.einsum("csk,sk->cs", self._coef, st)
        self._last = x
        return history[0] + self._w0 * x, history[1] + self._w0_rate * x


class BatchController:
    """Controller ``kind`` with one gain set per column (each a mapping as
    :func:`~cfontsm_ros.control.make_controller` takes, torque limit included)."""

    def __init__(self, kind: str, gain_sets: list, dt: float):
        make_controller(kind, gain_sets[0], 2, dt)  # the kind, dt and one set checked as a controller would
        self._cls = CONTROLLERS[kind]
        checked = [validate(self._cls.GAINS, g, 2) for g in gain_sets]
        self.kind, self.dt, self.n = kind, float(dt), len(checked)
        self.g = {k: np.ascontiguousarray(np.array([c[k] for c in checked]).T) for k in checked[0]}  # (2, B)
        self._high = self.g["torque_limit"]
        self._low = -self._high
        self._terms = _TERMS[self._cls]
        if self._terms:
            names = _TERM_GAINS[self._cls]
            b = {t: self.g[names[t][2]] for t in self._terms}
            self._b = np.stack([b[t] for t in self._terms])  # (T, 2, B)
            orders = np.stack([self.g[names[t][1]] - (1.0 if t == "integral" else 0.0) for t in self._terms])
            scales = np.stack([self.g[names[t][0]] for t in self._terms])
            self._bank = BatchGL(orders.ravel(), scales.ravel(), dt)  # the defaults, as Manifold's
        if issubclass(self._cls, TDCPD) or self._terms:
            self._rate = np.array([TimeDelayEstimator.filter_rate(c["tde_cutoff_hz"]) for c in checked]).T.copy()
        self.reset()

    def reset(self) -> None:
        z = np.zeros((2, self.n))
        self._tau, self.saturated = z, np.zeros((2, self.n), bool)
        self._count, self._spacing, self._t = 0, 0.0, 0.0
        self._dq, self._ddq, self._q = z, z, z
        self._n_hat, self._estimated, self._gain_dt = z, False, None
        self._i = z
        self._offset = None
        if self._terms:
            self._bank.reset()

    def update(self, t: float, q, q_d, dq_d, ddq_d) -> tuple[np.ndarray, np.ndarray]:
        """One period: the clamped torques (2, B) and, per column, whether its inputs and its
        unclamped torque were finite (where a scalar controller raises a ControlError)."""
        ok = np.isfinite(q).all(axis=0)
        self._differentiate(t, q)
        e = q_d - q
        de = dq_d - self._dq
        raw = self._law(e, de, ddq_d)
        ok &= np.isfinite(raw).all(axis=0)
        tau = np.minimum(np.maximum(raw, self._low), self._high)
        self.saturated = raw != tau
        self._tau = tau
        return tau, ok

    def _differentiate(self, t, q) -> None:
        """:class:`~cfontsm_ros.control.differentiator.Differentiator` on even samples."""
        if self._count:
            spacing = t - self._t
            v = (q - self._q) / spacing
            if self._count >= 2:
                self._ddq = (v - self._dq) * (2.0 / (t - self._t_prev))
            self._dq, self._spacing = v, spacing
        self._t_prev, self._t, self._q = self._t, t, q
        self._count = min(self._count + 1, 3)

    def _estimate(self) -> np.ndarray:
        """:class:`~cfontsm_ros.control.tde.TimeDelayEstimator` as ``_TDEController`` runs it."""
        if self._count == 3:
            raw = self._tau - self.g["mbar"] * self._ddq
            if not self._estimated:
                self._n_hat, self._estimated = raw, True
            else:
                if self._gain_dt is None or abs(self._spacing - self._gain_dt) > 1e-9:
                    dt = self._spacing
                    self._gain = np.array([[-math.expm1(-w * dt) for w in row] for row in self._rate.tolist()])
                    self._gain_dt = dt
                self._n_hat = self._n_hat + self._gain * (raw - self._n_hat)
        return self._n_hat

    def _law(self, e, de, ddq_d):
        g = self.g
        if self._cls is PID:
            free = ~(self.saturated & (np.sign(e) == np.sign(self._tau)))  # integrate unless winding up
            i = np.where(free, self._i + g["ki"] * e * self.dt, self._i)
            self._i = i = np.minimum(np.maximum(i, -g["i_clamp"]), g["i_clamp"])
            return g["kp"] * e + i + g["kd"] * de
        n_hat = self._estimate()
        if self._cls is TDCPD:
            return n_hat + g["mbar"] * (ddq_d + g["kd"] * de + g["kp"] * e)
        if self._offset is None:  # the Caputo offset of the derivative term, as Manifold keeps it
            self._offset = np.zeros_like(self._b)
            if self._terms[0] == "derivative":
                self._offset[0] = _sig(e, self._b[0])
        x = _sig(e, self._b) - self._offset
        y, rate = (a.reshape(self._b.shape) for a in self._bank.step(x.ravel()))
        if len(self._terms) == 2:
            y, rate = y[0] + y[1], rate[0] + rate[1]
        else:
            y, rate = y[0], rate[0]
        s = de + y
        reach = g["k1"] * s + g["k2"] * _sig(s, g["gamma"])
        return n_hat + g["mbar"] * (ddq_d + rate + reach)
