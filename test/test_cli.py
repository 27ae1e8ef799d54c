"""The command line's checks of its arguments: one error line, before anything starts."""

import pytest

from cfontsm_ros.tools.cli import main


def test_demo_with_a_duration_that_is_not_positive_starts_nothing(capsys, monkeypatch):
    import cfontsm_ros.tools.demo as demo
    monkeypatch.setattr(demo, "start_node", lambda *a, **k: (_ for _ in ()).throw(AssertionError("started")))
    for d in ("-1", "0"):
        assert main(["demo", "--duration", d, "--out", ""]) == 2
        assert capsys.readouterr().err == f"cfontsm demo: error: --duration {float(d):g}: must be > 0 s\n"


def _plant_bag(tmp_path):
    """A plant's bag: joint states, no controller reference (not an identification run)."""
    from test_record import cdr_joint_state

    from cfontsm_ros.records.bag_writer import BagWriter
    bag = BagWriter(tmp_path / "plant_bag", {"/joint_states": "sensor_msgs/msg/JointState"})
    for i in range(20):
        bag.write("/joint_states", i * 1_000_000, cdr_joint_state(i, 2))
    bag.close()
    return tmp_path / "plant_bag"


def test_identify_checks_its_arguments_before_anything_starts(capsys, monkeypatch, tmp_path):
    import cfontsm_ros.tools.identify as identify
    monkeypatch.setattr(identify, "start_node", lambda *a, **k: (_ for _ in ()).throw(AssertionError("started")))
    for args, error in (
            (["--excite", "sim"], "--excite needs --record DIR, the bag to write"),
            (["bag", "--excite", "sim", "--record", str(tmp_path / "b")], "--excite records a new bag"),
            (["--excite", "sim", "--record", str(tmp_path / "b"), "--lower", "0", "0", "--upper", "-1", "1"],
             "bounds: lower [0.0, 0.0] must be below upper [-1.0, 1.0]"),
            (["--excite", "sim", "--record", str(tmp_path / "b"), "--max-velocity", "0", "1"],
             "velocity and acceleration limits must be > 0"),
            (["--excite", "sim", "--record", str(tmp_path), "--duration", "60"], "exists (a bag goes into a new directory)"),
            (["--excite", "sim", "--record", str(tmp_path / "b"), "--duration", "15"], "at least two periods"),
            ([str(tmp_path)], "give a bag to fit and --out FILE"),
            ([str(tmp_path), "--out", str(tmp_path / "x.yaml")], "metadata"),   # not a bag
            ([str(_plant_bag(tmp_path)), "--out", str(tmp_path / "x.yaml")], "no controller reference recorded"),
    ):
        assert main(["identify", *args]) == 2, args
        err = capsys.readouterr().err
        assert err.startswith("cfontsm identify: error: ") and error in err, err


def test_a_rate_that_is_not_positive_and_finite_is_refused(capsys):
    """0 Hz would read as "not given" (the config's rate), so it is refused with the others."""
    for command in (["demo"], ["check"], ["compare", "--scenario", "nominal"], ["tune", "--scenario", "nominal"],
                    ["identify", "--excite", "sim"]):
        for rate in ("0", "-250", "inf", "nan", "fast"):
            with pytest.raises(SystemExit) as exit_:
                main([*command, "--rate", rate])
            assert exit_.value.code == 2, (command, rate)
            err = capsys.readouterr().err
            assert f"argument --rate: {rate}" in err or f"argument --rate: '{rate}'" in err, err
