"""Scenario files: one YAML per test case of the offline comparison (schema in the README).

A scenario says how long to run and at what period, how the plant differs from the reference
arm, which disturbance and reference to apply, how good the encoders are, where the arm
starts, which controllers to run with which gain overrides, and over which window to score.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml

from .config import config_dir
from .plant import Actuator, CableDrivenArm, Disturbance, Encoder, reference_arm
from .trajectory import CsvTrajectory, MinimumJerk, Sinusoids

_KEYS = {"name", "description", "duration", "dt", "metrics_window", "plant", "disturbance",
         "reference", "sensors", "initial", "controllers"}
# the keys each section may have (a misspelt one would be ignored, its default used unseen)
_SECTION_KEYS = {
    "plant": {"payload", "stiffness_scale", "friction_scale", "inertia_scale", "torque_limit", "actuator"},
    "plant.actuator": {"mode", "delay_steps", "lag_s"},
    "disturbance": {"sinusoids", "steps"},
    "sensors": {"encoder_resolution_deg", "noise_std_deg", "seed"},
    "initial": {"q"},
    "reference": {"type", "offset", "components", "waypoints", "move_s", "dwell_s", "file"},
}


@dataclass
class Scenario:
    name: str
    duration: float = 20.0                 # s
    dt: float = 1e-3                       # control period, s
    metrics_window: tuple = (10.0, 20.0)   # s
    description: str = ""
    plant: dict = field(default_factory=dict)
    disturbance: dict = field(default_factory=dict)
    reference: dict = field(default_factory=dict)
    sensors: dict = field(default_factory=dict)
    initial: dict = field(default_factory=dict)
    controllers: dict | None = None        # {kind: gain overrides}; None = all, no overrides
    path: Path | None = None

    @classmethod
    def load(cls, path) -> "Scenario":
        """Read a scenario file; a bare name is looked up in the shipped scenarios."""
        path = Path(path)
        if not path.exists() and path.suffix == "" and (config_dir() / "scenarios" / f"{path}.yaml").exists():
            path = config_dir() / "scenarios" / f"{path}.yaml"
        doc = yaml.safe_load(path.read_text()) or {}
        if not isinstance(doc, dict):
            raise ValueError(f"{path}: a scenario is a mapping of keys, got {type(doc).__name__}")
        plant = doc.get("plant") or {}
        sections = {"": doc, **{k: doc.get(k) for k in _SECTION_KEYS if k != "plant.actuator"},
                    "plant.actuator": plant.get("actuator") if isinstance(plant, dict) else None}
        for where, allowed in (("", _KEYS), *_SECTION_KEYS.items()):
            if not isinstance(sections[where] or {}, dict):
                raise ValueError(f"{path}: '{where}' must be a mapping of keys, got {sections[where]!r}")
            unknown = set(sections[where] or {}) - allowed
            if unknown:
                raise ValueError(f"{path}: unknown {where + ' ' if where else ''}keys {sorted(unknown)}; "
                                 f"allowed {sorted(allowed)}")
        sc = cls(name=doc.get("name", path.stem), path=path,
                 **{k: doc[k] for k in _KEYS - {"name"} if k in doc and doc[k] is not None})
        sc.metrics_window = tuple(float(x) for x in sc.metrics_window)
        sc.check()
        return sc

    def check(self) -> None:
        if not (self.duration > 0 and 0 < self.dt <= 0.01):
            raise ValueError(f"scenario {self.name}: need duration > 0 and 0 < dt <= 0.01 s")
        lo, hi = self.metrics_window
        if not 0 <= lo < hi <= self.duration:
            raise ValueError(f"scenario {self.name}: metrics_window must lie in [0, duration]")
        self.make_reference()
        self.make_plant()

    @property
    def torque_limit(self) -> np.ndarray:
        """The actuator's limit (N m): the plant's, which every controller also gets."""
        return np.broadcast_to(np.asarray(self.plant.get("torque_limit", (20.0, 10.0)), float), (2,))

    @property
    def q0(self) -> np.ndarray:
        return np.asarray(self.initial.get("q", (0.0, 0.0)), float)

    def make_plant(self) -> CableDrivenArm:
        p = self.plant
        dist = Disturbance(self.disturbance.get("sinusoids", ()), self.disturbance.get("steps", ()))
        plant = reference_arm(float(p.get("payload", 0.0)), float(p.get("stiffness_scale", 1.0)),
                              float(p.get("friction_scale", 1.0)), float(p.get("inertia_scale", 1.0)),
                              dist)
        plant.reset(self.q0)
        return plant

    def make_actuator(self) -> Actuator:
        a = self.plant.get("actuator") or {}
        return Actuator(self.torque_limit, a.get("mode", "none"), float(a.get("lag_s", 0.0)),
                        a.get("delay_steps", 1))

    def make_encoder(self) -> Encoder:
        s = self.sensors
        return Encoder(2, np.deg2rad(float(s.get("encoder_resolution_deg", 0.009))),
                       np.deg2rad(float(s.get("noise_std_deg", 0.0))), int(s.get("seed", 0)))

    def make_reference(self):
        r = dict(self.reference) or {"type": "sinusoids",
                                     "components": [{"amplitude": [0.5, 0.4], "frequency_hz": [0.25, 0.4]}]}
        kind = r.pop("type", "sinusoids")
        if kind == "sinusoids":
            return Sinusoids(r["components"], r.get("offset", 0.0))
        if kind == "min_jerk":
            return MinimumJerk(r["waypoints"], r["move_s"], r.get("dwell_s", 0.0))
        if kind == "csv":
            f = Path(r["file"])
            return CsvTrajectory(f if f.is_absolute() or self.path is None else self.path.parent / f)
        raise ValueError(f"scenario {self.name}: reference type must be sinusoids, min_jerk or csv, got {kind!r}")
