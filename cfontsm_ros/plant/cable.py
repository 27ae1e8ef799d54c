"""Cable-driven 2-link arm, the seed's eqs. 4-6, integrated by fixed-step RK4.

Motor side (reflected to the joint):  ``J ddth + Dm dth = tau_m - tau_s``
Link side:  ``M(q) ddq + C(q, dq) dq + G(q) + Fr(dq) + tau_d = tau_s``
Cable:      ``tau_s = Ks (th - q) + Ds (dth - dq)``,  ``Fr = Fc tanh(dq / v_eps) + Fv dq``

Units: rad, rad/s, N m; J in kg m^2, Dm and Ds in N m s/rad, Ks in N m/rad. ``th`` is the motor
angle seen at the joint (motor angle over the transmission ratio). ``tau_d`` (a callable of
time, N m) is held over each step. The state is kept as Python floats: at 2x2 size that is
several times faster than numpy, and the plant has to run 1 kHz in real time for ``sim_plant``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from .arm import BaseArm, TwoLinkArm


@dataclass(frozen=True)
class CableParameters:
    """Joint-side drive and cable parameters of both joints (tuples of 2)."""

    J: tuple = (0.02, 0.015)      # kg m^2, motor + reducer reflected to the joint
    Dm: tuple = (0.2, 0.15)       # N m s/rad, motor damping
    Ks: tuple = (800.0, 500.0)    # N m/rad, cable stiffness
    Ds: tuple = (2.0, 1.2)        # N m s/rad, cable damping
    Fc: tuple = (0.3, 0.2)        # N m, Coulomb friction (smooth)
    Fv: tuple = (0.1, 0.08)       # N m s/rad, viscous friction
    v_eps: float = 0.01           # rad/s, width of the smooth Coulomb step


class CableDrivenArm:
    """The plant: ``step(tau_m, dt)`` advances it; ``q, dq, th, dth`` read the state."""

    def __init__(self, arm: TwoLinkArm | BaseArm | None = None, cable: CableParameters | None = None,
                 disturbance=None, substeps: int = 2):
        self.arm = arm or TwoLinkArm()
        self.cable = cable or CableParameters()
        self.disturbance = disturbance
        self.substeps = int(substeps)
        self._f = self._derivative()
        self.reset()

    def equilibrium(self, q0) -> list[float]:
        """State at rest at joint angles q0: the cable deflected by ``G(q0) / Ks``."""
        g = self.arm.bias(q0[0], q0[1], 0.0, 0.0)
        ks = self.cable.Ks
        return [q0[0], q0[1], 0.0, 0.0, q0[0] + g[0] / ks[0], q0[1] + g[1] / ks[1], 0.0, 0.0]

    def holding_torque(self, q0) -> np.ndarray:
        """Motor torque (N m) that holds the arm at rest at q0: G(q0)."""
        return self.arm.gravity(np.asarray(q0, float))

    def reset(self, q0=(0.0, 0.0), state=None) -> None:
        """Back to rest at q0 (at equilibrium under gravity), or to an explicit 8-state."""
        self.t = 0.0
        # plain floats: numpy scalars would make every step several times slower
        self._x = [float(v) for v in (state if state is not None else self.equilibrium(q0))]

    @property
    def state(self) -> tuple:
        """``(q1, q2, dq1, dq2, th1, th2, dth1, dth2)`` as floats (rad, rad/s): the whole state
        in one call, for loops that read several entries."""
        return tuple(self._x)

    @property
    def q(self) -> np.ndarray:
        return np.array(self._x[0:2])

    @property
    def dq(self) -> np.ndarray:
        return np.array(self._x[2:4])

    @property
    def th(self) -> np.ndarray:
        return np.array(self._x[4:6])

    @property
    def dth(self) -> np.ndarray:
        return np.array(self._x[6:8])

    def cable_torque(self) -> np.ndarray:
        """tau_s, N m."""
        x, c = self._x, self.cable
        return np.array([c.Ks[i] * (x[4 + i] - x[i]) + c.Ds[i] * (x[6 + i] - x[2 + i]) for i in (0, 1)])

    def energy(self) -> float:
        """Kinetic + gravitational + cable spring energy, J."""
        x, c = self._x, self.cable
        m11, m12, m22 = self.arm.inertia(x[1])
        dq1, dq2 = x[2], x[3]
        kin = 0.5 * (m11 * dq1 * dq1 + 2 * m12 * dq1 * dq2 + m22 * dq2 * dq2)
        kin += 0.5 * (c.J[0] * x[6] ** 2 + c.J[1] * x[7] ** 2)
        spring = 0.5 * (c.Ks[0] * (x[4] - x[0]) ** 2 + c.Ks[1] * (x[5] - x[1]) ** 2)
        return kin + spring + self.arm.potential(x[:2])

    def _derivative(self):
        """The state derivative as a closure over plain floats (the hot path of the plant)."""
        c, k = self.cable, self.arm.constants()
        ks1, ks2, ds1, ds2 = c.Ks[0], c.Ks[1], c.Ds[0], c.Ds[1]
        fc1, fc2, fv1, fv2, iv = c.Fc[0], c.Fc[1], c.Fv[0], c.Fv[1], 1.0 / c.v_eps
        dm1, dm2, ij1, ij2 = c.Dm[0], c.Dm[1], 1.0 / c.J[0], 1.0 / c.J[1]
        m22, m11_0, p, g1, g2 = k["m22"], k["m11_0"], k["p"], k["g1"], k["g2"]
        cos, sin, tanh = math.cos, math.sin, math.tanh

        def f(q1, q2, dq1, dq2, th1, th2, dth1, dth2, tm1, tm2, td1, td2):
            ts1 = ks1 * (th1 - q1) + ds1 * (dth1 - dq1)
            ts2 = ks2 * (th2 - q2) + ds2 * (dth2 - dq2)
            # M(q) and C(q, dq) dq + G(q), as in TwoLinkArm.inertia / bias
            c2 = cos(q2)
            m12 = m22 + p * c2
            m11 = m11_0 + 2.0 * p * c2 + m22
            h = -p * sin(q2)
            g12 = g2 * cos(q1 + q2)
            r1 = ts1 - h * (2.0 * dq1 + dq2) * dq2 - g1 * cos(q1) - g12 - fc1 * tanh(dq1 * iv) - fv1 * dq1 - td1
            r2 = ts2 + h * dq1 * dq1 - g12 - fc2 * tanh(dq2 * iv) - fv2 * dq2 - td2
            det = m11 * m22 - m12 * m12
            return (dq1, dq2, (m22 * r1 - m12 * r2) / det, (m11 * r2 - m12 * r1) / det,
                    dth1, dth2, (tm1 - ts1 - dm1 * dth1) * ij1, (tm2 - ts2 - dm2 * dth2) * ij2)

        return f

    def step(self, tau_m, dt: float) -> None:
        """Advance dt seconds with the motor torque tau_m (N m, held) applied."""
        tm1, tm2 = float(tau_m[0]), float(tau_m[1])
        td1 = td2 = 0.0
        if self.disturbance is not None:
            td1, td2 = self.disturbance(self.t)
        f, h = self._f, dt / self.substeps
        hh, h6 = 0.5 * h, h / 6.0
        a, b, c, d, e, g, i, j = self._x
        u = (tm1, tm2, td1, td2)
        for _ in range(self.substeps):  # RK4, written out: this is the plant's hot loop
            k1 = f(a, b, c, d, e, g, i, j, *u)
            k2 = f(a + hh * k1[0], b + hh * k1[1], c + hh * k1[2], d + hh * k1[3],
                   e + hh * k1[4], g + hh * k1[5], i + hh * k1[6], j + hh * k1[7], *u)
            k3 = f(a + hh * k2[0], b + hh * k2[1], c + hh * k2[2], d + hh * k2[3],
                   e + hh * k2[4], g + hh * k2[5], i + hh * k2[6], j + hh * k2[7], *u)
            k4 = f(a + h * k3[0], b + h * k3[1], c + h * k3[2], d + h * k3[3],
                   e + h * k3[4], g + h * k3[5], i + h * k3[6], j + h * k3[7], *u)
            a += h6 * (k1[0] + 2.0 * (k2[0] + k3[0]) + k4[0])
            b += h6 * (k1[1] + 2.0 * (k2[1] + k3[1]) + k4[1])
            c += h6 * (k1[2] + 2.0 * (k2[2] + k3[2]) + k4[2])
            d += h6 * (k1[3] + 2.0 * (k2[3] + k3[3]) + k4[3])
            e += h6 * (k1[4] + 2.0 * (k2[4] + k3[4]) + k4[4])
            g += h6 * (k1[5] + 2.0 * (k2[5] + k3[5]) + k4[5])
            i += h6 * (k1[6] + 2.0 * (k2[6] + k3[6]) + k4[6])
            j += h6 * (k1[7] + 2.0 * (k2[7] + k3[7]) + k4[7])
        x = [a, b, c, d, e, g, i, j]
        self._x = x
        self.t += dt


def changed(arm, cable: CableParameters, payload: float = 0.0, stiffness_scale=1.0, friction_scale=1.0,
            inertia_scale: float = 1.0, damping_scale=1.0) -> tuple:
    """``(arm, cable)`` changed: a payload (kg) at the tip of link 2, and scale factors on the
    cable stiffness Ks, on friction (Fc, Fv), on damping (Dm, Ds) and on every inertia (link masses
    and inertias, J). The stiffness, friction and damping scales may be one number or one per joint."""
    arm = arm.scaled(inertia_scale).with_payload(payload)
    ks, fr, dmp = (_per_joint(v) for v in (stiffness_scale, friction_scale, damping_scale))
    cable = replace(cable, Ks=_times(ks, cable.Ks), Fc=_times(fr, cable.Fc), Fv=_times(fr, cable.Fv),
                    Dm=_times(dmp, cable.Dm), Ds=_times(dmp, cable.Ds),
                    J=tuple(inertia_scale * x for x in cable.J))
    return arm, cable


def reference_arm(payload: float = 0.0, stiffness_scale=1.0, friction_scale=1.0,
                  inertia_scale: float = 1.0, disturbance=None, substeps: int = 2,
                  damping_scale=1.0) -> CableDrivenArm:
    """The reference arm, optionally :func:`changed`."""
    arm, cable = changed(TwoLinkArm(), CableParameters(), payload, stiffness_scale, friction_scale, inertia_scale,
                         damping_scale)
    return CableDrivenArm(arm, cable, disturbance, substeps)


def _per_joint(scale) -> tuple:
    v = [float(x) for x in np.ravel(scale)]
    if len(v) not in (1, 2):
        raise ValueError(f"a scale is one number or one per joint (2), got {scale!r}")
    return tuple(v * 2 if len(v) == 1 else v)


def _times(scale: tuple, values: tuple) -> tuple:
    return tuple(a * b for a, b in zip(scale, values))
