"""Plant families (files, draws, composition with the base scenario), the family objective,
the paired statistics, and ``cfontsm compare/tune --family`` as users run them."""

import json
import re
import zlib

import numpy as np
import pytest
import yaml

from cfontsm_ros.config import config_dir
from cfontsm_ros.offline import paired
from cfontsm_ros.offline.family import RANGES, Family
from cfontsm_ros.offline.tune import family_objective


def _family(tmp_path, name="small", base="nominal", **doc):
    body = {"name": name, "base": base, "plants": 3, "seed": 50, "duration": 1.0, "metrics_window": [0.5, 1.0],
            "ranges": {"payload": [0.1, 0.3], "stiffness_scale": [0.5, 1.0], "delay_steps": [1, 3]}}
    body.update(doc)
    f = tmp_path / f"{name}.yaml"
    f.write_text(yaml.safe_dump(body))
    return f


def test_shipped_train_and_test_families_are_large_and_disjoint_by_seed():
    assert {"train", "test"} <= {f.stem for f in (config_dir() / "families").glob("*.yaml")}
    train, test = Family.load("train"), Family.load("test")
    assert train.plants >= 16 and test.plants >= 16
    assert not set(train.seeds()) & set(test.seeds())
    assert set(train.ranges) == set(test.ranges) == set(RANGES)  # every kind of variation, in both
    for key, (lo, hi) in test.ranges.items():  # the test family reaches further, never less far
        assert lo <= train.ranges[key][0] and hi >= train.ranges[key][1], key


def test_plants_are_reproducible_and_each_depends_only_on_its_seed(tmp_path):
    a = Family.load(_family(tmp_path, plants=5))
    b = Family.load(_family(tmp_path, name="other", plants=2))
    assert [a.draws(i) for i in range(2)] == [b.draws(i) for i in range(2)]
    assert a.draws(0) != a.draws(1)
    # a key's draws come from its own stream: another range added leaves them as they were
    c = Family.load(_family(tmp_path, name="more", ranges={"payload": [0.1, 0.3], "lag_s": [0.0, 0.002]}))
    assert c.draws(0)["payload"] == a.draws(0)["payload"]
    rng = np.random.default_rng([50, zlib.crc32(b"payload")])
    assert a.draws(0)["payload"] == rng.uniform(0.1, 0.3)


def test_draws_stay_in_their_ranges_and_scales_are_log_uniform():
    fam = Family.load("test")
    for i in range(fam.plants):
        for key, v in fam.draws(i).items():
            if key in fam.ranges:
                lo, hi = fam.ranges[key]
                v = [abs(v)] if key == "step_torque" else np.ravel(v)
                assert all(lo <= x <= hi for x in v), (key, v)
    s = np.array([Family.load("test").draws(i)["speed_scale"] for i in range(32)])
    lo, hi = fam.ranges["speed_scale"]
    # log-uniform: about half below the geometric mean of the range (not the arithmetic one)
    assert 8 <= np.sum(s < np.sqrt(lo * hi)) <= 24


def test_a_plant_is_the_base_scenario_with_its_draws_applied(tmp_path):
    base = tmp_path / "base.yaml"
    doc = yaml.safe_load((config_dir() / "scenarios" / "nominal.yaml").read_text())
    doc["plant"].update(payload=0.2, stiffness_scale=0.5)
    doc["reference"]["components"][0]["frequency_hz"] = [0.2, 0.5]
    base.write_text(yaml.safe_dump(doc))
    fam = Family.load(_family(tmp_path, base="base.yaml", ranges={
        "payload": [0.1, 0.3], "stiffness_scale": [0.5, 1.0], "delay_steps": [2, 4], "lag_s": [0.001, 0.002],
        "noise_std_deg": [0.01, 0.02], "disturbance_scale": [2.0, 3.0], "step_torque": [1.0, 2.0],
        "speed_scale": [1.5, 2.0]}))
    for i in range(fam.plants):
        d, sc = fam.draws(i), fam.scenario(i)
        assert sc.plant["payload"] == pytest.approx(0.2 + d["payload"])
        assert sc.plant["stiffness_scale"] == pytest.approx([0.5 * x for x in d["stiffness_scale"]])
        assert sc.plant["actuator"] == {"mode": "delay", "delay_steps": d["delay_steps"], "lag_s": d["lag_s"]}
        assert sc.sensors["seed"] == 50 + i and sc.sensors["noise_std_deg"] == d["noise_std_deg"]
        assert sc.disturbance["sinusoids"][0]["amplitude"] == pytest.approx([0.3 * d["disturbance_scale"],
                                                                             0.1 * d["disturbance_scale"]])
        step = sc.disturbance["steps"][-1]
        assert 0.5 <= step["time"] <= 1.0 and step["value"] == pytest.approx([d["step_torque"], 0.5 * d["step_torque"]])
        assert sc.reference["components"][0]["frequency_hz"] == pytest.approx([0.2 * d["speed_scale"],
                                                                               0.5 * d["speed_scale"]])
        assert (sc.duration, sc.metrics_window) == (1.0, (0.5, 1.0))
        act = sc.make_actuator()
        assert (act.mode, act.delay_steps, act.lag_s) == ("delay", d["delay_steps"], d["lag_s"])
        arm = sc.make_plant()
        assert arm.cable.Ks == pytest.approx([800.0 * 0.5 * d["stiffness_scale"][0], 500.0 * 0.5 * d["stiffness_scale"][1]])


@pytest.mark.parametrize("doc,error", [
    ({"plantz": 3}, "unknown keys ['plantz']"),
    ({"ranges": {"paylod": [0, 1]}}, "unknown ranges ['paylod']"),
    ({"ranges": {"payload": [1.0, 0.5]}}, "ranges.payload must be [low, high] with low <= high"),
    ({"ranges": {"inertia_scale": [0.0, 2.0]}}, "ranges.inertia_scale: a scale must be > 0"),
    ({"plants": 0}, "plants must be a whole number >= 1"),
    ({"base": "no_such_scenario"}, "no such scenario file"),
    ({"metrics_window": [0.5, 3.0]}, "metrics_window must lie in [0, duration]"),
])
def test_a_bad_family_file_is_an_error_naming_it(tmp_path, doc, error):
    f = _family(tmp_path, **doc)
    with pytest.raises(ValueError, match=re.escape(error)) as e:
        Family.load(f)
    assert str(f) in str(e.value)


def test_speed_scale_needs_a_reference_it_can_speed_up(tmp_path):
    (tmp_path / "ref.csv").write_text("t,q1,q2\n0,0,0\n2,0.1,0.1\n")
    base = tmp_path / "base.yaml"
    base.write_text(yaml.safe_dump({"name": "b", "duration": 1.0, "metrics_window": [0.5, 1.0],
                                    "reference": {"type": "csv", "file": "ref.csv"}}))
    with pytest.raises(ValueError, match="speed_scale needs a sinusoids or min_jerk reference"):
        Family.load(_family(tmp_path, base="base.yaml", ranges={"speed_scale": [1.0, 2.0]}))


def test_family_objective_is_the_mean_plus_the_mean_of_the_worst_fifth():
    scores = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0]
    assert family_objective(scores) == pytest.approx(5.5 + 9.5)
    assert family_objective([2.0, 4.0]) == pytest.approx(3.0 + 4.0)  # at least one plant is the worst
    assert family_objective([1.0] * 9 + [20.0]) > family_objective([3.0] * 10)  # one fragile plant costs


def test_paired_statistics():
    rng = np.random.default_rng(3)
    b = rng.uniform(1.0, 2.0, 40)
    a = b - 0.1 - rng.uniform(0.0, 0.02, 40)  # lower on every plant
    d = paired.paired(a, b)
    for name in ("median", "mean", "worst"):
        assert d[name]["difference"] < 0 and d[name]["ci"][1] < 0 and d[name]["excludes_zero"], name
    assert d["mean"]["ci"][0] <= d["mean"]["difference"] <= d["mean"]["ci"][1]
    same = paired.paired(b, b)
    assert same["median"]["difference"] == 0.0 and not same["median"]["excludes_zero"]
    noisy = paired.paired(b + rng.normal(0.0, 0.3, 40), b)  # no real difference: the CI straddles zero
    assert not noisy["mean"]["excludes_zero"]
    assert paired.wins({"x": np.array([1.0, 2.0, 3.0]), "y": np.array([2.0, 2.0, 1.0])}) == {"x": 2, "y": 2}
    r = paired.plant_rmse([{"rmse": [1.0, 3.0], "diverged": False}, {"rmse": [0.1, 0.1], "diverged": True}])
    assert r[0] == 2.0 and np.isinf(r[1])
    s = paired.summary(np.array([1.0, 2.0, 3.0, np.inf]))
    assert s["diverged"] == 1 and np.isinf(s["worst"]) and s["median"] == 2.5


def test_compare_family_command_prints_and_writes_every_plant(tmp_path, capsys):
    from cfontsm_ros.tools.cli import main
    fam = _family(tmp_path, plants=4)
    out, js = tmp_path / "out", tmp_path / "out" / "r.json"
    assert main(["compare", "--family", str(fam), "--controllers", "tdc_pd,pid", "--out", str(out),
                 "--json", str(js), "--workers", "1"]) == 0
    text = capsys.readouterr().out
    assert "family small" in text and "tdc_pd minus each" in text  # without cfontsm, the first is the reference
    doc = json.loads(js.read_text())["families"]["small"]
    assert [p["seed"] for p in doc["plants"]] == [50, 51, 52, 53]
    for kind in ("tdc_pd", "pid"):
        c = doc["controllers"][kind]
        assert len(c["plants"]) == 4 and {"median", "p90", "worst", "diverged"} <= set(c["summary"])
        assert c["summary"]["worst"] == pytest.approx(max(np.mean(m["rmse"]) for m in c["plants"]))
    assert doc["controllers"]["tdc_pd"]["wins"] + doc["controllers"]["pid"]["wins"] >= 4
    d = doc["paired"]["against"]["pid"]["median"]
    assert d["ci"][0] <= d["difference"] <= d["ci"][1]
    assert (out / "small_rmse.png").read_bytes()[:4] == b"\x89PNG"


def test_tune_family_cma_is_optional(tmp_path, capsys):
    """cma is not a dependency: without it, --optimizer cma is one error line naming the package."""
    import importlib.util

    from cfontsm_ros.tools.cli import main
    if importlib.util.find_spec("cma") is not None:
        pytest.skip("cma is installed here")
    fam = _family(tmp_path, plants=2)
    assert main(["tune", "--controller", "tdc_pd", "--family", str(fam), "--budget", "5", "--optimizer", "cma",
                 "--out", str(tmp_path / "g.yaml")]) == 2
    assert "--optimizer cma needs the cma package (pip install cma)" in capsys.readouterr().err


def test_tune_family_writes_gains_and_the_search(tmp_path, capsys):
    from cfontsm_ros.tools.cli import main
    fam = _family(tmp_path, plants=2)
    out, js = tmp_path / "g.yaml", tmp_path / "search.json"
    assert main(["tune", "--controller", "tdc_pd", "--family", str(fam), "--budget", "5", "--seed", "2",
                 "--out", str(out), "--json", str(js), "--workers", "1"]) == 0
    text = out.read_text()
    assert "Tuned on family small (2 plants, mean + worst 20 %) by sobol-nm with seed 2 and 5 evaluations" in text
    search = json.loads(js.read_text())
    assert len(search["trace"]) == 5 and search["score"] == min(search["trace"]) and len(search["per_scenario"]) == 2
    assert capsys.readouterr().err.count("tdc_pd run ") == 5


@pytest.mark.parametrize("args,error", [
    (["--family", "train", "--scenario", "nominal"], "give one or more --scenario, or one --family"),
    ([], "give one or more --scenario, or one --family"),
])
def test_tune_takes_scenarios_or_one_family(args, error, tmp_path, capsys):
    from cfontsm_ros.tools.cli import main
    assert main(["tune", "--controller", "pid", "--budget", "4", "--out", str(tmp_path / "g.yaml"), *args]) == 2
    assert error in capsys.readouterr().err
