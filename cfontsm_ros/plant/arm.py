"""Link dynamics of a 2-link arm in a vertical plane: ``M(q) ddq + C(q, dq) dq + G(q)``.

Joint angles (rad) are measured from the horizontal, counter-clockwise, q2 relative to link 1;
gravity acts along -y. Link i has mass m_i (kg), length l_i (m), centre of mass at lc_i from
its joint and inertia I_i (kg m^2) about that centre. The defaults are our reference arm (the
paper's values are not in the part we have). The scalar methods (:meth:`inertia`,
:meth:`bias`) are what the simulators call every substep; the array ones are for analysis.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np


@dataclass(frozen=True)
class TwoLinkArm:
    m1: float = 1.0
    l1: float = 0.30
    lc1: float = 0.15
    m2: float = 0.6
    l2: float = 0.25
    lc2: float = 0.125
    g: float = 9.81
    I1: float | None = None  # default m1 l1^2 / 12 (slender rod)
    I2: float | None = None

    def __post_init__(self):
        if self.I1 is None:
            object.__setattr__(self, "I1", self.m1 * self.l1**2 / 12.0)
        if self.I2 is None:
            object.__setattr__(self, "I2", self.m2 * self.l2**2 / 12.0)
        k = {
            "m22": self.m2 * self.lc2**2 + self.I2,
            "m11_0": self.m1 * self.lc1**2 + self.I1 + self.m2 * self.l1**2,
            "p": self.m2 * self.l1 * self.lc2,  # coupling m2 l1 lc2
            "g1": (self.m1 * self.lc1 + self.m2 * self.l1) * self.g,
            "g2": self.m2 * self.lc2 * self.g,
        }
        object.__setattr__(self, "_k", k)

    def constants(self) -> dict:
        """``m22, m11_0 (M11 at cos q2 = 0 less m22), p = m2 l1 lc2, g1, g2`` (SI units)."""
        return dict(self._k)

    def with_payload(self, mass: float) -> "TwoLinkArm":
        """The arm with a point mass (kg) at the tip of link 2."""
        if mass == 0.0:
            return self
        m2 = self.m2 + mass
        lc2 = (self.m2 * self.lc2 + mass * self.l2) / m2
        i2 = self.I2 + self.m2 * (self.lc2 - lc2) ** 2 + mass * (self.l2 - lc2) ** 2
        return replace(self, m2=m2, lc2=lc2, I2=i2)

    def scaled(self, inertia: float) -> "TwoLinkArm":
        """The arm with every mass and inertia times ``inertia`` (same geometry)."""
        return replace(self, m1=self.m1 * inertia, m2=self.m2 * inertia,
                       I1=self.I1 * inertia, I2=self.I2 * inertia)

    # Scalar forms, for the integrators.
    def inertia(self, q2: float) -> tuple[float, float, float]:
        """Entries ``(M11, M12, M22)`` of M(q), kg m^2."""
        k, c2 = self._k, math.cos(q2)
        m12 = k["m22"] + k["p"] * c2
        return k["m11_0"] + 2.0 * k["p"] * c2 + k["m22"], m12, k["m22"]

    def bias(self, q1: float, q2: float, dq1: float, dq2: float) -> tuple[float, float]:
        """``C(q, dq) dq + G(q)``, N m."""
        k = self._k
        h = -k["p"] * math.sin(q2)
        g12 = k["g2"] * math.cos(q1 + q2)
        return (h * (2.0 * dq1 + dq2) * dq2 + k["g1"] * math.cos(q1) + g12, -h * dq1 * dq1 + g12)

    # Array forms.
    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """M(q), kg m^2, symmetric positive definite."""
        m11, m12, m22 = self.inertia(q[1])
        return np.array([[m11, m12], [m12, m22]])

    def coriolis(self, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        """C(q, dq) with dM/dt - 2C skew-symmetric, N m s/rad."""
        h = -self._k["p"] * math.sin(q[1])
        return np.array([[h * dq[1], h * (dq[0] + dq[1])], [-h * dq[0], 0.0]])

    def gravity(self, q: np.ndarray) -> np.ndarray:
        """G(q), N m."""
        return np.array(self.bias(q[0], q[1], 0.0, 0.0))

    def potential(self, q: np.ndarray) -> float:
        """Gravitational potential energy (J), zero with both links horizontal."""
        return (self._k["g1"] * math.sin(q[0]) + self._k["g2"] * math.sin(q[0] + q[1]))
