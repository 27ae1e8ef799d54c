"""The batched (lockstep) forms against the scalar ones they stand for: the five laws equal to
1e-12 N m on every step of whole runs, the plant, actuator and encoder step for step, and whole
closed-loop runs' metrics."""

import numpy as np
import pytest

from cfontsm_ros.control import CONTROLLERS
from cfontsm_ros.offline.batch_control import BatchController
from cfontsm_ros.offline.batch_plant import BatchActuator, BatchArm, BatchEncoder
from cfontsm_ros.offline.compare import run_one
from cfontsm_ros.offline.family import Family
from cfontsm_ros.offline.lockstep import batchable, evaluate, simulate_columns
from cfontsm_ros.offline.scenario import Scenario
from cfontsm_ros.plant import Actuator, Disturbance, Encoder
from cfontsm_ros.plant.cable import reference_arm


def _perturbed(gains: dict) -> dict:
    """Another gain set inside the tuner's box: every gain moved, orders and exponents inside
    (0, 1). (The two forms sum the fractional memories in different orders, so they agree to
    rounding of sums whose terms grow as a dt^-(l+1): far outside the box, with a = 130, the
    differences reach 3e-11 N m.)"""
    out = {}
    for k, v in gains.items():
        v = np.asarray(v, float)
        if k in ("lambda", "lambda1", "lambda2", "b", "b1", "b2", "gamma"):
            out[k] = (0.5 * v + 0.3).tolist()
        elif k == "torque_limit":
            out[k] = v.tolist()
        else:
            out[k] = (0.8 * v + 0.01).tolist()
    return out


def _scalar_run(sc, ctrl):
    """One closed loop as simulate() runs it, returning every step's controller inputs and
    outputs (the replay of the law needs the measurements, which simulate does not log)."""
    plant, encoder, actuator = sc.make_plant(), sc.make_encoder(), sc.make_actuator()
    t = np.arange(int(round(sc.duration / sc.dt))) * sc.dt
    q_d, dq_d, ddq_d = sc.make_reference().sample(t)
    ctrl.reset()
    q_meas, tau, sat = [], [], []
    for k in range(t.size):
        q_meas.append(encoder.measure(plant.q, sc.dt))
        tau.append(ctrl.update(t[k], q_meas[-1], q_d[k], dq_d[k], ddq_d[k]))
        sat.append(ctrl.saturated)
        plant.step(actuator.apply(tau[-1], sc.dt), sc.dt)
    return t, np.array(q_meas), (q_d, dq_d, ddq_d), np.array(tau), np.array(sat)


def _rounding_scale(law) -> np.ndarray:
    """Per column, Mbar times the sum of |terms| of the fractional rate (N m): the scale of the
    rounding of that sum, which the two forms add up in different orders."""
    if not law._terms:
        return np.zeros(law.n)
    b = law._bank
    mag = (np.abs(b._coef[1]) * np.abs(b._state)).sum(axis=1) + np.abs(b._w0_rate * b._last)
    return (mag.reshape(law._b.shape) * law.g["mbar"]).max(axis=(0, 1))


@pytest.mark.slow
@pytest.mark.parametrize("kind", list(CONTROLLERS))
def test_batched_law_equals_the_scalar_law_on_every_step_of_whole_runs(kind):
    """Three columns (whole runs on plants of the train family; the shipped gains, and other
    gains from the tuner's box) replayed twice through one BatchController, reset between, with
    the samples their scalar controllers saw: equal to 1e-12 N m with the shipped gains; with
    any gains, to 1e-12 N m plus 16 eps of the fractional sum's terms (the two forms add those
    in different orders; measured: under 2 eps, up to 2e-11 N m for a = 80, l = 0.34)."""
    fam = Family.load("train")
    scs = [fam.scenario(i) for i in (0, 5, 11)]
    ctrls = [scs[0].controller(kind), scs[1].controller(kind, gains=_perturbed(scs[1].controller(kind).gains)),
             scs[2].controller(kind)]
    runs = [_scalar_run(sc, c) for sc, c in zip(scs, ctrls)]
    law = BatchController(kind, [c.gains for c in ctrls], scs[0].dt)
    t = runs[0][0]
    eps = np.finfo(float).eps
    for _ in range(2):
        law.reset()
        worst = np.zeros(3)
        for k in range(t.size):
            col = lambda i, k=k: np.stack([r[i][k] for r in runs], axis=1)  # noqa: E731
            refs = [np.stack([r[2][i][k] for r in runs], axis=1) for i in range(3)]
            tau, ok = law.update(t[k], col(1), *refs)
            assert ok.all()
            err = np.max(np.abs(tau - col(3)), axis=0)
            assert (err <= 1e-12 + 16 * eps * _rounding_scale(law)).all(), f"step {k}: {err}"
            worst = np.maximum(worst, err)
            assert np.array_equal(law.saturated, col(4)), f"step {k}"
        assert worst[[0, 2]].max() <= 1e-12, worst
    assert np.abs(runs[0][3]).max() > 0.1  # the runs did something


def test_batched_plant_actuator_encoder_equal_the_scalar_ones():
    dist = [Disturbance([{"amplitude": [0.5, 0.2], "frequency_hz": 1.3, "phase": 0.4}],
                        [{"time": 0.3, "value": [1.0, -0.5]}]), None, Disturbance()]
    plants = [reference_arm(0.4, [0.5, 1.1], 1.5, 1.1, dist[0], damping_scale=[0.7, 1.4]),
              reference_arm(), reference_arm(0.0, 0.3, 0.5, 0.8, dist[2])]
    for p, q0 in zip(plants, ([0.2, -0.3], [0.0, 0.0], [-0.5, 0.4])):
        p.reset(q0)
    acts = [Actuator([3.0, 1.0], "delay", 0.002, 3), Actuator([20.0, 10.0]), Actuator([5.0, 5.0], "lag", 0.004)]
    encs = [Encoder(2, 1.5e-4, 3e-4, 7), Encoder(2), Encoder(2, 1e-3)]
    steps, dt = 1500, 1e-3
    arm, act, enc = BatchArm(plants, dt, steps), BatchActuator(acts, dt), BatchEncoder(encs, steps)
    rng = np.random.default_rng(1)
    for k in range(steps):
        cmd = rng.normal(0.0, 4.0, (2, 3))
        q = arm.q.copy()
        q_meas = enc.measure(q)
        applied = act.apply(cmd)
        for c in range(3):
            assert np.array_equal(q_meas[:, c], encs[c].measure(q[:, c], dt)), k  # the same input: exact
            a = acts[c].apply(cmd[:, c], dt)
            np.testing.assert_allclose(applied[:, c], a, rtol=0, atol=1e-15)
            plants[c].step(a, dt)
        arm.step(applied, dt)
        scalar = np.array([p.state for p in plants]).T.reshape(4, 2, 3)
        np.testing.assert_allclose(arm.x, scalar, rtol=1e-12, atol=1e-12)
    assert np.abs(arm.x[1]).max() > 0.5  # it moved


def test_disturbance_sample_is_the_calls():
    d = Disturbance([{"amplitude": [0.3, 0.1], "frequency_hz": 0.7}, {"amplitude": 1.0, "frequency_hz": 3.0, "phase": 1.0}],
                    [{"time": 0.5, "value": [2.0, 1.0]}, {"time": 0.25, "value": -1.0}])
    t = np.arange(1000) * 1e-3
    np.testing.assert_allclose(d.sample(t), [d(x) for x in t], rtol=0, atol=1e-15)


@pytest.mark.parametrize("kind", ["cfontsm", "pid"])
def test_lockstep_runs_give_the_scalar_runs_metrics(kind):
    fam = Family.load("train")
    scs = [fam.scenario(i) for i in (2, 7)]
    for sc in scs:
        sc.duration, sc.metrics_window = 3.0, (1.0, 3.0)
    for m, sc in zip(simulate_columns(kind, [({}, sc) for sc in scs]), scs):
        ref = run_one(sc, kind)[1]
        for key in ("rmse", "max_abs_error", "rms_torque", "chattering", "time_saturated"):
            np.testing.assert_allclose(m[key], ref[key], rtol=1e-6, atol=1e-12, err_msg=key)
        assert not m["diverged"] and m["samples"] == ref["samples"]


def test_a_diverging_column_stops_as_the_scalar_run_and_leaves_the_others_alone():
    fam = Family.load("train")
    sc = fam.scenario(0)
    sc.duration, sc.metrics_window = 2.0, (0.5, 2.0)
    sc.plant["torque_limit"] = [1e6, 1e6]
    bad = {"mbar": [3.0, 3.0]}  # Mbar far over 2 M: unstable
    m_bad, m_good = simulate_columns("tdc_pd", [(bad, sc), ({}, sc)])
    ref = run_one(sc, "tdc_pd", gains=bad)[1]
    assert m_bad["diverged"] and ref["diverged"]
    assert abs(m_bad["samples"] - ref["samples"]) <= 10  # the same check, every 10 periods
    assert not m_good["diverged"]
    np.testing.assert_allclose(m_good["rmse"], run_one(sc, "tdc_pd")[1]["rmse"], rtol=1e-6)


def test_evaluate_over_two_workers_is_the_one_process_result():
    fam = Family.load("train")
    scs = [fam.scenario(i) for i in range(3)]
    for sc in scs:
        sc.duration, sc.metrics_window = 0.5, (0.1, 0.5)
    sets = [{}, {"k1": [20.0, 20.0]}]
    one = evaluate("fontsm_integral", sets, scs, workers=1)
    two = evaluate("fontsm_integral", sets, scs, workers=2)
    assert [[m["rmse"] for m in row] for row in one] == [[m["rmse"] for m in row] for row in two]
    assert one[0][0]["rmse"] != one[1][0]["rmse"]


@pytest.mark.parametrize("workers", [1, 2])
def test_evaluate_runs_what_lockstep_does_not_model_as_the_scalar_run(workers):
    """Motor-side feedback and the TDE on the applied torque are not in the lockstep form: those
    scenarios are run by ``simulate`` (a tuning on them used to get the link-feedback figures),
    beside the batched ones, in order."""
    mf, mf_slow, link = (Scenario.load(n) for n in ("motor_feedback", "motor_feedback_slow", "nominal"))
    effort = Scenario.load("nominal")
    effort.sensors = {**effort.sensors, "tde_torque": "effort"}
    scs = [mf, link, effort, mf_slow]
    for sc in scs:
        sc.duration, sc.metrics_window = 1.5, (0.5, 1.5)
    assert [batchable(sc) for sc in scs] == [False, True, False, False]
    sets = [{}, {"k1": [20.0, 20.0]}]
    got = evaluate("cfontsm", sets, scs, workers=workers)
    for g, row in zip(sets, got):
        for sc, m in zip(scs, row):
            assert m["rmse"] == pytest.approx(run_one(sc, "cfontsm", gains=g)[1]["rmse"], rel=1e-6, abs=1e-12), sc.name
    with pytest.raises(ValueError, match="not modelled in lockstep"):
        simulate_columns("cfontsm", [({}, mf)])
