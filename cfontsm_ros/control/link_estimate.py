"""The link angle from the motor side, where only the motors' encoders measure (MIT actuators).

The cable deflects by ``delta = th - q`` under its torque ``tau_s = Ks delta + Ds d(delta)/dt``,
and the motor side says what that torque is: ``tau_s = tau_m - J ddth - Dm dth``. So

    q_hat = th - delta_hat,   (Ks + Ds s) delta_hat = Q(s) [tau_m - (J s^2 + Dm s) th]

with ``Q`` a second-order low-pass (cutoff ``cutoff_hz``, damping 0.7) on both the torque and the
motor angle, a disturbance observer on the motor. Without ``Q`` the command would reach
``q_hat`` at once (``-tau_m / Ks`` where the motor term lags), and a controller that
differentiates ``q_hat`` twice (TDE) feeds its own output back through ``Mbar / (Ks dt^2)``: it
diverges within a fraction of a second. Below the cutoff the motor term cancels the command's
share and ``q_hat`` follows the link; above it ``delta_hat`` is filtered.

The filters are state-variable filters integrated over each sample's own interval (the time
between stamps, in substeps of at most 1 ms; the motor angle taken as moving linearly from
one sample to the next, the torque as held), so uneven samples, as a loaded loop takes them,
keep ``J ddth`` right. Units: rad, rad/s, N m, s (joint side: the motor angle over the
transmission ratio); ``J`` in kg m^2, ``Dm`` and ``Ds`` in N m s/rad, ``Ks`` in N m/rad, one per
joint. Plain Python per sample, as the 1 kHz loops call it.
"""

from __future__ import annotations

import math

import numpy as np

ZETA = 0.7
MAX_SUBSTEP = 1e-3  # s


class LinkEstimator:
    """``update(t, th, tau_m, dth) -> (q_hat, dq_hat)`` per sample, lists of n floats;
    ``tau_m`` is the torque that acted since the sample before (held over that interval)."""

    def __init__(self, J, Dm, Ks, Ds, cutoff_hz: float):
        per_joint = [np.broadcast_to(np.asarray(v, float), np.shape(Ks)).tolist() for v in (J, Dm, Ks, Ds)]
        self.J, self.Dm, self.Ks, self.Ds = per_joint
        if not (min(self.J) > 0 and min(self.Ks) > 0 and min(self.Dm) >= 0 and min(self.Ds) >= 0):
            raise ValueError(f"link estimate: need J > 0, Ks > 0, Dm >= 0, Ds >= 0, got J {self.J}, Dm {self.Dm}, "
                             f"Ks {self.Ks}, Ds {self.Ds}")
        if not 0 < cutoff_hz <= 200:
            raise ValueError(f"link estimate: cutoff_hz = {cutoff_hz}: must be in (0, 200] Hz")
        self.cutoff_hz, self.n = float(cutoff_hz), len(self.Ks)
        self._w = 2 * math.pi * cutoff_hz
        self.reset()

    def reset(self) -> None:
        """Forget the history: the next sample starts the filters at rest there."""
        self.started = False
        self.delta = [0.0] * self.n

    def _start(self, t, th, tau) -> None:
        """At rest at motor angle ``th`` held by ``tau``: the cable deflected by ``tau / Ks``."""
        self._t, self._th = t, list(th)
        self._x = [list(th), [0.0] * self.n]    # Q th and its rate
        self._y = [list(tau), [0.0] * self.n]   # Q tau_m and its rate
        self.delta = [a / k for a, k in zip(tau, self.Ks)]
        self._tau_s = list(tau)                 # the cable torque estimate (N m), Q-filtered
        self._rate = [0.0] * self.n             # d(delta_hat)/dt over the last interval
        self.started = True

    def update(self, t: float, th, tau_m, dth=None) -> tuple[list, list | None]:
        """One sample at ``t`` (s): motor angles ``th`` (rad), the torque ``tau_m`` (N m) that acted
        since the last sample, optionally the motor velocity ``dth`` (rad/s, measured); returns
        ``(q_hat, dq_hat)``, ``dq_hat = dth - d(delta_hat)/dt`` (None without ``dth``). A sample
        no newer than the last one advances nothing."""
        if not self.started:
            self._start(t, th, tau_m)
        elif t > self._t:
            self._advance(t - self._t, th, tau_m)
            self._t, self._th = t, list(th)
        q = [x - d for x, d in zip(th, self.delta)]
        return q, None if dth is None else [v - r for v, r in zip(dth, self._rate)]

    def _advance(self, dt: float, th, tau) -> None:
        """The filters over ``dt`` s, the motor angle moving linearly from the last sample's to
        ``th``, ``tau`` held: the trapezoidal rule (Tustin's, A-stable, second order) in
        substeps, each 2-state filter solved in closed form."""
        steps = max(1, math.ceil(dt / MAX_SUBSTEP))
        h, w = dt / steps, self._w
        k2, k1 = w * w, 2 * ZETA * w
        # x' = A x + B u, A = [[0, 1], [-k2, -k1]], B = [0, k2]: (I - h A / 2) x+ = (I + h A / 2) x + h B u_mean
        det = 1.0 + 0.5 * h * k1 + 0.25 * h * h * k2
        m11, m12, m21, m22 = (1.0 + 0.5 * h * k1) / det, 0.5 * h / det, -0.5 * h * k2 / det, 1.0 / det

        def step(p, v, u_mean):
            r1 = p + 0.5 * h * v
            r2 = -0.5 * h * k2 * p + (1.0 - 0.5 * h * k1) * v + h * k2 * u_mean
            return m11 * r1 + m12 * r2, m21 * r1 + m22 * r2

        x, xd = self._x
        y, yd = self._y
        delta = list(self.delta)
        for j in range(self.n):
            J, Dm, Ks, Ds = self.J[j], self.Dm[j], self.Ks[j], self.Ds[j]
            a, va, b, vb, d = x[j], xd[j], y[j], yd[j], delta[j]
            start, inc = self._th[j], (th[j] - self._th[j]) / steps
            before = self._tau_s[j]
            for i in range(1, steps + 1):
                now = start + i * inc
                a, va = step(a, va, now - 0.5 * inc)
                b, vb = step(b, vb, tau[j])
                tau_s = b - J * (k2 * (now - a) - k1 * va) - Dm * va
                d = tau_s / Ks if Ds == 0 else ((Ds - 0.5 * h * Ks) * d + 0.5 * h * (before + tau_s)) / (Ds + 0.5 * h * Ks)
                before = tau_s
            x[j], xd[j], y[j], yd[j], delta[j], self._tau_s[j] = a, va, b, vb, d, before
        self._rate = [(d - e) / dt for d, e in zip(delta, self.delta)]
        self.delta = delta
