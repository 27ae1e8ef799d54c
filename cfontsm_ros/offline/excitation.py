"""The identification experiment's reference: a Fourier series per joint, designed for the
regressor of :mod:`.identify` and kept inside bounds the user sets.

``q_j(t) = c_j + sum_{k=1..K} (a_jk sin(k w0 t) + b_jk cos(k w0 t))``, ``w0 = 2 pi / period``:
periodic, with a known band (up to ``K / period`` Hz), so the identification's zero-phase
filter can sit above it, and a run of whole periods repeats the same motion. The design draws
``candidates`` coefficient sets (seeded; amplitudes falling as ``1 / k``, so the acceleration
spreads over the band), scales each joint's series into its bounds (the position box, the
velocity and acceleration limits, each with ``margin``), and keeps the one whose regressor
(rigid body and friction, with the motors' inertia: what a run with link angles only fits),
evaluated on the designed motion, has the lowest condition number.

The result is a scenario file (:func:`scenario`): ``cfontsm compare --scenario`` runs it on a
model offline, and the controller's ``reference.file`` runs it on the arm.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..control.trajectory import Sinusoids
from .identify import condition, regressor


@dataclass(frozen=True)
class Bounds:
    """Per joint: the position box (rad), the largest ``|dq|`` (rad/s) and ``|ddq|`` (rad/s^2)."""

    lower: tuple
    upper: tuple
    velocity: tuple
    acceleration: tuple

    def __post_init__(self):
        for name in ("lower", "upper", "velocity", "acceleration"):
            v = getattr(self, name)
            if len(v) != 2 or not all(math.isfinite(x) for x in v):
                raise ValueError(f"bounds: {name} needs 2 finite values, got {list(v)}")
        if not all(lo < hi for lo, hi in zip(self.lower, self.upper)):
            raise ValueError(f"bounds: lower {list(self.lower)} must be below upper {list(self.upper)}")
        if min(self.velocity) <= 0 or min(self.acceleration) <= 0:
            raise ValueError("bounds: velocity and acceleration limits must be > 0")


@dataclass
class Excitation:
    """A designed reference: ``components`` and ``offset`` as :class:`Sinusoids` takes them, its
    regressor's condition number and its peaks per joint (rad from the centre, rad/s, rad/s^2)."""

    components: list
    offset: list
    period: float
    condition: float
    peaks: dict

    def trajectory(self) -> Sinusoids:
        return Sinusoids(self.components, self.offset)


def _series(coef: np.ndarray, w0: float, t: np.ndarray) -> tuple:
    """Position, velocity and acceleration of one joint's zero-mean series (coef: (K, 2), a and b)."""
    k = np.arange(1, len(coef) + 1)[:, None] * w0
    s, c = np.sin(k * t), np.cos(k * t)
    a, b = coef[:, :1], coef[:, 1:]
    return ((a * s + b * c).sum(0), (k * (a * c - b * s)).sum(0), (-k * k * (a * s + b * c)).sum(0))


def design(bounds: Bounds, period: float = 10.0, harmonics: int = 10, candidates: int = 200, seed: int = 0,
           margin: float = 0.8) -> Excitation:
    """The best of ``candidates`` Fourier series of ``harmonics`` harmonics of ``1 / period`` Hz
    (see the module), each joint scaled to ``margin`` of its bounds."""
    if not (period > 0 and harmonics >= 1 and candidates >= 1 and 0 < margin <= 1):
        raise ValueError("need period > 0, harmonics >= 1, candidates >= 1 and 0 < margin <= 1")
    rng = np.random.default_rng(seed)
    w0 = 2 * math.pi / period
    t = np.linspace(0.0, period, 2000, endpoint=False)
    centre = [(lo + hi) / 2 for lo, hi in zip(bounds.lower, bounds.upper)]
    falling = 1.0 / np.arange(1, harmonics + 1)[:, None]
    best = None
    for _ in range(candidates):
        joints, kin, peaks = [], [], {"position": [], "velocity": [], "acceleration": []}
        for j in range(2):
            coef = rng.normal(size=(harmonics, 2)) * falling
            q, dq, ddq = _series(coef, w0, t)
            scale = margin * min((bounds.upper[j] - bounds.lower[j]) / 2 / np.abs(q).max(),
                                 bounds.velocity[j] / np.abs(dq).max(), bounds.acceleration[j] / np.abs(ddq).max())
            joints.append(coef * scale)
            kin.append((centre[j] + scale * q, scale * dq, scale * ddq))
            for name, x in zip(peaks, (q, dq, ddq)):
                peaks[name].append(float(scale * np.abs(x).max()))
        q, dq, ddq = (np.column_stack([k[i] for k in kin]) for i in range(3))
        cond = condition(regressor(q, dq, ddq, lumped=True))
        if best is None or cond < best[0]:
            best = (cond, joints, peaks)
    cond, joints, peaks = best
    components = []
    for k in range(harmonics):
        amp = [float(math.hypot(*joints[j][k])) for j in range(2)]
        phase = [float(math.atan2(joints[j][k][1], joints[j][k][0])) for j in range(2)]  # a sin + b cos
        components.append({"amplitude": amp, "frequency_hz": (k + 1) / period, "phase": phase})
    return Excitation(components, [float(c) for c in centre], float(period), float(cond), peaks)


def scenario(exc: Excitation, duration: float, name: str = "excitation", torque_limit=(20.0, 10.0)) -> dict:
    """A scenario (as a mapping, for a YAML file) whose reference is ``exc``, run for
    ``duration`` s from rest where it starts: what the controller's ``reference.file``
    reads, and what ``cfontsm compare --scenario`` simulates offline on our reference arm (or
    on a ``plant.model`` put in its ``plant:``) before the arm runs it."""
    return {
        "name": name,
        "description": f"identification excitation: {len(exc.components)} harmonics of {1 / exc.period:g} Hz, "
                       f"regressor condition number {exc.condition:.3g}",
        "duration": float(duration), "dt": 0.001, "metrics_window": [0.0, float(duration)],
        "plant": {"torque_limit": [float(x) for x in torque_limit], "actuator": {"mode": "delay"}},
        "reference": {"type": "sinusoids", "offset": exc.offset,
                      "components": [{"amplitude": c["amplitude"], "frequency_hz": c["frequency_hz"],
                                      "phase": c["phase"]} for c in exc.components]},
        "initial": {"q": exc.trajectory().at(0.0)[0]},
    }
