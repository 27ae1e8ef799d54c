"""Plant families: N plants drawn from stated ranges around a base scenario, each from a seed.

A family file (YAML, ``config/families/``; a bare name finds a shipped one)::

    name: train
    description: free text
    base: nominal              # scenario name or file (relative to this file): all that is not drawn
    plants: 16
    seed: 1000                 # plant i is drawn from seed + i (its encoder noise seed too)
    duration: 8.0              # s, replaces the base's (optional)
    metrics_window: [2.0, 8.0] # s (optional)
    ranges:                    # each [low, high]; any may be left out (then the base's value)
      payload: [0.0, 0.6]      # kg at the tip, added to the base's
      ...

Every range is drawn uniformly, except the ``*_scale`` ones, drawn log-uniformly (0.5 and 2 are
as likely as each other), and ``delay_steps``, a whole number. ``stiffness_scale``,
``friction_scale`` and ``damping_scale`` are drawn per joint. Each key has its own random
stream (from the plant's seed and the key's name), so adding a range to a file leaves the
others' draws as they were. A plant is the base scenario with these overrides:

- ``payload`` added; ``inertia_scale``, ``stiffness_scale``, ``friction_scale``,
  ``damping_scale`` multiply the base's (plant section);
- ``delay_steps`` (periods from sample to torque) and ``lag_s`` (actuator lag, s): the actuator
  becomes ``mode: delay`` with them;
- ``noise_std_deg``: encoder noise (degrees RMS), seeded by the plant's seed;
- ``disturbance_scale`` multiplies the base's disturbance sinusoids; ``step_torque`` (N m) adds a
  torque step per plant, of that size on joint 1 and half on joint 2, random sign, at a random
  time in the metrics window;
- ``speed_scale`` makes the reference that much faster (sinusoids: frequencies times it;
  minimum-jerk: moves and rests divided by it).

So a base scenario with parameters of its own (another arm, a model from identification) gives
a family around that arm.
"""

from __future__ import annotations

import copy
import zlib
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

from ..config import find_config
from .scenario import Scenario

RANGES = ("payload", "inertia_scale", "stiffness_scale", "friction_scale", "damping_scale", "delay_steps",
          "lag_s", "noise_std_deg", "disturbance_scale", "step_torque", "speed_scale")
_PER_JOINT = {"stiffness_scale", "friction_scale", "damping_scale"}
_KEYS = {"name", "description", "base", "plants", "seed", "duration", "metrics_window", "ranges"}


def _draw(rng: np.random.Generator, key: str, lo: float, hi: float):
    n = 2 if key in _PER_JOINT else None
    if key == "delay_steps":
        return int(rng.integers(int(lo), int(hi) + 1))
    v = np.exp(rng.uniform(np.log(lo), np.log(hi), n)) if key.endswith("_scale") else rng.uniform(lo, hi, n)
    return v.tolist() if n else float(v)


@dataclass
class Family:
    name: str
    base: Scenario
    plants: int
    seed: int
    ranges: dict
    description: str = ""
    path: Path | None = None

    @classmethod
    def load(cls, path) -> "Family":
        """Read a family file (a bare name: a shipped one); errors are ValueErrors naming it."""
        path = find_config(path, "families", "family")
        doc = yaml.safe_load(path.read_text()) or {}
        try:
            return cls._from(doc, path)
        except (ValueError, TypeError, KeyError) as exc:
            raise ValueError(f"{path}: family: {f'missing key {exc}' if isinstance(exc, KeyError) else exc}") from None

    @classmethod
    def _from(cls, doc: dict, path: Path) -> "Family":
        if not isinstance(doc, dict):
            raise TypeError(f"a family is a mapping of keys, got {type(doc).__name__}")
        unknown = set(doc) - _KEYS
        if unknown:
            raise ValueError(f"unknown keys {sorted(unknown)}; allowed {sorted(_KEYS)}")
        base = Path(str(doc["base"]))
        if (path.parent / base).is_file():
            base = path.parent / base
        sc = Scenario.load(base)
        for key in ("duration", "metrics_window"):
            if doc.get(key) is not None:
                setattr(sc, key, doc[key])
        sc.check()
        ranges = dict(doc.get("ranges") or {})
        unknown = set(ranges) - set(RANGES)
        if unknown:
            raise ValueError(f"unknown ranges {sorted(unknown)}; allowed {list(RANGES)}")
        for key, r in ranges.items():
            if not (isinstance(r, list) and len(r) == 2 and all(isinstance(x, (int, float)) for x in r)
                    and r[0] <= r[1]):
                raise ValueError(f"ranges.{key} must be [low, high] with low <= high, got {r!r}")
            if key.endswith("_scale") and not r[0] > 0:
                raise ValueError(f"ranges.{key}: a scale must be > 0, got {r!r}")
        plants, seed = doc["plants"], doc["seed"]
        if not (isinstance(plants, int) and plants >= 1 and isinstance(seed, int) and seed >= 0):
            raise ValueError(f"plants must be a whole number >= 1 and seed one >= 0, got {plants!r}, {seed!r}")
        fam = cls(str(doc.get("name") or path.stem), sc, plants, seed, ranges, str(doc.get("description", "")), path)
        for i in range(plants):  # every plant built once now, so a bad one fails before any run
            fam.scenario(i)
        return fam

    def seeds(self) -> list[int]:
        return [self.seed + i for i in range(self.plants)]

    def draws(self, i: int) -> dict:
        """Plant i's drawn values (per-joint ones as lists)."""
        seed = self.seed + i
        out = {}
        for key in RANGES:
            if key in self.ranges:
                rng = np.random.default_rng([seed, zlib.crc32(key.encode())])
                out[key] = _draw(rng, key, *self.ranges[key])
        if "step_torque" in out:  # the step's sign and time, from the same stream's next draws
            rng = np.random.default_rng([seed, zlib.crc32(b"step_torque"), 1])
            lo, hi = self.base.metrics_window
            out["step_time"] = float(rng.uniform(lo, hi))
            out["step_torque"] *= float(rng.choice([-1.0, 1.0]))
        return out

    def scenario(self, i: int) -> Scenario:
        """Plant i as a scenario: the base with plant i's draws applied (see the module doc)."""
        d, sc = self.draws(i), copy.deepcopy(self.base)
        sc.name, sc.path = f"{self.name}-{i:02d}", self.path
        sc.description = f"plant {i} of family {self.name} (seed {self.seed + i})"
        p = sc.plant
        if "payload" in d:
            p["payload"] = float(p.get("payload", 0.0)) + d["payload"]
        for key in ("inertia_scale", "stiffness_scale", "friction_scale", "damping_scale"):
            if key in d:
                p[key] = (np.asarray(p.get(key, 1.0), float) * d[key]).tolist()
        if "delay_steps" in d or "lag_s" in d:
            a = dict(p.get("actuator") or {})
            a["mode"] = "delay"
            a["delay_steps"] = d.get("delay_steps", a.get("delay_steps", 1))
            a["lag_s"] = d.get("lag_s", a.get("lag_s", 0.0))
            p["actuator"] = a
        if "noise_std_deg" in d:
            sc.sensors = {**sc.sensors, "noise_std_deg": d["noise_std_deg"], "seed": self.seed + i}
        dist = sc.disturbance = {k: list(v or ()) for k, v in sc.disturbance.items()}
        if "disturbance_scale" in d:
            dist["sinusoids"] = [{**s, "amplitude": (np.asarray(s["amplitude"], float) * d["disturbance_scale"]).tolist()}
                                 for s in dist.get("sinusoids", ())]
        if "step_torque" in d:
            dist["steps"] = dist.get("steps", []) + [{"time": d["step_time"],
                                                      "value": [d["step_torque"], 0.5 * d["step_torque"]]}]
        if "speed_scale" in d:
            sc.reference = _faster(sc.reference, d["speed_scale"])
        sc.check()
        return sc

    def scenarios(self) -> list[Scenario]:
        return [self.scenario(i) for i in range(self.plants)]


def _faster(reference: dict, k: float) -> dict:
    r = copy.deepcopy(reference) or {"type": "sinusoids",
                                      "components": [{"amplitude": [0.5, 0.4], "frequency_hz": [0.25, 0.4]}]}
    kind = r.get("type", "sinusoids")
    if kind == "sinusoids":
        r["components"] = [{**c, "frequency_hz": (np.asarray(c["frequency_hz"], float) * k).tolist()}
                           for c in r["components"]]
    elif kind == "min_jerk":
        r["move_s"], r["dwell_s"] = float(r["move_s"]) / k, float(r.get("dwell_s", 0.0)) / k
    else:
        raise ValueError(f"speed_scale needs a sinusoids or min_jerk reference, not {kind!r}")
    return r
