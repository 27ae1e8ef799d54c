"""Link dynamics of a 2-link arm in a vertical plane: ``M(q) ddq + C(q, dq) dq + G(q)``.

Joint angles (rad) are measured from the horizontal, counter-clockwise, q2 relative to link 1;
gravity acts along -y. The dynamics depend on five base (identifiable) parameters only:

    M11 = p1 + 2 p2 cos q2,  M12 = p3 + p2 cos q2,  M22 = p3
    C(q, dq) dq = p2 sin q2 (-(2 dq1 + dq2) dq2, dq1^2)
    G(q) = (p4 cos q1 + p5 cos(q1 + q2), p5 cos(q1 + q2))

with ``p1 = I1 + m1 lc1^2 + I2 + m2 (l1^2 + lc2^2)`` (M11 at q2 = 90 degrees), ``p2 = m2 l1 lc2``,
``p3 = I2 + m2 lc2^2``, ``p4 = g (m1 lc1 + m2 l1)``, ``p5 = g m2 lc2`` (kg m^2, kg m^2, kg m^2,
N m, N m). :class:`TwoLinkArm` builds them from the links (mass m_i, kg, length l_i, m, centre
of mass at lc_i from its joint, inertia I_i, kg m^2, about that centre; the defaults are our
reference arm, the paper's values are not in the part we have); :class:`BaseArm` takes them as
given, as identification finds them. The scalar methods (:meth:`~_LinkDynamics.inertia`,
:meth:`~_LinkDynamics.bias`) are what the simulators call every substep; the array ones are
for analysis.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

BASE = ("p1", "p2", "p3", "p4", "p5")


class _LinkDynamics:
    """M(q), C(q, dq) and G(q) from the base parameters in ``self._k``."""

    _k: dict

    def _set_constants(self, p1: float, p2: float, p3: float, p4: float, p5: float) -> None:
        object.__setattr__(self, "_k", {"m22": p3, "m11_0": p1 - p3, "p": p2, "g1": p4, "g2": p5})

    def constants(self) -> dict:
        """``m22, m11_0 (M11 at cos q2 = 0 less m22), p = m2 l1 lc2, g1, g2`` (SI units)."""
        return dict(self._k)

    def base(self) -> tuple[float, float, float, float, float]:
        """The base parameters ``(p1, p2, p3, p4, p5)`` (kg m^2 three times, then N m twice)."""
        k = self._k
        return (k["m11_0"] + k["m22"], k["p"], k["m22"], k["g1"], k["g2"])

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


@dataclass(frozen=True)
class TwoLinkArm(_LinkDynamics):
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
        p3 = self.m2 * self.lc2**2 + self.I2
        self._set_constants(self.m1 * self.lc1**2 + self.I1 + self.m2 * self.l1**2 + p3,
                            self.m2 * self.l1 * self.lc2, p3,
                            (self.m1 * self.lc1 + self.m2 * self.l1) * self.g, self.m2 * self.lc2 * self.g)

    def base_arm(self) -> "BaseArm":
        """The same dynamics as a :class:`BaseArm`, with the link lengths for payloads."""
        return BaseArm(*self.base(), lengths=(self.l1, self.l2), g=self.g)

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


@dataclass(frozen=True)
class BaseArm(_LinkDynamics):
    """The arm given by its base parameters (see the module); ``lengths`` ``(l1, l2)`` (m, joint 1
    to joint 2 and joint 2 to the tip) only for :meth:`with_payload`, ``g`` (m/s^2) with them.
    ValueError unless M(q) is positive definite at every q2 (``p3 > 0``, ``p1 p3 > p3^2 + p2^2``)."""

    p1: float
    p2: float
    p3: float
    p4: float
    p5: float
    lengths: tuple | None = None
    g: float = 9.81

    def __post_init__(self):
        p1, p2, p3 = self.p1, self.p2, self.p3
        values = (p1, p2, p3, self.p4, self.p5)
        if not all(math.isfinite(v) for v in values):
            raise ValueError(f"base parameters must be finite, got {values}")
        if not (p3 > 0 and p1 * p3 > p3 * p3 + p2 * p2):
            raise ValueError(f"base parameters p1 = {p1:g}, p2 = {p2:g}, p3 = {p3:g} kg m^2: M(q) is not positive "
                             "definite at every q2 (needs p3 > 0 and p1 p3 > p3^2 + p2^2)")
        if self.lengths is not None and not (len(self.lengths) == 2 and all(x > 0 for x in self.lengths)):
            raise ValueError(f"lengths must be two positive link lengths (m), got {self.lengths}")
        self._set_constants(*values)

    def with_payload(self, mass: float) -> "BaseArm":
        """The arm with a point mass (kg) at the tip of link 2: ``p1 += m (l1^2 + l2^2)``,
        ``p2 += m l1 l2``, ``p3 += m l2^2``, ``p4 += g m l1``, ``p5 += g m l2``."""
        if mass == 0.0:
            return self
        if self.lengths is None:
            raise ValueError("a payload needs the link lengths (l1, l2) of the arm")
        l1, l2 = self.lengths
        return replace(self, p1=self.p1 + mass * (l1 * l1 + l2 * l2), p2=self.p2 + mass * l1 * l2,
                       p3=self.p3 + mass * l2 * l2, p4=self.p4 + self.g * mass * l1, p5=self.p5 + self.g * mass * l2)

    def scaled(self, inertia: float) -> "BaseArm":
        """The arm with every mass and inertia times ``inertia``: every base parameter times it."""
        return replace(self, **{k: getattr(self, k) * inertia for k in BASE})
