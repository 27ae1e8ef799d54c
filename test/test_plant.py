"""Link dynamics identities and the rigid sanity plant."""

import numpy as np
import pytest

from cfontsm_ros.plant import RigidArmPlant, TwoLinkArm

ARM = TwoLinkArm()
rng = np.random.default_rng(0)
STATES = [(rng.uniform(-np.pi, np.pi, 2), rng.uniform(-3, 3, 2)) for _ in range(20)]


@pytest.mark.parametrize("q,dq", STATES)
def test_mass_matrix_spd(q, dq):
    m = ARM.mass_matrix(q)
    np.testing.assert_allclose(m, m.T)
    assert np.all(np.linalg.eigvalsh(m) > 0)


@pytest.mark.parametrize("q,dq", STATES)
def test_mdot_minus_2c_skew(q, dq):
    h = 1e-6
    mdot = (ARM.mass_matrix(q + h * dq) - ARM.mass_matrix(q - h * dq)) / (2 * h)
    n = mdot - 2 * ARM.coriolis(q, dq)
    np.testing.assert_allclose(n, -n.T, atol=1e-8)


def test_energy_conserved_without_damping_friction_input():
    plant = RigidArmPlant(J=(0, 0), Dm=(0, 0), Fc=(0, 0), Fv=(0, 0), q0=(0.3, -0.5), substeps=4)

    def energy():
        q, dq = plant.q, plant.dq
        a = plant.arm
        y1 = a.lc1 * np.sin(q[0])
        y2 = a.l1 * np.sin(q[0]) + a.lc2 * np.sin(q[0] + q[1])
        return 0.5 * dq @ a.mass_matrix(q) @ dq + a.g * (a.m1 * y1 + a.m2 * y2)

    e0 = energy()
    for _ in range(3000):  # 3 s of free swinging
        plant.step(np.zeros(2), 1e-3)
    assert abs(energy() - e0) < 1e-6 * abs(e0) + 1e-8
    assert np.max(np.abs(plant.dq)) > 1.0  # it did swing
