"""The five controllers: validation, safety on bad input, gain changes, tracking, Lemma 2."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from cfontsm_ros.config import controller_gains
from cfontsm_ros.control import CONTROLLERS, ControlError, NonFiniteInputError, ParameterError, make_controller
from cfontsm_ros.control.reaching_law import discrete_band, settling_time_bound
from cfontsm_ros.control.trajectory import Sinusoid
from cfontsm_ros.offline.sim import rmse, simulate
from cfontsm_ros.plant import Encoder, RigidArmPlant

DT = 1e-3
KINDS = list(CONTROLLERS)


def build(kind, **overrides):
    return make_controller(kind, {**controller_gains(kind), **overrides}, 2, DT)


def feed(ctrl, steps, q=lambda k: [0.01 * k * DT, 0.0]):
    return np.array([ctrl.update(k * DT, q(k), [0.1, -0.1], [0.0, 0.0], [0.0, 0.0])
                     for k in range(steps)])


@pytest.mark.parametrize("kind", KINDS)
def test_tracks_sinusoid_on_rigid_arm(kind):
    ref = Sinusoid([0.5, 0.4], [0.25, 0.4])
    run = simulate(build(kind), RigidArmPlant(), ref, 4.0, DT, encoder=Encoder(2, np.deg2rad(0.009)))
    assert not run.diverged, run.reason
    err = rmse(run.error()[2000:])
    bound = 0.02 if kind == "pid" else 2e-3  # rad; the reference swings 0.5 rad
    assert np.all(err < bound), err
    assert np.all(np.abs(run.tau) <= controller_gains(kind)["torque_limit"])


@pytest.mark.parametrize("name,value,words", [
    ("lambda1", 1.0, "[0.001, 0.999]"), ("lambda2", 1e-12, "[0.001, 0.999]"), ("b1", 0.0, "(0, 1)"),
    ("gamma", 1.2, "(0, 1)"),
    ("mbar", -0.1, "(0, inf)"), ("k1", np.nan, "(0, inf)"), ("tde_cutoff_hz", -1.0, "[0, inf)"),
    ("a2", [1.0, 2.0, 3.0], "one per joint"), ("torque_limit", "big", "not a number"),
])
def test_bad_gain_names_parameter_value_and_range(name, value, words):
    with pytest.raises(ParameterError) as info:
        build("cfontsm", **{name: value})
    msg = str(info.value)
    assert name in msg and words in msg


def test_unknown_and_missing_gains():
    with pytest.raises(ParameterError, match="'k3'.*unknown"):
        build("cfontsm", k3=1.0)
    gains = controller_gains("pid")
    del gains["ki"]
    with pytest.raises(ParameterError, match="'ki'.*missing"):
        make_controller("pid", gains, 2, DT)


def test_rejected_set_changes_nothing():
    ctrl = build("cfontsm")
    before = dict(ctrl.gains)
    with pytest.raises(ParameterError, match="lambda2"):
        ctrl.set_gains({"k1": 50.0, "lambda2": 1.5})
    assert all(np.array_equal(before[k], ctrl.gains[k]) for k in before)


def test_a_set_that_cannot_be_built_leaves_the_old_gains_in_force(monkeypatch):
    ctrl = build("cfontsm")
    feed(ctrl, 50)
    before, coef = dict(ctrl.gains), ctrl._manifold._bank._coef

    def fail(*args):
        raise ValueError("exponential tail misses tol")
    monkeypatch.setattr("cfontsm_ros.control.fractional._tail", fail)
    with pytest.raises(ValueError, match="tail"):
        ctrl.set_gains({"k1": 50.0, "lambda1": 0.5})
    assert all(np.array_equal(before[k], ctrl.gains[k]) for k in before)
    assert ctrl._manifold._bank._coef is coef and ctrl._manifold._bank.orders[0] == before["lambda1"][0]


def test_one_value_applies_to_every_joint():
    assert build("cfontsm", k1=[45.0]).gains["k1"].tolist() == [45.0, 45.0]


@pytest.mark.parametrize("gain,live", [("b2", False), ("b1", False), ("k1", True), ("lambda1", True),
                                       ("lambda2", True), ("a2", True), ("mbar", True)])
def test_only_live_gains_leave_the_torque_as_implied(gain, live):
    """A 20 % change at a 2 mrad error: live gains move the torque by hundredths of a N m, b
    steps the fractional memory's input (it holds sig(e)^b of the old b) by over 1 N m."""
    a, b = build("cfontsm", torque_limit=1e3), build("cfontsm", torque_limit=1e3)
    settle = lambda k: [0.098 - 0.02 * np.exp(-k / 30), -0.1]  # e: 22 -> 2 mrad
    feed(a, 300, q=settle)
    feed(b, 300, q=settle)
    assert {s.name: s for s in CONTROLLERS["cfontsm"].GAINS}[gain].live is live
    b.set_gains({gain: b.gains[gain] * 0.8})
    args = (300 * DT, settle(300), [0.1, -0.1], [0.0, 0.0], [0.0, 0.0])
    jump = np.abs(b.update(*args) - a.update(*args)).max()
    assert bool(jump < 0.2) == live, jump  # N m


def test_overflow_faults_instead_of_being_clamped():
    ctrl = build("cfontsm")
    feed(ctrl, 3)
    with pytest.raises(ControlError, match="non-finite torque"):
        for k in range(3, 6):
            ctrl.update(k * DT, [1e303, 0.0], [0.1, -0.1], [0.0, 0.0], [0.0, 0.0])


@pytest.mark.parametrize("kind", KINDS)
def test_setting_same_gains_keeps_state(kind):
    a, b = build(kind), build(kind)
    ta, tb = feed(a, 200), feed(b, 100)
    b.set_gains(dict(b.gains))
    tb = np.vstack([tb, [b.update(k * DT, [0.01 * k * DT, 0.0], [0.1, -0.1], [0, 0], [0, 0])
                         for k in range(100, 200)]])
    np.testing.assert_allclose(ta, tb, rtol=0, atol=1e-12)


@pytest.mark.parametrize("kind", KINDS)
def test_advance_between_updates_changes_nothing(kind):
    """The node calls advance() after publishing: the torques are those of update() alone,
    to the bit, through a gain change; update_list() returns update()'s values."""
    a, b = build(kind), build(kind)
    for k in range(200):
        if k == 100:
            live = {spec.name: a.gains[spec.name] * 0.9 for spec in a.GAINS if spec.live}
            a.set_gains(live)
            b.set_gains(live)
        args = (k * DT, [0.01 * k * DT, 0.0], [0.1, -0.1], [0.0, 0.0], [0.0, 0.0])
        ta = a.update_list(*args)
        a.advance()
        assert isinstance(ta, list) and ta == b.update(*args).tolist()


def test_gain_change_moves_torque_only_as_implied():
    # Raising K1 changes tau by Mbar * dK1 * s at that tick, nothing else.
    a, b = build("cfontsm", torque_limit=1e3), build("cfontsm", torque_limit=1e3)
    feed(a, 300)
    feed(b, 300)
    k1 = a.gains["k1"]
    b.set_gains({"k1": k1 + 5.0})
    args = (300 * DT, [0.003, 0.0], [0.1, -0.1], [0.0, 0.0], [0.0, 0.0])
    ta, tb = a.update(*args), b.update(*args)
    np.testing.assert_allclose(tb - ta, a.gains["mbar"] * 5.0 * a.signals["s"], rtol=1e-9)


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("field", ["t", "q", "q_d", "dq_d", "ddq_d", "dq", "tau_applied"])
@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_input_raises_and_leaves_state(kind, field, bad):
    a, b = build(kind), build(kind)
    feed(a, 50)
    feed(b, 50)
    args = dict(t=50 * DT, q=[0.0, 0.0], q_d=[0.1, -0.1], dq_d=[0.0, 0.0], ddq_d=[0.0, 0.0])
    poisoned = dict(args)
    poisoned[field] = bad if field == "t" else [0.0, bad]
    with pytest.raises(NonFiniteInputError, match=field):
        a.update(**poisoned)
    np.testing.assert_array_equal(a.update(**args), b.update(**args))


@pytest.mark.parametrize("kind", KINDS)
def test_wrong_length_input_rejected(kind):
    with pytest.raises(ValueError, match="shape"):
        build(kind).update(0.0, [0.0], [0.1, 0.1], [0, 0], [0, 0])


finite_or_not = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0.0, 1e-300, 1e300, -1e300, 1e154, np.nan, np.inf]),
)


@settings(max_examples=60, deadline=None)
@given(kind=st.sampled_from(KINDS),
       samples=st.lists(st.tuples(finite_or_not, finite_or_not, finite_or_not), min_size=1, max_size=12))
def test_never_returns_non_finite_or_unclamped_torque(kind, samples):
    ctrl = build(kind)
    limit = ctrl.gains["torque_limit"]
    for k, (q, qd, ddqd) in enumerate(samples):
        try:
            tau = ctrl.update(k * DT, [q, 0.0], [qd, 0.0], [0.0, 0.0], [ddqd, 0.0])
        except ControlError:
            ctrl.reset()
            continue
        assert np.all(np.isfinite(tau)) and np.all(np.abs(tau) <= limit)


@pytest.mark.parametrize("kind", ["cfontsm", "fontsm_integral", "fontsm_derivative"])
def test_reaching_phase_within_lemma2_bound(kind):
    """Double integrator, Mbar = M (TDE near exact): |s| reaches the band within Lemma 2."""
    m, k1, k2, gamma = 0.05, 20.0, 10.0, 0.5
    manifold = {"cfontsm": dict(a1=1.0, lambda1=0.3, b1=0.8, a2=2.0, lambda2=0.7, b2=0.8)}.get(
        kind, {"a": 2.0, "lambda": 0.5, "b": 0.8})
    gains = dict(manifold, mbar=m, k1=k1, k2=k2, gamma=gamma, tde_cutoff_hz=0.0, torque_limit=1e6)
    ctrl = make_controller(kind, gains, 1, DT)
    q, dq = 0.0, 2.0  # reference at rest at 0: s0 = -2 rad/s
    band = 10 * discrete_band(k2, gamma, DT)
    s_log = []
    for k in range(600):
        tau = ctrl.update(k * DT, [q], [0.0], [0.0], [0.0], dq=[dq])[0]
        s_log.append(ctrl.signals["s"][0])
        q, dq = q + dq * DT + 0.5 * tau / m * DT**2, dq + tau / m * DT
    s_log = np.abs(np.array(s_log))
    bound = settling_time_bound(s_log[0], k1, k2, gamma)
    reached = np.argmax(s_log <= band) * DT
    allowance = 5 * DT  # the law is applied once per period
    assert s_log[0] > 1.5 and 0 < reached <= bound + allowance, (reached, bound)
    assert np.all(s_log[int(reached / DT):] <= band)
