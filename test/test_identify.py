"""Identification: the regressor against the plant's dynamics, the excitation's design, and the
fit recovering a perturbed arm it was not told about, from an offline experiment."""

from dataclasses import replace

import numpy as np
import pytest
import yaml

from cfontsm_ros.offline.arm_model import ArmModel
from cfontsm_ros.offline.excitation import Bounds, design, scenario
from cfontsm_ros.offline.identify import LUMPED, RIGID, Record, identify, regressor
from cfontsm_ros.offline.scenario import Scenario
from cfontsm_ros.offline.sim import simulate
from cfontsm_ros.plant import CableParameters, TwoLinkArm

BOUNDS = Bounds(lower=(-2.4, -1.2), upper=(-0.7, 1.2), velocity=(2.5, 3.0), acceleration=(15.0, 20.0))
SOFT_TDC = {"mbar": [0.015, 0.004], "kp": [400.0, 400.0], "kd": [40.0, 40.0], "tde_cutoff_hz": [20.0, 20.0]}
# (config/identification.yaml's)
RES = np.deg2rad(0.009)


def perturbed() -> ArmModel:
    """Our arm with masses, inertias and friction changed by up to 30 % and the cables half as stiff."""
    arm = TwoLinkArm(m1=1.3, m2=0.42, I1=1.3 * 0.0075, I2=0.7 * 0.003125)
    cable = replace(CableParameters(), J=(0.024, 0.012), Dm=(0.24, 0.12), Ks=(400.0, 250.0), Fc=(0.39, 0.14),
                    Fv=(0.07, 0.104))
    return ArmModel(arm.base_arm(), cable)


def test_regressor_is_the_plants_dynamics():
    """Y(q, dq, ddq) theta = M(q) ddq + C(q, dq) dq + G(q) + Fc tanh(dq / v_eps) + Fv dq, and with
    the motors' inertia lumped, + J ddq."""
    m = perturbed()
    rng = np.random.default_rng(1)
    q, dq, ddq = rng.uniform(-3, 3, (20, 2)), rng.uniform(-2, 2, (20, 2)), rng.uniform(-20, 20, (20, 2))
    c = m.cable
    expected = np.array([m.arm.mass_matrix(a) @ b + m.arm.coriolis(a, v) @ v + m.arm.gravity(a)
                         + np.multiply(c.Fc, np.tanh(v / c.v_eps)) + np.multiply(c.Fv, v)
                         for a, v, b in zip(q, dq, ddq)])
    theta = [*m.arm.base(), *c.Fc, *c.Fv]
    np.testing.assert_allclose((regressor(q, dq, ddq) @ theta).reshape(2, -1).T, expected, rtol=1e-12, atol=1e-12)
    lumped = [theta[0] + c.J[0], *theta[1:3], c.J[1], *theta[3:7], c.Fv[0], c.Fv[1]]
    np.testing.assert_allclose((regressor(q, dq, ddq, lumped=True) @ lumped).reshape(2, -1).T,
                               expected + ddq * c.J, rtol=1e-12, atol=1e-12)


def test_excitation_stays_in_its_bounds_and_repeats():
    exc = design(BOUNDS, period=10.0, harmonics=8, candidates=20, seed=3)
    t = np.arange(0.0, 20.0, 1e-3)
    q, dq, ddq = exc.trajectory().sample(t)
    for j in range(2):
        assert BOUNDS.lower[j] < q[:, j].min() and q[:, j].max() < BOUNDS.upper[j]
        assert np.abs(dq[:, j]).max() <= 0.8 * BOUNDS.velocity[j] + 1e-9
        assert np.abs(ddq[:, j]).max() <= 0.8 * BOUNDS.acceleration[j] + 1e-9
    np.testing.assert_allclose(q[:10000], q[10000:], atol=1e-9)  # periodic: whole periods repeat
    assert exc.condition < 30
    again = design(BOUNDS, period=10.0, harmonics=8, candidates=20, seed=3)
    assert again.components == exc.components
    assert exc.condition <= design(BOUNDS, period=10.0, harmonics=8, candidates=1, seed=3).condition


def _experiment(tmp_path, truth: ArmModel, duration=20.0, period=5.0):
    """The experiment, offline: the excitation followed by the soft TDC on ``truth``, encoders of
    0.009 degrees on the links and the motors, the torque applied one period late."""
    exc = design(BOUNDS, period=period, harmonics=8, candidates=30)
    sc = scenario(exc, duration)
    sc["plant"]["model"] = truth.to_mapping(12)
    path = tmp_path / "experiment.yaml"
    path.write_text(yaml.safe_dump(sc))
    sc = Scenario.load(path)
    run = simulate(sc.controller("tdc_pd", gains=SOFT_TDC), sc.make_plant(), sc.make_reference(), sc.duration, sc.dt,
                   encoder=sc.make_encoder(), actuator=sc.make_actuator(), log_motor=True)
    assert not run.diverged
    return run


@pytest.fixture(scope="module")
def offline_run(tmp_path_factory):
    """The perturbed arm's experiment, offline (a few seconds to simulate: shared)."""
    return _experiment(tmp_path_factory.mktemp("experiment"), perturbed())


def _errors(found: dict, true: dict, keys) -> dict:
    return {k: np.abs(np.subtract(found[k], true[k]) / np.asarray(true[k])).max() for k in keys}


@pytest.mark.slow
def test_identification_recovers_a_perturbed_arm(offline_run):
    """With motor angles: base parameters within 10 %, friction within 20 % (the issue's bounds);
    the drive and cable within 10 %, Ks halved included. Link angles only: the lumped
    combinations within the same bounds."""
    truth, run = perturbed(), offline_run
    q, th = np.round(run.q / RES) * RES, np.round(run.th / RES) * RES
    r = identify(Record(run.t, q, run.tau_m, th))
    assert r.link.names == RIGID and r.assumed == {}
    found, true = r.model.to_mapping(), truth.to_mapping()
    assert max(_errors(found, true, ("p1", "p2", "p3", "p4", "p5")).values()) < 0.10
    assert max(_errors(found, true, ("Fc", "Fv")).values()) < 0.20
    assert max(_errors(found, true, ("J", "Dm", "Ks")).values()) < 0.10
    assert max(r.validation_share) < 0.05
    assert np.all(r.link.errors > 0)

    lumped = identify(Record(run.t, q, run.tau_m))  # no motor angles: J1, Dm, Ks, Ds are assumed
    assert lumped.link.names == LUMPED and set(lumped.assumed) == {"J1", "Dm", "Ks", "Ds"}
    c = truth.cable
    expected = dict(zip(LUMPED, [true["p1"] + c.J[0], true["p2"], true["p3"], c.J[1], true["p4"], true["p5"],
                                 *c.Fc, c.Fv[0] + c.Dm[0], c.Fv[1] + c.Dm[1]]))
    for name, value in expected.items():
        assert lumped.link[name] == pytest.approx(value, rel=0.2 if name.startswith("F") else 0.1), name
    assert lumped.model.cable.Ks == ArmModel.reference().cable.Ks  # assumed, as reported


@pytest.mark.slow
def test_a_recording_with_gaps_leaves_them_out(offline_run):
    """Samples dropped in bursts (a recorder that fell behind): the fit leaves the gaps out,
    says so, and recovers the arm within 2 % (fitted across the gaps, the interpolated
    stretches put Fv 5 % off)."""
    run, truth = offline_run, perturbed().to_mapping()
    keep = np.ones(len(run.t), bool)
    for start in np.arange(2000, len(run.t) - 1000, 4000):  # 0.1 s lost every 4 s
        keep[start:start + 100] = False
    q, th = np.round(run.q / RES) * RES, np.round(run.th / RES) * RES
    r = identify(Record(run.t[keep], q[keep], run.tau_m[keep], th[keep]))
    assert r.gaps == 5 and 2.5 < r.left_out < 5.0, (r.gaps, r.left_out)
    assert max(_errors(r.model.to_mapping(), truth, ("p1", "p2", "p3", "p4", "p5", "Fc", "Fv")).values()) < 0.02


def test_identification_refuses_a_run_without_motion():
    t = np.arange(0.0, 12.0, 1e-3)
    still = np.tile([-1.5, 0.0], (len(t), 1))
    with pytest.raises(ValueError, match="rank|not physical"):
        identify(Record(t, still, np.tile([0.2, 0.0], (len(t), 1))))
    with pytest.raises(ValueError, match="too short"):
        identify(Record(t[:3000], still[:3000], still[:3000]))


@pytest.mark.ros
@pytest.mark.process
@pytest.mark.slow
def test_the_experiment_on_sim_plant_identifies_the_arm_it_runs(tmp_path):
    """cfontsm identify --excite sim on sim_plant running a perturbed arm (plant_file), then
    cfontsm identify BAG: the scenario it writes has that arm's base parameters within 10 %,
    friction within 20 %, and Ks (halved) within 10 %; the bag holds the excitation it ran, and
    the controller and the plant ran at the rate given (--rate: the suite's stack rate)."""
    from nodehelp import stack_rate

    from cfontsm_ros.tools.cli import main
    from cfontsm_ros.tools.observer import PLANT_STATUS

    truth = perturbed()
    truth_file = tmp_path / "truth.yaml"
    truth_file.write_text(yaml.safe_dump({"name": "truth", "plant": {"model": truth.to_mapping(12)}}))
    bag, out = tmp_path / "run", tmp_path / "my_arm.yaml"
    assert main(["identify", "--excite", "sim", "--record", str(bag), "--duration", "20", "--period", "5",
                 "--harmonics", "8", "--state-timeout", "0.5", "--rate", str(stack_rate()),
                 "--plant-param", f"plant_file:={truth_file}"]) == 0
    assert (bag / "metadata.yaml").is_file() and Scenario.load(bag / "excitation.yaml").reference["type"] == "sinusoids"
    assert _target_rates(bag) == {"controller: loop": stack_rate(), PLANT_STATUS["sim"]: stack_rate()}
    assert main(["identify", str(bag), "--out", str(out)]) == 0
    assert out.with_name("my_arm_torques.png").is_file()
    found, true = Scenario.load(out).plant["model"], truth.to_mapping()
    assert max(_errors(found, true, ("p1", "p2", "p3", "p4", "p5")).values()) < 0.10, found
    assert max(_errors(found, true, ("Fc", "Fv")).values()) < 0.20, found
    assert _errors(found, true, ("Ks",))["Ks"] < 0.10, found


def _target_rates(bag) -> dict:
    """``{status name: target_rate_hz}`` of the diagnostics recorded in ``bag`` that give one."""
    from rosbags.rosbag2 import Reader

    from cfontsm_ros.records.bag_writer import TYPESTORE
    rates = {}
    with Reader(bag) as reader:
        conns = [c for c in reader.connections if c.topic == "/diagnostics"]
        for conn, _, raw in reader.messages(connections=conns):
            for status in TYPESTORE.deserialize_cdr(raw, conn.msgtype).status:
                for kv in status.values:
                    if kv.key == "target_rate_hz":
                        rates[status.name] = float(kv.value)
    return rates


def _bag_of(run, path, motor_feedback: bool):
    """An experiment's bag from an offline run, as the recorder writes one: joint_states (link
    angles and the torque applied; with ``motor_feedback`` the motor angles, as a bridge's
    estimate would be), motor_states, controller/reference and a bridge's diagnostics; at 250 Hz,
    every 4th step (a recorder that keeps up with a 1 kHz stack records more; the reading and
    the fit do not depend on the rate)."""
    from cfontsm_ros.records.bag_writer import TYPESTORE, BagWriter
    T = TYPESTORE.types
    js, arr = "sensor_msgs/msg/JointState", "diagnostic_msgs/msg/DiagnosticArray"
    bag = BagWriter(path, {"/joint_states": js, "/motor_states": js, "/controller/reference": js, "/diagnostics": arr})

    def state(t, pos, eff):
        sec = int(t)
        header = T["std_msgs/msg/Header"](stamp=T["builtin_interfaces/msg/Time"](sec=sec, nanosec=int((t - sec) * 1e9)),
                                         frame_id="")
        m = T[js](header=header, name=["joint1", "joint2"], position=np.asarray(pos, float), velocity=np.zeros(2),
                  effort=np.asarray(eff, float))
        return TYPESTORE.serialize_cdr(m, js)

    t0 = 1_800_000_000.0
    q, th = np.round(run.q / RES) * RES, np.round(run.th / RES) * RES
    for k in range(0, len(run.t), 4):
        t, ns = t0 + run.t[k], int((t0 + run.t[k]) * 1e9)
        bag.write("/joint_states", ns, state(t, th[k] if motor_feedback else q[k], run.tau_m[k]))
        bag.write("/motor_states", ns, state(t, th[k], run.tau_m[k]))
        bag.write("/controller/reference", ns, state(t, run.q_d[k], [0.0, 0.0]))
        if k % 1000 == 0:
            kv = T["diagnostic_msgs/msg/KeyValue"](key="feedback", value="motor" if motor_feedback else "link")
            st = T["diagnostic_msgs/msg/DiagnosticStatus"](level=0, name="bridge: bus", message="", hardware_id="",
                                                          values=[kv])
            header = T["std_msgs/msg/Header"](stamp=T["builtin_interfaces/msg/Time"](sec=int(t), nanosec=0), frame_id="")
            bag.write("/diagnostics", ns, TYPESTORE.serialize_cdr(T[arr](header=header, status=[st]), arr))
    bag.close()
    return path


@pytest.mark.slow
def test_an_experiments_bag_is_read_as_what_was_measured(tmp_path, offline_run):
    """From the bag: link and motor angles where both were measured (every parameter fitted);
    where a bridge's diagnostics say the joint states were estimated from motor angles, the
    motor angles alone, fitted as a rigid arm with the cable assumed."""
    from cfontsm_ros.records.experiment import read_experiment

    truth, run = perturbed(), offline_run
    record, feedback = read_experiment(_bag_of(run, tmp_path / "both", False))
    assert feedback == "measured" and record.th is not None
    r = identify(record)
    assert r.assumed == {} and r.model.cable.Ks == pytest.approx(truth.cable.Ks, rel=0.1)
    record, feedback = read_experiment(_bag_of(run, tmp_path / "motor", True))
    assert feedback == "estimated" and record.th is None
    np.testing.assert_allclose(record.q[-1], np.round(run.th[(len(run.t) - 1) // 4 * 4] / RES) * RES)
    lumped = identify(record)
    assert lumped.link.names == LUMPED and lumped.link["p4"] == pytest.approx(truth.arm.p4, rel=0.1)
