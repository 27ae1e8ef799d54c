"""An arm's absolute parameters as a mapping: a scenario's ``plant.model:`` section, what
``cfontsm identify`` writes, what ``sim_plant`` and ``drive_emulator`` take through a file.

The rigid-body part is the five base parameters of :mod:`cfontsm_ros.plant.arm` (``p1`` .. ``p5``,
kg m^2 and N m), the drive and cable part the joint-side ``J``, ``Dm``, ``Ks``, ``Ds`` and the
friction ``Fc``, ``Fv`` of :class:`~cfontsm_ros.plant.CableParameters`, one value per joint (our
reference arm's values)::

    model:
      p1: 0.0965      # kg m^2, M11 at q2 = 90 degrees
      p2: 0.0225      # kg m^2, m2 l1 lc2
      p3: 0.0125      # kg m^2, M22
      p4: 3.2373      # N m, g (m1 lc1 + m2 l1)
      p5: 0.73575     # N m, g m2 lc2
      J: [0.02, 0.015]     # kg m^2, motor and reducer at the joint
      Dm: [0.2, 0.15]      # N m s/rad
      Ks: [800, 500]       # N m/rad
      Ds: [2.0, 1.2]       # N m s/rad
      Fc: [0.3, 0.2]       # N m, Coulomb friction, Fc tanh(dq / v_eps)
      Fv: [0.1, 0.08]      # N m s/rad, viscous friction
      v_eps: 0.01          # rad/s (optional, default 0.01)
      link_lengths: [0.30, 0.25]   # m (optional): where a payload sits, for plant.payload

:func:`tde_check` checks a TDE inertia ``Mbar`` against the model's inertia.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np

from ..plant import BaseArm, CableParameters, TwoLinkArm
from ..plant.arm import BASE

PER_JOINT = ("J", "Dm", "Ks", "Ds", "Fc", "Fv")
KEYS = set(BASE) | set(PER_JOINT) | {"v_eps", "link_lengths"}
_POSITIVE = {"J", "Ks"}  # the others may be 0


def _number(value, key: str) -> float:
    if isinstance(value, bool):
        raise ValueError(f"{key} must be a number, got {value!r}")
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{key} must be a number, got {value!r}") from None
    if not math.isfinite(x):
        raise ValueError(f"{key} must be finite, got {value!r}")
    return x


def _pair(value, key: str) -> tuple:
    if not isinstance(value, (list, tuple)) or len(value) != 2:
        raise ValueError(f"{key} must be a list of 2 numbers (one per joint), got {value!r}")
    return tuple(_number(v, f"{key}[{i}]") for i, v in enumerate(value))


@dataclass(frozen=True)
class ArmModel:
    """Link dynamics (:class:`BaseArm`) and drive / cable parameters of one arm."""

    arm: BaseArm
    cable: CableParameters

    @classmethod
    def reference(cls) -> "ArmModel":
        """Our reference arm (``reference_arm()``'s) as absolute parameters."""
        return cls(TwoLinkArm().base_arm(), CableParameters())

    @classmethod
    def from_mapping(cls, d: dict, key: str = "plant.model") -> "ArmModel":
        """From a mapping as in the module's docstring; a ValueError names the bad key
        (``plant.model.Ks[1]``), a missing one, or one not known."""
        if not isinstance(d, dict):
            raise ValueError(f"{key} must be a mapping of parameters, got {d!r}")
        unknown = set(d) - KEYS
        if unknown:
            raise ValueError(f"{key}: unknown keys {sorted(unknown)}; allowed {sorted(KEYS)}")
        missing = [k for k in (*BASE, *PER_JOINT) if k not in d]
        if missing:
            raise ValueError(f"{key}: missing {missing}")
        base = {k: _number(d[k], f"{key}.{k}") for k in BASE}
        cable = {k: _pair(d[k], f"{key}.{k}") for k in PER_JOINT}
        for k, v in cable.items():
            if min(v) < 0 or (k in _POSITIVE and min(v) <= 0):
                raise ValueError(f"{key}.{k} = {list(v)}: must be {'> 0' if k in _POSITIVE else '>= 0'}")
        v_eps = _number(d.get("v_eps", CableParameters.v_eps), f"{key}.v_eps")
        if v_eps <= 0:
            raise ValueError(f"{key}.v_eps = {v_eps}: must be > 0 rad/s")
        lengths = d.get("link_lengths")
        if lengths is not None:
            lengths = _pair(lengths, f"{key}.link_lengths")
            if min(lengths) <= 0:
                raise ValueError(f"{key}.link_lengths = {list(lengths)}: must be > 0 m")
        try:
            arm = BaseArm(**base, lengths=lengths)
        except ValueError as exc:
            raise ValueError(f"{key}: {exc}") from None
        return cls(arm, CableParameters(**cable, v_eps=v_eps))

    def to_mapping(self, digits: int = 6) -> dict:
        """The mapping :meth:`from_mapping` reads, numbers to ``digits`` significant digits."""
        def r(x):
            return float(f"{x:.{digits}g}")
        out = {k: r(v) for k, v in zip(BASE, self.arm.base())}
        out.update({f.name: [r(x) for x in getattr(self.cable, f.name)] for f in fields(self.cable)
                    if f.name in PER_JOINT})
        out["v_eps"] = r(self.cable.v_eps)
        if self.arm.lengths is not None:
            out["link_lengths"] = [r(x) for x in self.arm.lengths]
        return out


def tde_check(arm, cable: CableParameters, mbar, samples: int = 361) -> dict:
    """How a TDE inertia ``Mbar`` (kg m^2, one per joint) fits the arm's inertia ``M(q) + J``
    (the link's and the motors', as the motor torque sees them at low frequency) over every
    ``q2`` (M does not depend on q1).

    TDE's error contracts where ``|| I - (M(q) + J)^-1 Mbar || < 1``; for a diagonal ``Mbar``
    that asks roughly ``0 < Mbar_i < 2 (M(q) + J)_ii``. Returns ``norm_max`` (the largest norm
    over q2), ``q2_at`` (rad, where), ``ok`` (norm_max < 1 and Mbar > 0) and ``upper`` (per
    joint, ``2 min over q2 of (M(q) + J)_ii``, kg m^2)."""
    mbar = np.broadcast_to(np.asarray(mbar, float), (2,))
    q2 = np.linspace(-math.pi, math.pi, samples)
    j = np.diag(cable.J)
    norms, diag = [], []
    for x in q2:
        m = arm.mass_matrix(np.array([0.0, x])) + j
        norms.append(np.linalg.norm(np.eye(2) - np.linalg.solve(m, np.diag(mbar)), 2))
        diag.append(np.diag(m))
    i = int(np.argmax(norms))
    return {"norm_max": float(norms[i]), "q2_at": float(q2[i]), "ok": bool(norms[i] < 1 and (mbar > 0).all()),
            "upper": (2.0 * np.min(diag, axis=0)).tolist()}
