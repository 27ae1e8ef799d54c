"""The arm's parameters that ``sim_plant`` and ``drive_emulator`` share: a scenario file to take
the arm from, and changes on top of it. Declared read-only: another arm is a restart."""

from __future__ import annotations

from ..offline.scenario import Scenario, plant_arm
from ..plant import CableDrivenArm, changed
from .common import descriptor


def declare_arm(node) -> CableDrivenArm:
    """Declare ``plant_file``, ``payload`` and the ``*_scale`` parameters on ``node`` and build
    the plant: the file's arm (a scenario's ``plant:`` section, e.g. the ``plant.model`` that
    ``cfontsm identify`` writes; empty: our reference arm), with the payload and scales applied
    on top, as a scenario applies its own. ValueError naming a bad parameter."""
    def p(name, value, doc, low=None, high=None):
        return node.declare_parameter(name, value, descriptor(doc, low, high, read_only=True)).value

    path = p("plant_file", "", "scenario file whose plant: section is the arm (empty: the reference arm)")
    scales = {k: p(k, d, doc, 0.0, 100.0) for k, d, doc in (
        ("payload", 0.0, "kg at the tip of link 2"), ("stiffness_scale", 1.0, "times Ks"),
        ("friction_scale", 1.0, "times Fc and Fv"), ("inertia_scale", 1.0, "times every inertia"))}
    if scales["stiffness_scale"] <= 0 or scales["inertia_scale"] <= 0:
        raise ValueError("parameters 'stiffness_scale' and 'inertia_scale' must be > 0")
    try:
        arm, cable = plant_arm(Scenario.load(path).plant) if path else plant_arm({})
        return CableDrivenArm(*changed(arm, cable, **scales))
    except ValueError as exc:
        raise ValueError(f"parameter 'plant_file' = {path!r}: {exc}" if path else f"parameter 'payload': {exc}") from None
