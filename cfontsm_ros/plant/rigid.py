"""Rigid-joint 2-link arm with reflected motor inertia and friction, integrated by RK4.

``(M(q) + J) ddq + C dq + G + Dm dq + Fc tanh(dq / v_eps) + Fv dq = tau`` (N m, joint side).
A sanity plant for the control core; the cable-driven model adds the joint compliance.
"""

from __future__ import annotations

import numpy as np

from .arm import TwoLinkArm


class RigidArmPlant:
    def __init__(self, arm: TwoLinkArm | None = None, *, J=(0.02, 0.015), Dm=(0.2, 0.15),
                 Fc=(0.3, 0.2), Fv=(0.1, 0.08), v_eps=0.01, q0=(0.0, 0.0), substeps=2):
        self.arm = arm or TwoLinkArm()
        self.J, self.Dm = np.diag(J), np.asarray(Dm, float)
        self.Fc, self.Fv, self.v_eps = np.asarray(Fc, float), np.asarray(Fv, float), v_eps
        self.substeps = int(substeps)
        self.q0 = np.asarray(q0, float)
        self.reset()

    def reset(self) -> None:
        self.q, self.dq = self.q0.copy(), np.zeros(2)

    def acceleration(self, q, dq, tau):
        a = self.arm
        rhs = (tau - a.coriolis(q, dq) @ dq - a.gravity(q) - (self.Dm + self.Fv) * dq
               - self.Fc * np.tanh(dq / self.v_eps))
        return np.linalg.solve(a.mass_matrix(q) + self.J, rhs)

    def step(self, tau, dt: float) -> None:
        """Advance dt seconds holding tau (zero-order hold)."""
        tau = np.asarray(tau, float)
        h = dt / self.substeps
        q, dq = self.q, self.dq
        for _ in range(self.substeps):
            k1q, k1v = dq, self.acceleration(q, dq, tau)
            k2q, k2v = dq + 0.5 * h * k1v, self.acceleration(q + 0.5 * h * k1q, dq + 0.5 * h * k1v, tau)
            k3q, k3v = dq + 0.5 * h * k2v, self.acceleration(q + 0.5 * h * k2q, dq + 0.5 * h * k2v, tau)
            k4q, k4v = dq + h * k3v, self.acceleration(q + h * k3q, dq + h * k3v, tau)
            q = q + h / 6.0 * (k1q + 2 * k2q + 2 * k3q + k4q)
            dq = dq + h / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v)
        self.q, self.dq = q, dq
