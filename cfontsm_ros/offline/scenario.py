"""Scenario files: one YAML per test case of the offline comparison (schema in the README).

A scenario says how long to run and at what period, how the plant differs from the reference
arm, which disturbance and reference to apply, how good the encoders are, where the arm
starts, which controllers to run with which gain overrides, and over which window to score.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np
import yaml

from ..config import controller_gains, find_config, load_parameters
from ..control import CONTROLLERS, Controller, make_controller
from ..control.link_estimate import LinkEstimator
from ..control.trajectory import CsvTrajectory, MinimumJerk, Sinusoids
from ..plant import Actuator, CableDrivenArm, CableParameters, Disturbance, Encoder, TwoLinkArm, changed
from . import arm_model
from .metrics import metrics
from .sim import MotorFeedback, Run, simulate

_KEYS = {"name", "description", "duration", "dt", "metrics_window", "plant", "disturbance",
         "reference", "sensors", "initial", "controllers"}
# the keys each section may have (a misspelt one would be ignored, its default used unseen)
_SECTION_KEYS = {
    "plant": {"model", "payload", "stiffness_scale", "friction_scale", "damping_scale", "inertia_scale",
              "torque_limit", "actuator"},
    "plant.actuator": {"mode", "delay_steps", "lag_s"},
    "plant.model": arm_model.KEYS,
    "disturbance": {"sinusoids", "steps"},
    "sensors": {"encoder_resolution_deg", "noise_std_deg", "seed", "feedback", "estimate_cutoff_hz", "tde_torque"},
    "initial": {"q"},
    "reference": {"type", "offset", "components", "waypoints", "move_s", "dwell_s", "file"},
    "controllers": set(CONTROLLERS),
}


def _where(path, name) -> str:
    """How a scenario's errors begin: its file (when it has one), then its name."""
    return f"{path}: scenario {name}" if path else f"scenario {name}"


def _float(value, key: str) -> float:
    """``value`` as a float; else a ValueError naming ``key`` (``plant.payload``)."""
    try:
        return float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{key} must be a number, got {value!r}") from None


def _numbers(value, key: str) -> np.ndarray:
    """``value`` (a number or a list of them) as a float array; else a ValueError naming ``key``."""
    try:
        return np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{key} must be a number or a list of numbers, got {value!r}") from None


def plant_arm(plant: dict) -> tuple:
    """``(arm, cable)`` of a scenario's ``plant:`` section: its ``model:`` (absolute parameters,
    :mod:`.arm_model`), else our reference arm, with ``payload`` and the ``*_scale`` keys applied
    on top of either (a payload on a model needs its ``link_lengths``; the stiffness, friction and
    damping scales may be one per joint)."""
    if plant.get("model") is not None:
        m = arm_model.ArmModel.from_mapping(plant["model"])
        arm, cable = m.arm, m.cable
    else:
        arm, cable = TwoLinkArm(), CableParameters()
    values = {"payload": _float(plant.get("payload", 0.0), "plant.payload"),
              "inertia_scale": _float(plant.get("inertia_scale", 1.0), "plant.inertia_scale"),
              **{k: _numbers(plant.get(k, 1.0), f"plant.{k}") for k in ("stiffness_scale", "friction_scale",
                                                                        "damping_scale")}}
    try:
        return changed(arm, cable, **values)
    except ValueError as exc:  # a payload on a model without link lengths
        raise ValueError(f"plant.payload = {values['payload']:g} kg: {exc} (plant.model.link_lengths)") from None


def _whole(value, key: str) -> int:
    """``value`` as an int (3 or 3.0); else a ValueError naming ``key`` (``sensors.seed``)."""
    if isinstance(value, bool) or not (isinstance(value, int) or isinstance(value, float) and value.is_integer()):
        raise ValueError(f"{key} must be a whole number, got {value!r}")
    return int(value)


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
        """Read a scenario file; a bare name is looked up in the shipped scenarios. Every error
        is a ValueError naming the file and the scenario (a YAML syntax error: ``yaml.YAMLError``)."""
        path = find_config(path, "scenarios", "scenario")
        doc = yaml.safe_load(path.read_text()) or {}
        if not isinstance(doc, dict):
            raise ValueError(f"{path}: a scenario is a mapping of keys, got {type(doc).__name__}")
        name = path.stem if doc.get("name") is None else doc["name"]
        where = _where(path, name)
        plant = doc.get("plant") or {}
        sections = {"": doc, **{k: doc.get(k) if "." not in k else
                                (plant.get(k.split(".")[1]) if isinstance(plant, dict) else None) for k in _SECTION_KEYS}}
        for section, allowed in (("", _KEYS), *_SECTION_KEYS.items()):
            if not isinstance(sections[section] or {}, dict):
                raise ValueError(f"{where}: '{section}' must be a mapping of keys, got {sections[section]!r}")
            unknown = set(sections[section] or {}) - allowed
            if unknown:
                raise ValueError(f"{where}: unknown {section + ' ' if section else ''}keys {sorted(unknown)}; "
                                 f"allowed {sorted(allowed)}")
        sc = cls(name=name, path=path, **{k: doc[k] for k in _KEYS - {"name"} if k in doc and doc[k] is not None})
        sc.check()
        return sc

    def check(self) -> None:
        """Build once what a run builds, so that a bad value fails before any run: a ValueError
        naming the file and the scenario; ``duration``, ``dt`` and ``metrics_window`` (s) become
        floats."""
        try:
            self._check()
        except (ValueError, TypeError, KeyError, OSError) as exc:  # float("abc"), [1]["amplitude"], ...
            raise ValueError(f"{_where(self.path, self.name)}: "
                             f"{f'missing key {exc}' if isinstance(exc, KeyError) else exc}") from None

    def _check(self) -> None:
        if not isinstance(self.name, str):
            raise TypeError(f"name must be a string, got {self.name!r}")
        self.duration, self.dt = _float(self.duration, "duration"), _float(self.dt, "dt")
        if not (self.duration > 0 and 0 < self.dt <= 0.01):
            raise ValueError("need duration > 0 and 0 < dt <= 0.01 s")
        window = self.metrics_window
        if not isinstance(window, (list, tuple)) or len(window) != 2:
            raise TypeError(f"metrics_window must be [start, end] (s), got {window!r}")
        lo, hi = self.metrics_window = tuple(_float(x, "metrics_window") for x in window)
        if not 0 <= lo < hi <= self.duration:
            raise ValueError("metrics_window must lie in [0, duration]")
        self.make_reference()
        self.make_actuator()
        self.make_encoder()
        self.make_feedback(self.make_plant())
        _ = self.tde_effort  # a bad sensors.tde_torque raises
        self._check_controllers()

    def _check_controllers(self) -> None:
        """Each controller of ``controllers:`` with the scenario's overrides, as compare builds it."""
        for kind, overrides in (self.controllers or {}).items():
            if not isinstance(overrides or {}, dict):
                raise TypeError(f"'controllers.{kind}' must be a mapping of gains, got {overrides!r}")
            try:
                self.controller(kind)
            except ValueError as exc:
                raise ValueError(f"controllers.{kind}: {exc}") from None

    def controller(self, kind: str, gain_files=(), gains=None) -> Controller:
        """The controller ``kind`` with shipped gains, then this scenario's overrides,
        ``gain_files`` (the user's files win over the scenario, as the gains ``cfontsm tune``
        searched did) and ``gains`` on top; its torque limit is always the plant's."""
        g = controller_gains(kind, rate_hz=1.0 / self.dt)
        g.update((self.controllers or {}).get(kind) or {})
        for f in gain_files:
            g.update(load_parameters(f, "controller").get(kind, {}))
        g.update(gains or {})
        g["torque_limit"] = self.torque_limit
        return make_controller(kind, g, 2, self.dt)

    def at_rate(self, rate_hz: float) -> "Scenario":
        """This scenario with the control period ``1 / rate_hz`` (delays in periods stay periods)."""
        sc = replace(self, dt=1.0 / float(rate_hz))
        sc.check()
        return sc

    @property
    def torque_limit(self) -> np.ndarray:
        """The actuator's limit (N m): the plant's, which every controller also gets."""
        return np.broadcast_to(np.asarray(self.plant.get("torque_limit", (20.0, 10.0)), float), (2,))

    @property
    def q0(self) -> np.ndarray:
        return np.asarray(self.initial.get("q", (0.0, 0.0)), float)

    def make_plant(self) -> CableDrivenArm:
        p = self.plant
        sections = {k: [{f: _numbers(v, f"disturbance.{k}[{i}].{f}") for f, v in item.items()}
                        for i, item in enumerate(self.disturbance.get(k) or ())] for k in ("sinusoids", "steps")}
        plant = CableDrivenArm(*plant_arm(p), Disturbance(sections["sinusoids"], sections["steps"]))
        plant.reset(self.q0)
        return plant

    def make_actuator(self) -> Actuator:
        a = self.plant.get("actuator") or {}
        return Actuator(self.torque_limit, a.get("mode", "none"),
                        _float(a.get("lag_s", 0.0), "plant.actuator.lag_s"),
                        _whole(a.get("delay_steps", 1), "plant.actuator.delay_steps"))

    def make_encoder(self) -> Encoder:
        s = self.sensors
        deg = {k: _float(s.get(k, d), f"sensors.{k}") for k, d in (("encoder_resolution_deg", 0.009),
                                                                   ("noise_std_deg", 0.0))}
        return Encoder(2, np.deg2rad(deg["encoder_resolution_deg"]), np.deg2rad(deg["noise_std_deg"]),
                       _whole(s.get("seed", 0), "sensors.seed"))

    def make_feedback(self, plant: CableDrivenArm) -> MotorFeedback | None:
        """``sensors.feedback: motor``: the encoders on the motors and the link angle estimated
        (:class:`~cfontsm_ros.control.link_estimate.LinkEstimator`, knowing the plant's J, Dm, Ks,
        Ds, cutoff ``sensors.estimate_cutoff_hz``, default 50 Hz); ``link`` (the default): None."""
        kind = self.sensors.get("feedback", "link")
        if kind not in ("link", "motor"):
            raise ValueError(f"sensors.feedback must be link or motor, got {kind!r}")
        if kind == "link":
            return None
        c = plant.cable
        cutoff = _float(self.sensors.get("estimate_cutoff_hz", 50.0), "sensors.estimate_cutoff_hz")
        return MotorFeedback(self.make_encoder(), LinkEstimator(c.J, c.Dm, c.Ks, c.Ds, cutoff))

    @property
    def tde_effort(self) -> bool:
        """``sensors.tde_torque: effort``: the TDE takes the torque applied, as the node's
        ``tde_torque: effort`` takes the joint state's; ``command`` (the default): its own output."""
        kind = self.sensors.get("tde_torque", "command")
        if kind not in ("command", "effort"):
            raise ValueError(f"sensors.tde_torque must be command or effort, got {kind!r}")
        return kind == "effort"

    def make_reference(self):
        r = dict(self.reference) or {"type": "sinusoids",
                                     "components": [{"amplitude": [0.5, 0.4], "frequency_hz": [0.25, 0.4]}]}
        kind = r.pop("type", "sinusoids")
        if kind == "sinusoids":
            components = [{k: _numbers(v, f"reference.components[{i}].{k}") for k, v in c.items()}
                          for i, c in enumerate(r["components"])]
            return Sinusoids(components, _numbers(r.get("offset", 0.0), "reference.offset"))
        if kind == "min_jerk":
            return MinimumJerk(_numbers(r["waypoints"], "reference.waypoints"), _float(r["move_s"], "reference.move_s"),
                               _float(r.get("dwell_s", 0.0), "reference.dwell_s"))
        if kind == "csv":
            f = Path(r["file"])
            return CsvTrajectory(f if f.is_absolute() or self.path is None else self.path.parent / f)
        raise ValueError(f"reference type must be sinusoids, min_jerk or csv, got {kind!r}")


def run_one(scenario: Scenario, kind: str, gain_files=(), gains=None, label="") -> tuple[Run, dict]:
    """One closed-loop run of controller ``kind`` on ``scenario`` (gains merged as
    :meth:`Scenario.controller` does), and its :func:`~cfontsm_ros.offline.metrics.metrics`."""
    ctrl = scenario.controller(kind, gain_files, gains)
    plant = scenario.make_plant()
    run = simulate(ctrl, plant, scenario.make_reference(), scenario.duration,
                   scenario.dt, encoder=scenario.make_encoder(), actuator=scenario.make_actuator(),
                   label=label, feedback=scenario.make_feedback(plant), tde_effort=scenario.tde_effort)
    return run, metrics(run, scenario.metrics_window, scenario.dt)
