"""Link dynamics of a 2-link arm in a vertical plane: ``M(q) ddq + C(q, dq) dq + G(q)``.

Joint angles (rad) are measured from the horizontal, counter-clockwise, q2 relative to link 1;
gravity acts along -y. Link i has mass m_i (kg), length l_i (m), centre of mass at lc_i from
its joint and inertia I_i (kg m^2) about that centre. Default values are our reference arm
(the paper's are not published in the part we have).
"""

from __future__ import annotations

from dataclasses import dataclass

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

    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """M(q), kg m^2, symmetric positive definite."""
        c2 = np.cos(q[1])
        m22 = self.m2 * self.lc2**2 + self.I2
        m12 = m22 + self.m2 * self.l1 * self.lc2 * c2
        m11 = (self.m1 * self.lc1**2 + self.I1 + self.m2 * (self.l1**2 + 2 * self.l1 * self.lc2 * c2)
               + m22)
        return np.array([[m11, m12], [m12, m22]])

    def coriolis(self, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        """C(q, dq) with dM/dt - 2C skew-symmetric, N m s/rad."""
        h = -self.m2 * self.l1 * self.lc2 * np.sin(q[1])
        return np.array([[h * dq[1], h * (dq[0] + dq[1])], [-h * dq[0], 0.0]])

    def gravity(self, q: np.ndarray) -> np.ndarray:
        """G(q), N m."""
        c12 = np.cos(q[0] + q[1])
        g2 = self.m2 * self.lc2 * self.g * c12
        return np.array([(self.m1 * self.lc1 + self.m2 * self.l1) * self.g * np.cos(q[0]) + g2, g2])
