"""The command line's checks of its arguments: one error line, before anything starts."""

from cfontsm_ros.tools.cli import main


def test_demo_with_a_duration_that_is_not_positive_starts_nothing(capsys, monkeypatch):
    import cfontsm_ros.tools.demo as demo
    monkeypatch.setattr(demo, "start_node", lambda *a, **k: (_ for _ in ()).throw(AssertionError("started")))
    for d in ("-1", "0"):
        assert main(["demo", "--duration", d, "--out", ""]) == 2
        assert capsys.readouterr().err == f"cfontsm demo: error: --duration {float(d):g}: must be > 0 s\n"
