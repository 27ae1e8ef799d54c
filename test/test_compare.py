"""Scenarios, trajectories, metrics, the comparison and the tuner, run as users would."""

import json
import re
import subprocess
import sys

import numpy as np
import pytest
import yaml

from cfontsm_ros.config import config_dir
from cfontsm_ros.control.trajectory import CsvTrajectory, MinimumJerk, Sinusoids
from cfontsm_ros.offline.compare import run_one
from cfontsm_ros.offline.scenario import Scenario

SHIPPED = sorted(p.stem for p in (config_dir() / "scenarios").glob("*.yaml"))


def test_required_scenarios_are_shipped():
    assert {"nominal", "payload", "soft_cable", "disturbance_steps", "noisy_encoders",
            "fast_trajectory"} <= set(SHIPPED)


@pytest.mark.parametrize("name", SHIPPED)
def test_shipped_scenarios_load(name):
    sc = Scenario.load(name)
    assert sc.duration > 0 and sc.metrics_window[1] <= sc.duration


@pytest.mark.parametrize("body,key", [
    ("plant: {stiffnes_scale: 0.5}", "unknown plant keys ['stiffnes_scale']"),
    ("plant: {actuator: {mode: delay, delay: 3}}", "unknown plant.actuator keys ['delay']"),
    ("sensors: {noise_std: 0.02}", "unknown sensors keys ['noise_std']"),
    ("disturbance: {step: []}", "unknown disturbance keys ['step']"),
    ("initial: {q0: [0.0, 0.0]}", "unknown initial keys ['q0']"),
    ("reference: {type: min_jerk, waypoints: [[0, 0], [0.1, 0]], move: 1.0}", "unknown reference keys ['move']"),
    ("duraton: 2.0", "unknown keys ['duraton']"),
    ("plant: 5", "'plant' must be a mapping of keys, got 5"),
    ("sensors: noisy", "'sensors' must be a mapping of keys, got 'noisy'"),
])
def test_unknown_scenario_key_is_an_error(tmp_path, body, key):
    f = tmp_path / "bad.yaml"
    f.write_text(f"name: bad\nduration: 1.0\n{body}\n")
    with pytest.raises(ValueError, match=re.escape(key)):
        Scenario.load(f)


@pytest.mark.parametrize("traj", [
    Sinusoids([{"amplitude": [0.5, 0.3], "frequency_hz": [0.5, 1.0]}], offset=[0.1, 0.0]),
    MinimumJerk([[0, 0], [0.5, -0.3], [0.2, 0.2]], move_s=0.7, dwell_s=0.2),
])
def test_trajectory_derivatives_consistent(traj):
    t = np.arange(0, 2.0, 1e-4)
    q, dq, ddq = traj.sample(t)
    np.testing.assert_allclose(np.gradient(q, t, axis=0)[5:-5], dq[5:-5], atol=2e-3)
    np.testing.assert_allclose(np.gradient(dq, t, axis=0)[5:-5], ddq[5:-5], atol=0.1)
    q1, dq1, ddq1 = traj.sample(0.3)
    assert q1.shape == (2,)


def test_csv_reference(tmp_path):
    f = tmp_path / "ref.csv"
    f.write_text("t,q1,q2\n0,0,0\n1,0.4,-0.2\n2,0.0,0.1\n")
    traj = CsvTrajectory(f)
    q, dq, ddq = traj.sample(np.array([0.0, 1.0, 3.0]))
    np.testing.assert_allclose(q, [[0, 0], [0.4, -0.2], [0.0, 0.1]], atol=1e-12)
    np.testing.assert_allclose(dq[[0, 2]], 0.0, atol=1e-12)
    sc_file = tmp_path / "sc.yaml"
    sc_file.write_text("name: csv\nduration: 2.0\nmetrics_window: [0.0, 2.0]\n"
                       "reference: {type: csv, file: ref.csv}\n")
    run, m = run_one(Scenario.load(sc_file), "tdc_pd")
    assert not m["diverged"] and max(m["rmse"]) < 0.05


def test_diverging_run_is_reported_not_raised(tmp_path):
    sc = Scenario.load("nominal")
    sc.duration, sc.metrics_window = 3.0, (1.0, 3.0)
    sc.plant["torque_limit"] = [1e6, 1e6]  # nothing to stop it
    run, m = run_one(sc, "tdc_pd", gains={"mbar": [3.0, 3.0]})  # Mbar far over 2 M: unstable
    assert m["diverged"] is True and run.reason
    assert len(run.t) < 3000 and all(np.isfinite(m["rmse"]))


@pytest.mark.process
def test_compare_command_json_csv_plots(tmp_path):
    sc = tmp_path / "short.yaml"
    doc = yaml.safe_load((config_dir() / "scenarios" / "nominal.yaml").read_text())
    doc.update(name="short", duration=2.0, metrics_window=[1.0, 2.0])
    sc.write_text(yaml.safe_dump(doc))
    out = tmp_path / "out"
    js = out / "r.json"  # in --out, which does not exist yet (the README's command)
    p = subprocess.run([sys.executable, "-m", "cfontsm_ros.tools.cli", "compare", "--scenario", str(sc),
                        "--controllers", "cfontsm,pid", "--out", str(out), "--json", str(js)],
                       capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    assert "RMSE q1" in p.stdout and "[2/2]" in p.stderr
    doc = json.loads(js.read_text())
    for kind in ("cfontsm", "pid"):
        c = doc["scenarios"]["short"]["controllers"][kind]
        assert len(c["rmse"]) == 2 and len(c["max_abs_error"]) == 2 and c["diverged"] is False
        assert (out / "short" / f"{kind}.csv").stat().st_size > 1000
    for png in ("tracking", "errors", "torques"):
        assert (out / "short" / f"{png}.png").read_bytes()[:4] == b"\x89PNG"
    assert (out / "rmse.png").exists()


@pytest.mark.process
def test_unknown_controller_is_an_error():
    p = subprocess.run([sys.executable, "-m", "cfontsm_ros.tools.cli", "compare", "--scenario", "nominal",
                        "--controllers", "lqr"], capture_output=True, text=True, timeout=120)
    assert p.returncode == 2 and "unknown controller 'lqr'" in p.stderr


@pytest.mark.process
def test_tune_writes_gains_usable_by_compare(tmp_path):
    sc = tmp_path / "short.yaml"
    doc = yaml.safe_load((config_dir() / "scenarios" / "nominal.yaml").read_text())
    doc.update(name="short", duration=1.0, metrics_window=[0.5, 1.0])
    sc.write_text(yaml.safe_dump(doc))
    out = tmp_path / "g.yaml"
    p = subprocess.run([sys.executable, "-m", "cfontsm_ros.tools.cli", "tune", "--controller", "tdc_pd",
                        "--scenario", str(sc), "--budget", "6", "--seed", "3", "--out", str(out)],
                       capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    text = out.read_text()
    assert "# Made by: cfontsm tune --controller tdc_pd" in text and "--seed 3" in text
    gains = yaml.safe_load(text)["controller"]["ros__parameters"]["tdc_pd"]
    run, m = run_one(Scenario.load(sc), "tdc_pd", gain_files=[out])
    assert not m["diverged"] and set(gains) >= {"mbar", "kp", "kd"}
    assert p.stderr.count("tdc_pd run ") == 6  # the budget is the number of runs


def short_scenario(path, **doc):
    """The nominal scenario cut to 1 s (metrics over the last 0.5 s), with ``doc`` on top."""
    base = yaml.safe_load((config_dir() / "scenarios" / "nominal.yaml").read_text())
    base.update(name="short", duration=1.0, metrics_window=[0.5, 1.0], **doc)
    path.write_text(yaml.safe_dump(base))
    return path


def test_tune_writes_the_tde_torque_its_scenarios_had_and_refuses_a_mix(tmp_path, capsys):
    """The gains hold with the TDE torque they were tuned with: the file sets the node's
    ``tde_torque`` to it, and scenarios that differ in it are one error before any run."""
    from cfontsm_ros.tools.cli import main
    nominal = yaml.safe_load((config_dir() / "scenarios" / "nominal.yaml").read_text())["sensors"]
    command, effort = short_scenario(tmp_path / "c.yaml"), short_scenario(
        tmp_path / "e.yaml", sensors={**nominal, "tde_torque": "effort"})
    for sc, tde in ((command, "command"), (effort, "effort")):
        out = tmp_path / f"{tde}.yaml"
        assert main(["tune", "--controller", "tdc_pd", "--scenario", str(sc), "--budget", "4", "--out", str(out)]) == 0
        assert yaml.safe_load(out.read_text())["controller"]["ros__parameters"]["tde_torque"] == tde
    capsys.readouterr()
    assert main(["tune", "--controller", "tdc_pd", "--scenario", str(command), "--scenario", str(effort),
                 "--budget", "4", "--out", str(tmp_path / "mix.yaml")]) == 2
    assert "differ in sensors.tde_torque" in capsys.readouterr().err and not (tmp_path / "mix.yaml").exists()


def test_compare_gains_file_wins_over_the_scenario_overrides(tmp_path):
    """As in tune, whose gains replace a scenario's: ``compare --gains tuned.yaml`` reproduces it."""
    from cfontsm_ros.tools.cli import main
    sc = short_scenario(tmp_path / "short.yaml", controllers={"pid": {"kp": [100.0, 100.0]}})
    gains = tmp_path / "g.yaml"
    gains.write_text(yaml.safe_dump({"controller": {"ros__parameters": {"pid": {"kp": [300.0, 300.0]}}}}))
    js = tmp_path / "r.json"
    assert main(["compare", "--scenario", str(sc), "--gains", str(gains), "--json", str(js)]) == 0
    rmse = json.loads(js.read_text())["scenarios"]["short"]["controllers"]["pid"]["rmse"]
    assert rmse == pytest.approx(run_one(Scenario.load(sc), "pid", gains={"kp": [300.0, 300.0]})[1]["rmse"])
    assert rmse != pytest.approx(run_one(Scenario.load(sc), "pid")[1]["rmse"])  # the override's kp: another run


def test_tune_keeps_a_scenario_override_of_a_gain_it_does_not_search(tmp_path):
    """tdc_pd's ``tde_cutoff_hz`` is not searched: the tune's runs take the scenario's, unless a
    ``--gains`` file sets it (the order of compare); the searched gains are the tune's."""
    from cfontsm_ros.offline.tune import SEARCH, objective, tune
    sc = Scenario.load(short_scenario(tmp_path / "short.yaml", controllers={"tdc_pd": {"tde_cutoff_hz": [5.0, 5.0]}}))
    cutoff = tmp_path / "cutoff.yaml"
    cutoff.write_text(yaml.safe_dump({"controller": {"ros__parameters": {"tdc_pd": {"tde_cutoff_hz": [20.0, 20.0]}}}}))
    for files in ([], [cutoff]):
        r = tune("tdc_pd", [sc], budget=4, seed=3, gain_files=files)
        searched = {k: r["gains"][k] for k in SEARCH["tdc_pd"]}
        # tune runs the lockstep form, equal to the scalar runs to rounding (test_lockstep.py)
        assert r["score"] == pytest.approx(objective(run_one(sc, "tdc_pd", files, searched)[1], 0.5), rel=1e-9)
    assert r["gains"]["tde_cutoff_hz"] == [20.0, 20.0]  # the file's, in the gains written
    assert objective(run_one(sc, "tdc_pd", gains={**searched, "tde_cutoff_hz": [5.0, 5.0]})[1], 0.5) != r["score"]


def test_compare_rejects_two_scenarios_of_one_name(tmp_path, capsys):
    from cfontsm_ros.tools.cli import main
    a, b = short_scenario(tmp_path / "a.yaml"), short_scenario(tmp_path / "b.yaml", description="B")
    assert main(["compare", "--scenario", str(a), "--scenario", str(b), "--controllers", "pid"]) == 2
    assert capsys.readouterr().err == f"cfontsm compare: error: two scenarios named 'short': {a} and {b}\n"


@pytest.mark.parametrize("body,error", [
    ("plant: {payload: abc}", "plant.payload must be a number, got 'abc'"),
    ("duration: abc", "duration must be a number, got 'abc'"),
    ("metrics_window: 5", "metrics_window must be [start, end] (s), got 5"),
    ("reference: {type: sinusoids}", "missing key 'components'"),
    ("sensors: {seed: abc}", "sensors.seed must be a whole number, got 'abc'"),
    ("plant: {actuator: {mode: delay, delay_steps: 1.5}}", "plant.actuator.delay_steps must be a whole number, got 1.5"),
    ("controllers: 5", "'controllers' must be a mapping of keys, got 5"),
    ("controllers: {pid: {kp: abc}}", "controllers.pid: parameter 'kp' = 'abc': not a number"),
    ("plant: {stiffnes_scale: 0.5}", "unknown plant keys ['stiffnes_scale']"),
])
def test_a_bad_scenario_value_is_one_error_line_naming_the_file_and_scenario(tmp_path, capsys, body, error):
    from cfontsm_ros.tools.cli import main
    f = tmp_path / "bad.yaml"
    f.write_text(f"name: wrong\nduration: 1.0\nmetrics_window: [0.5, 1.0]\n{body}\n")
    assert main(["compare", "--scenario", str(f), "--controllers", "pid"]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"cfontsm compare: error: {f}: scenario wrong: {error}") and err.count("\n") == 1, err


YAML_ERROR = "expected the node content, but found '<stream end>' (while parsing a flow node)"


@pytest.mark.parametrize("args,error", [
    (["compare", "--scenario", "{bad}"], "{bad}: line 3, column 1: " + YAML_ERROR),
    (["compare", "--scenario", "{sc}", "--gains", "{bad}"], "{bad}: line 3, column 1: " + YAML_ERROR),
    (["compare", "--scenario", "{sc}", "--json", "{tmp}/no/r.json"], "--json {tmp}/no/r.json: no directory {tmp}/no"),
    (["compare", "--scenario", "{sc}", "--out", "{tmp}/o", "--json", "{tmp}/o/no/r.json"],
     "--json {tmp}/o/no/r.json: no directory {tmp}/o/no"),
    (["compare", "--scenario", "{sc}", "--out", "{sc}/plots"], "--out {sc}/plots: {sc} is not a directory"),
    (["tune", "--controller", "pid", "--scenario", "{sc}", "--budget", "4", "--out", "{tmp}/no/g.yaml"],
     "--out {tmp}/no/g.yaml: no directory {tmp}/no"),
])
def test_bad_yaml_or_output_path_is_one_error_line_before_any_run(tmp_path, capsys, args, error):
    from cfontsm_ros.tools.cli import main
    names = {"sc": short_scenario(tmp_path / "short.yaml"), "bad": tmp_path / "bad.yaml", "tmp": tmp_path}
    names["bad"].write_text("name: x\nduration: [\n")
    command = [a.format(**names) for a in args]
    assert main(command) == 2
    assert capsys.readouterr().err == f"cfontsm {command[0]}: error: {error.format(**names)}\n"  # and no run


def test_an_unknown_scenario_name_lists_the_shipped_ones(capsys):
    from cfontsm_ros.tools.cli import main
    assert main(["compare", "--scenario", "nominl", "--controllers", "pid"]) == 2
    err = capsys.readouterr().err
    assert "nominl: no such scenario file" in err and "nominal, " in err and "payload" in err, err


def test_a_bad_number_in_a_reference_or_disturbance_names_its_key(tmp_path, capsys):
    from cfontsm_ros.tools.cli import main
    for body, key in (("reference: {components: [{amplitude: [0.4q, 0.3], frequency_hz: 0.2}]}",
                       "reference.components[0].amplitude must be a number or a list of numbers, got ['0.4q', 0.3]"),
                      ("disturbance: {steps: [{time: soon, value: 1.0}]}",
                       "disturbance.steps[0].time must be a number or a list of numbers, got 'soon'")):
        f = tmp_path / "bad.yaml"
        f.write_text(f"name: wrong\nduration: 1.0\nmetrics_window: [0.5, 1.0]\n{body}\n")
        assert main(["compare", "--scenario", str(f), "--controllers", "pid"]) == 2
        err = capsys.readouterr().err
        assert err == f"cfontsm compare: error: {f}: scenario wrong: {key}\n", err


def test_tune_starts_from_the_shipped_gains_and_says_when_nothing_was_better(tmp_path, monkeypatch, capsys):
    import cfontsm_ros.offline.tune as tune
    from cfontsm_ros.config import controller_gains
    from cfontsm_ros.tools.cli import main
    seen = []
    real = tune.evaluate

    def spy(kind, gain_sets, scenarios, gain_files=(), workers=None):
        seen.extend(gain_sets)
        return real(kind, gain_sets, scenarios, gain_files, workers)
    scores = iter([0.5] + [1.0] * 10)  # the start scores best
    monkeypatch.setattr(tune, "evaluate", spy)
    monkeypatch.setattr(tune, "objective", lambda m, window: next(scores))
    out = tmp_path / "g.yaml"
    sc = short_scenario(tmp_path / "short.yaml")
    assert main(["tune", "--controller", "tdc_pd", "--scenario", str(sc), "--budget", "4", "--out", str(out)]) == 0
    shipped = controller_gains("tdc_pd")
    assert all(np.allclose(seen[0][k], shipped[k]) for k in tune.SEARCH["tdc_pd"]), seen[0]
    assert "found nothing better than the starting gains (objective 0.5) in 4 evaluations" in capsys.readouterr().out
    written = yaml.safe_load(out.read_text())["controller"]["ros__parameters"]["tdc_pd"]
    assert all(np.allclose(written[k], shipped[k], rtol=1e-5) for k in shipped if k != "torque_limit")
