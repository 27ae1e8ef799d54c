"""Absolute plant parameters: base-parameter link dynamics, the ``plant.model`` of scenario
files, and the TDE check of Mbar against the model."""

import numpy as np
import pytest
import yaml

from cfontsm_ros.offline.arm_model import ArmModel, tde_check
from cfontsm_ros.offline.compare import run_one
from cfontsm_ros.offline.scenario import Scenario
from cfontsm_ros.plant import BaseArm, TwoLinkArm

REF = ArmModel.reference()
rng = np.random.default_rng(3)
STATES = [(rng.uniform(-np.pi, np.pi, 2), rng.uniform(-3, 3, 2)) for _ in range(10)]


@pytest.mark.parametrize("payload,inertia", [(0.0, 1.0), (0.7, 1.0), (0.3, 1.4)])
def test_base_arm_has_the_link_arms_dynamics(payload, inertia):
    """The same M, C, G from the five base parameters, also after a payload and a scale."""
    links = TwoLinkArm().scaled(inertia).with_payload(payload)
    base = TwoLinkArm().base_arm().scaled(inertia).with_payload(payload)
    for q, dq in STATES:
        np.testing.assert_allclose(base.mass_matrix(q), links.mass_matrix(q), rtol=1e-12)
        np.testing.assert_allclose(base.bias(*q, *dq), links.bias(*q, *dq), rtol=1e-12)
    np.testing.assert_allclose(base.base(), links.base(), rtol=1e-12)


def test_base_parameters_of_the_reference_arm():
    m1, l1, lc1, m2, l2, lc2, g = 1.0, 0.3, 0.15, 0.6, 0.25, 0.125, 9.81
    i1, i2 = m1 * l1**2 / 12, m2 * l2**2 / 12
    expected = (i1 + m1 * lc1**2 + i2 + m2 * (l1**2 + lc2**2), m2 * l1 * lc2, i2 + m2 * lc2**2,
                g * (m1 * lc1 + m2 * l1), g * m2 * lc2)
    np.testing.assert_allclose(TwoLinkArm().base(), expected, rtol=1e-12)


def test_base_arm_refuses_an_inertia_that_is_not_positive_definite():
    with pytest.raises(ValueError, match="positive definite"):
        BaseArm(0.03, 0.0225, 0.0125, 3.0, 0.7)  # p1 p3 < p3^2 + p2^2
    with pytest.raises(ValueError, match="link lengths"):
        BaseArm(*TwoLinkArm().base()).with_payload(0.5)


def _scenario(tmp_path, plant: dict, name="arm") -> Scenario:
    path = tmp_path / f"{name}.yaml"
    path.write_text(yaml.safe_dump({"name": name, "duration": 2.0, "metrics_window": [1.0, 2.0],
                                    "plant": plant}))
    return Scenario.load(path)


def _rmse(sc: Scenario) -> list:
    return run_one(sc, "tdc_pd")[1]["rmse"]


@pytest.mark.parametrize("changes", [{}, {"stiffness_scale": 0.5, "friction_scale": 1.3, "inertia_scale": 0.8},
                                     {"payload": 0.5}])
def test_a_model_simulates_as_the_arm_it_describes(tmp_path, changes):
    """The reference arm written as plant.model runs exactly as the reference arm, and the
    payload and scales apply on top of a model as they do on the reference arm."""
    by_scales = _scenario(tmp_path, dict(changes), "scales")
    by_model = _scenario(tmp_path, {"model": REF.to_mapping(12), **changes}, "model")
    np.testing.assert_allclose(_rmse(by_model), _rmse(by_scales), rtol=1e-9)
    assert np.isfinite(_rmse(by_model)).all()


def test_a_changed_model_is_another_arm(tmp_path):
    heavy = REF.to_mapping()
    heavy.update(p1=1.3 * heavy["p1"], Ks=[400.0, 250.0])
    assert _rmse(_scenario(tmp_path, {"model": heavy})) != pytest.approx(_rmse(_scenario(tmp_path, {})), rel=1e-3)


@pytest.mark.parametrize("edit,match", [
    (lambda m: m.pop("Ks"), r"missing \['Ks'\]"),
    (lambda m: m.update(mass=1.0), "unknown plant.model keys.*mass"),
    (lambda m: m.update(Ks=[800.0, -1.0]), r"plant.model.Ks = \[800.0, -1.0\]: must be > 0"),
    (lambda m: m.update(Fc=[0.3]), "plant.model.Fc must be a list of 2"),
    (lambda m: m.update(p2="heavy"), "plant.model.p2 must be a number"),
    (lambda m: m.update(p1=0.02), "positive definite"),
    (lambda m: m.pop("link_lengths") and m.update(), None),  # fine without a payload
])
def test_model_errors_name_the_key(tmp_path, edit, match):
    m = REF.to_mapping()
    edit(m)
    if match is None:
        _scenario(tmp_path, {"model": m})
        return
    with pytest.raises(ValueError, match=match):
        _scenario(tmp_path, {"model": m})


def test_a_payload_on_a_model_needs_its_link_lengths(tmp_path):
    m = REF.to_mapping()
    del m["link_lengths"]
    with pytest.raises(ValueError, match=r"plant.payload = 0.5 kg: .*link_lengths"):
        _scenario(tmp_path, {"model": m, "payload": 0.5})


def test_mapping_round_trip():
    back = ArmModel.from_mapping(REF.to_mapping(15))
    np.testing.assert_allclose(back.arm.base(), REF.arm.base(), rtol=1e-14)
    assert back.cable == REF.cable


def _norm_closed_form(m11, m12, m22, mbar) -> float:
    """|| I - M^-1 diag(mbar) ||_2 of a 2x2 M, by hand: the explicit inverse, then the largest
    singular value sqrt((T + sqrt(T^2 - 4 D^2)) / 2), T the sum of squared entries, D the determinant."""
    det = m11 * m22 - m12 * m12
    a = 1 - m22 * mbar[0] / det
    b = m12 * mbar[1] / det
    c = m12 * mbar[0] / det
    d = 1 - m11 * mbar[1] / det
    t, dd = a * a + b * b + c * c + d * d, a * d - b * c
    return float(np.sqrt((t + np.sqrt(t * t - 4 * dd * dd)) / 2))


@pytest.mark.parametrize("mbar", [[0.0331554, 0.00765751], [0.1, 0.02], [0.3, 0.06]])
def test_tde_check_against_the_closed_form(mbar):
    arm, j = REF.arm, REF.cable.J
    r = tde_check(arm, REF.cable, mbar)
    expected = max(_norm_closed_form(m11 + j[0], m12, m22 + j[1], mbar)
                   for m11, m12, m22 in (arm.inertia(x) for x in np.linspace(-np.pi, np.pi, 361)))
    assert r["norm_max"] == pytest.approx(expected, rel=1e-9)
    assert r["ok"] == (expected < 1)
    m11_min = min(arm.inertia(x)[0] for x in np.linspace(-np.pi, np.pi, 361))
    np.testing.assert_allclose(r["upper"], [2 * (m11_min + j[0]), 2 * (arm.inertia(0.0)[2] + j[1])])


def test_tde_check_shipped_and_too_large():
    assert tde_check(REF.arm, REF.cable, [0.0331554, 0.00765751])["ok"]  # the shipped cfontsm gains
    assert not tde_check(REF.arm, REF.cable, [0.3, 0.06])["ok"]
