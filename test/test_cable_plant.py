"""The cable-driven reference plant, its actuator, encoders and disturbance."""

import numpy as np
import pytest

from cfontsm_ros.plant import Actuator, CableDrivenArm, CableParameters, Disturbance, Encoder, TwoLinkArm


def test_energy_conserved_without_damping_friction_input():
    cable = CableParameters(Dm=(0.0, 0.0), Ds=(0.0, 0.0), Fc=(0.0, 0.0), Fv=(0.0, 0.0))
    plant = CableDrivenArm(cable=cable, substeps=4)
    plant.reset(state=[0.4, -0.3, 0.0, 0.0, 0.45, -0.2, 0.0, 0.0])  # cables stretched
    e0 = plant.energy()
    for _ in range(4000):
        plant.step((0.0, 0.0), 5e-4)
    assert abs(plant.energy() - e0) < 1e-6 * abs(e0) + 1e-9
    assert np.max(np.abs(plant.dq)) > 0.5  # it moved


def test_equilibrium_is_at_rest_with_gravity_deflection():
    plant = CableDrivenArm()
    q0 = (0.3, 0.2)
    plant.reset(q0)
    x = plant._x
    deriv = plant._f(*x, *plant.holding_torque(q0), 0.0, 0.0)
    np.testing.assert_allclose(deriv, 0.0, atol=1e-10)
    np.testing.assert_allclose(plant.th - plant.q, plant.arm.gravity(plant.q) / plant.cable.Ks)


def test_settles_to_static_deflection_under_gravity():
    # Start without deflection and a constant motor torque; damping brings it to rest where
    # the cable carries gravity: th - q = G(q) / Ks. (Smooth Coulomb friction only creeps
    # there, over tens of seconds, so this run has viscous friction alone.)
    plant = CableDrivenArm(cable=CableParameters(Fc=(0.0, 0.0), Fv=(0.5, 0.3)))
    q0 = np.array([-np.pi / 2 + 0.3, 0.2])  # near hanging: a stable rest
    plant.reset(state=[q0[0], q0[1], 0, 0, q0[0], q0[1], 0, 0])
    tau = plant.holding_torque(q0)
    for _ in range(30000):
        plant.step(tau, 1e-3)
    assert np.max(np.abs(plant.dq)) < 1e-9
    deflection = plant.th - plant.q
    assert np.all(deflection > 1e-4)  # gravity really loads the cables
    np.testing.assert_allclose(deflection, plant.arm.gravity(plant.q) / plant.cable.Ks, rtol=1e-6)


def test_substeps_converge():
    def final(sub):
        plant = CableDrivenArm(substeps=sub)
        plant.reset((-1.2, 0.4))
        g = plant.holding_torque((-1.2, 0.4))
        for k in range(3000):
            plant.step(g + [0.5 * np.sin(6e-3 * k), 0.2 * np.sin(9e-3 * k)], 1e-3)
        return plant.q
    assert np.max(np.abs(final(2) - final(16))) < 1e-6


def test_payload_moves_centre_of_mass_to_tip():
    arm = TwoLinkArm().with_payload(0.5)
    assert arm.m2 == pytest.approx(1.1)
    assert arm.lc2 == pytest.approx((0.6 * 0.125 + 0.5 * 0.25) / 1.1)
    assert arm.gravity(np.zeros(2))[1] == pytest.approx((0.6 * 0.125 + 0.5 * 0.25) * 9.81)


def test_actuator_limit_delay_lag():
    a = Actuator([2.0, 1.0], "delay")
    np.testing.assert_array_equal(a.apply([5.0, -0.5], 1e-3), [0.0, 0.0])
    np.testing.assert_array_equal(a.apply([0.0, 0.0], 1e-3), [2.0, -0.5])
    two = Actuator([10.0, 10.0], "delay", delay_steps=2)
    outs = [two.apply([float(k), 0.0], 1e-3)[0] for k in range(1, 5)]
    assert outs == [0.0, 0.0, 1.0, 2.0]
    lag = Actuator([10.0, 10.0], "lag", lag_s=0.01)
    for _ in range(10):
        out = lag.apply([1.0, 1.0], 1e-3)
    np.testing.assert_allclose(out, 1 - np.exp(-1.0))
    with pytest.raises(ValueError, match="mode"):
        Actuator([1.0, 1.0], "backlash")


def test_encoder_quantises_and_noise_is_seeded():
    res = np.deg2rad(0.009)
    enc = Encoder(2, res)
    q = enc.measure(np.array([0.1234567, -0.5]), 1e-3)
    np.testing.assert_allclose(q / res, np.round(q / res), atol=1e-9)
    assert np.max(np.abs(q - [0.1234567, -0.5])) <= res / 2
    a, b = Encoder(2, 0.0, 1e-3, seed=3), Encoder(2, 0.0, 1e-3, seed=3)
    np.testing.assert_array_equal(a.measure(np.zeros(2), 1e-3), b.measure(np.zeros(2), 1e-3))
    enc.measure(np.array([0.1234567 + 10 * res, -0.5]), 1e-3)
    assert enc.velocity()[0] == pytest.approx(10 * res / 1e-3, rel=0.2)


def test_disturbance_sines_and_steps():
    d = Disturbance([{"amplitude": [1.0, 0.5], "frequency_hz": 1.0}],
                    [{"time": 2.0, "value": [3.0, -1.0]}])
    assert d(0.25) == pytest.approx([1.0, 0.5])
    assert d(2.25) == pytest.approx([4.0, -0.5])
