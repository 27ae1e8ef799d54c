"""The link angle estimated from the motor side: against the plant's own link angle, at rest and
in motion, in a closed loop offline, and in the bridge against the emulated drives' plant."""

import math
import time

import numpy as np
import pytest

from cfontsm_ros.control.link_estimate import LinkEstimator
from cfontsm_ros.offline.compare import run_one
from cfontsm_ros.offline.scenario import Scenario
from cfontsm_ros.plant import CableDrivenArm, CableParameters

C = CableParameters()
DT = 1e-3


def _estimator(cutoff_hz=50.0, cable=C):
    return LinkEstimator(cable.J, cable.Dm, cable.Ks, cable.Ds, cutoff_hz)


def test_at_rest_the_deflection_is_the_torque_over_ks():
    est = _estimator()
    th, tau = [0.31, -0.2], [2.4, -0.7]
    for k in range(3):
        q, dq = est.update(k * DT, th, tau, [0.0, 0.0])
    np.testing.assert_allclose(q, [th[j] - tau[j] / C.Ks[j] for j in range(2)], rtol=0, atol=1e-12)
    np.testing.assert_allclose(dq, 0.0, atol=1e-12)
    est.reset()
    est.update(0.0, [0.0, 0.0], [0.0, 0.0])
    rng = np.random.default_rng(0)
    t = 0.0
    for _ in range(2000):  # a torque step, sampled unevenly: the deflection settles to tau / Ks
        t += rng.uniform(0.3, 3.0) * DT
        q, _ = est.update(t, [0.0, 0.0], tau)
    np.testing.assert_allclose(q, [-tau[0] / C.Ks[0], -tau[1] / C.Ks[1]], rtol=1e-6)


def _open_loop(seconds=3.0, cutoff_hz=50.0, uneven=False):
    """The plant driven by smooth torques (0.5-3 Hz) from its gravity equilibrium; the estimate
    from its exact motor angle and the torque, sampled every 1 ms or (``uneven``) every 0.5-3 ms.
    Returns the link, motor and estimated angles."""
    plant = CableDrivenArm()
    q0 = (-1.2, 0.4)
    plant.reset(q0)
    g = plant.holding_torque(q0)
    est = _estimator(cutoff_hz)
    rng = np.random.default_rng(1)
    q, th, qh = [], [], []
    t, tau = 0.0, g
    while t < seconds:
        q.append(plant.q)
        th.append(plant.th)
        qh.append(est.update(t, plant.th.tolist(), tau.tolist())[0])  # the torque of the interval that ended
        h = DT * (rng.uniform(0.5, 3.0) if uneven else 1.0)
        tau = g + [1.5 * math.sin(2 * math.pi * 0.5 * t) + 0.5 * math.sin(2 * math.pi * 3 * t),
                   0.6 * math.sin(2 * math.pi * 0.8 * t)]
        plant.step(tau, h)
        t += h
    return np.array(q), np.array(th), np.array(qh)


@pytest.mark.parametrize("uneven", [False, True])
def test_in_motion_the_estimate_follows_the_link(uneven):
    q, th, qh = _open_loop(uneven=uneven)
    late = slice(500, None)
    raw = np.sqrt(np.mean((th - q)[late] ** 2, axis=0))     # using the motor angle as the link's
    err = np.sqrt(np.mean((qh - q)[late] ** 2, axis=0))
    assert np.all(raw > 1e-3)                               # the cables deflect by mrad
    assert np.all(err < 0.05 * raw), (err, raw)             # the estimate takes off over 95 % of it


def test_a_closed_loop_on_the_estimate_tracks_offline():
    """cfontsm on the estimate, the torque one period late: tracks within a few mrad; on the raw
    motor angle the cable's static deflection alone is an error of that size."""
    sc = Scenario.load("motor_feedback")
    sc.plant["actuator"] = {"mode": "delay", "delay_steps": 1}
    sc.duration, sc.metrics_window = 6.0, (3.0, 6.0)
    m = run_one(sc, "cfontsm")[1]
    assert not m["diverged"] and max(m["rmse"]) < 2e-3, m["rmse"]


def test_estimator_refuses_bad_parameters():
    with pytest.raises(ValueError, match="Ks > 0"):
        LinkEstimator([0.02, 0.015], [0.2, 0.15], [800.0, 0.0], [2.0, 1.2], 50.0)
    with pytest.raises(ValueError, match="cutoff_hz"):
        LinkEstimator(C.J, C.Dm, C.Ks, C.Ds, 450.0)


@pytest.mark.can
def test_the_bridge_estimates_the_link_angle_of_motor_encoders():
    """MIT drives measuring the motors: the bridge's joint state is the estimate, its motor angle
    what the drives measured; against the emulator's plant the estimated deflection th - q_hat is
    the cable's (compared, not the angles: the plant's state is read when the cycle ends, the
    sample is older, and the arm moves meanwhile). Joint 1's torque holds a deflection of a few
    mrad; joint 2's swings at 12 rad/s, where the link moves little for the deflection it
    makes. The premise: the bridge takes 200+ samples a second (its loop asks for about 1000).
    The estimator takes the motor angle as moving linearly between two samples; at 100 a second
    joint 2's error rises to about 0.3 of the deflection, at 50 to 0.8-0.95, whether or not the
    truth is taken at the sample's stamp (the cable's mode is near 30 Hz), so a host that
    cycles slower skips this test with the figure."""
    from cfontsm_ros.emulation.loopback import VirtualArm

    arm = VirtualArm("mit", feedback="motor", feedback_timeout=0.5, estimator=_estimator())
    try:
        b = arm.bridge
        end = time.monotonic() + 1.0
        while not math.isfinite(b.sample.stamp) and time.monotonic() < end:
            b.cycle(time.monotonic(), None)
            time.sleep(0.0008)
        assert b.enable(True, time.monotonic())[0]
        raw, est, stamps = [], [], set()
        t0 = time.monotonic()
        while time.monotonic() - t0 < 2.0:
            t = time.monotonic() - t0
            s = b.cycle(time.monotonic(), np.array([2.0 + 0.5 * math.sin(2 * t), 1.2 * math.sin(12 * t)]))
            if t > 1.0 and all(arm.drives.enabled()):
                true = arm.emulator.plant.th - arm.emulator.plant.q
                raw.append(true)
                est.append((s.th - s.q) - true)
                stamps.add(s.stamp)
            time.sleep(0.0008)
        assert b.mode.value == "running", b.cause
        if len(stamps) < 200:  # over the last second
            pytest.skip(f"the estimate not judged: the bridge took {len(stamps)} samples in 1 s, under 200 "
                        "(the host is slow or loaded)")
        raw, est = np.sqrt(np.mean(np.square(raw), axis=0)), np.sqrt(np.mean(np.square(est), axis=0))
        assert raw[0] > 1e-3 and np.all(est < 0.5 * raw), (est, raw)
    finally:
        arm.close()
