"""Differentiation of stamped samples and the time delay estimate."""

import numpy as np
import pytest

from cfontsm_ros.control.differentiator import Differentiator
from cfontsm_ros.control.tde import TimeDelayEstimator

DT = 1e-3


def parabola(t):
    return np.array([3.0 * t**2 + t, -2.0 * t**2])


def test_uneven_spacing_exact_for_parabola():
    d = Differentiator(2, min_dt=0.5 * DT, max_gap=10 * DT)
    rng = np.random.default_rng(0)
    t = 0.0
    for _ in range(50):
        t += DT * rng.uniform(0.6, 3.0)
        d.update(t, parabola(t))
    np.testing.assert_allclose(d.ddq, [6.0, -4.0], rtol=1e-6)


def test_duplicates_too_close_and_out_of_order_are_held():
    d = Differentiator(2, min_dt=0.5 * DT, max_gap=10 * DT)
    for k in range(5):
        d.update(k * DT, parabola(k * DT))
    before = d.ddq.copy(), d.dq.copy()
    assert not d.update(4 * DT, parabola(4 * DT) + 1.0)       # duplicate stamp
    assert not d.update(4.1 * DT, parabola(4.1 * DT) + 1.0)   # 0.1 period later
    assert not d.update(2 * DT, parabola(2 * DT))             # out of order
    np.testing.assert_array_equal(d.ddq, before[0])
    np.testing.assert_array_equal(d.dq, before[1])
    assert d.update(5 * DT, parabola(5 * DT))
    np.testing.assert_allclose(d.ddq, [6.0, -4.0], rtol=1e-6)


def test_a_gap_restarts_the_acceleration_and_differences_the_velocity_across_it():
    d = Differentiator(2, min_dt=0.5 * DT, max_gap=10 * DT)
    for k in range(5):
        d.update(k * DT, parabola(k * DT))
    d.update(0.016, parabola(0.016))  # 12 ms later
    assert d.count == 1
    np.testing.assert_array_equal(d.ddq, 0.0)
    np.testing.assert_allclose(d.dq, (parabola(0.016) - parabola(0.004)) / 0.012)  # not 0: s would step
    d.update(0.017, parabola(0.017))
    np.testing.assert_array_equal(d.ddq, 0.0)  # from two samples after the gap on
    d.update(0.018, parabola(0.018))
    np.testing.assert_allclose(d.ddq, [6.0, -4.0], rtol=1e-6)


def test_tde_recovers_lumped_dynamics_on_ideal_plant():
    # Plant M ddq + N = tau with N = 1.5 N m and Mbar = M: N_hat = tau - M ddq = N.
    m, n_true = 0.05, 1.5
    tde = TimeDelayEstimator(1)
    tau = np.array([3.0])
    ddq = (tau - n_true) / m
    n_hat = tde.update(np.array([m]), tau, ddq, DT, TimeDelayEstimator.filter_rate(np.zeros(1)), True)
    assert n_hat[0] == pytest.approx(n_true)


def test_low_pass_divides_noise_and_lags():
    rng = np.random.default_rng(4)
    noise = rng.normal(size=20000)
    for fc in (0.0, 50.0):
        tde = TimeDelayEstimator(1)
        rate = TimeDelayEstimator.filter_rate(np.array([fc]))
        out = [tde.update(np.ones(1), np.zeros(1), np.array([x]), DT, rate, k == 0)[0]
               for k, x in enumerate(noise)]
        # first-order filter on white noise: std ratio sqrt(alpha / (2 - alpha))
        a = 1 - np.exp(-2 * np.pi * fc * DT) if fc else 1.0
        assert np.std(out[100:]) == pytest.approx(np.sqrt(a / (2 - a)), rel=0.05)
