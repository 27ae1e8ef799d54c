"""The capacity check: its verdict on measured figures, the rate bands' gains, and (marked) one
real short run of ``cfontsm check``."""

import json
import subprocess
import sys

import pytest

from cfontsm_ros.config import RATE_BANDS, gains_file, load_parameters, motor_feedback_file, rate_band
from cfontsm_ros.control import CONTROLLERS
from cfontsm_ros.runtime.capacity import Probe, candidate_rates, judge


def probe(**kw):
    base = dict(rate_hz=1000.0, achieved_hz=999.0, period_p99_ms=1.2, period_max_ms=3.0, compute_p50_us=30.0,
                compute_p99_us=80.0, rtt_p50_ms=0.4, rtt_p99_ms=0.9, rtt_max_ms=2.0, lost=0, sent=3000)
    return Probe(**{**base, **kw})


def test_a_loop_that_keeps_its_rate_fits_and_its_state_age_sets_the_timeout():
    v = judge(probe())
    assert v.rate_fits and not v.why
    assert v.oldest_state_s == pytest.approx(0.001 + 0.003 + 0.001)   # rtt/2 + period max + a period
    assert v.recommended_timeout_s == pytest.approx(0.010)             # twice that, rounded up to 5 ms


@pytest.mark.parametrize("kw,why", [
    ({"achieved_hz": 900.0}, "the timer reached 900 of 1000 Hz"),
    ({"period_p99_ms": 2.5}, "period p99 2.50 ms, over 2 periods"),
    ({"compute_p99_us": 600.0}, "the law took 600 µs at p99, over 500 µs"),
    ({"lost": 200}, "200 of 3000 joint states did not come back"),
    ({"extra": {"bridge_rate_hz": 930.0, "bridge_mode": "running"}}, "the bridge cycled at 930 of 1000 Hz"),
    ({"extra": {"bridge_mode": "no report"}}, "the bridge cycled at 0 of 1000 Hz"),
    ({"extra": {"bridge_rate_hz": 999.0, "bridge_mode": "fault (no feedback from drive 1)"}},
     "the bridge ended fault (no feedback from drive 1), not running"),
])
def test_each_rule_names_what_did_not_fit(kw, why):
    v = judge(probe(**kw))
    assert not v.rate_fits and any(why in w for w in v.why), v.why


def test_a_slow_rate_is_recommended_at_least_five_periods():
    v = judge(probe(rate_hz=250.0, achieved_hz=250.0, period_p99_ms=4.2, period_max_ms=4.5, rtt_max_ms=1.0))
    assert v.rate_fits and v.recommended_timeout_s == pytest.approx(0.020)   # 5 periods over 2 x 9 ms


def test_rates_tried_go_down_through_the_bands():
    assert candidate_rates(1000.0) == [1000.0, 500.0, 250.0]
    assert candidate_rates(400.0) == [400.0, 250.0]


def test_every_rate_band_has_gains_for_every_controller():
    assert [rate_band(r) for r in (2000, 1000, 700, 500, 400, 300, 250, 100)] == \
        [1000, 1000, 500, 500, 500, 250, 250, 250]
    for band in RATE_BANDS:
        for kind in CONTROLLERS:
            assert gains_file(kind, band).is_file(), (kind, band)


@pytest.mark.slow
@pytest.mark.parametrize("rate", RATE_BANDS)
def test_each_band_has_motor_feedback_gains_that_track_at_its_rate(rate):
    """``motor_feedback_file`` of each band (what ``cfontsm demo --feedback motor`` passes; 500 Hz
    has its own, 250 Hz takes 1 kHz's) holds cfontsm gains that track the ``motor_feedback``
    scenario (motor encoders only, the link angle estimated, 3 periods of delay) run at that
    rate: 10 s, scored over the last 5 s, no divergence and under 10 mrad on both joints (20 at
    250 Hz, where 3 periods are 12 ms; measured 4.4 / 1.2 at 1 kHz, 5.6 / 1.8 at 500, 14.2 / 7.6 at 250)."""
    from cfontsm_ros.offline.compare import run_one
    from cfontsm_ros.offline.scenario import Scenario
    f = motor_feedback_file(rate)
    assert f.parent.name == {1000.0: "config", 500.0: "500hz", 250.0: "config"}[rate], f
    assert f.is_file() and load_parameters(f, "controller")["cfontsm"], f
    sc = Scenario.load("motor_feedback").at_rate(rate)
    sc.duration, sc.metrics_window = 10.0, (5.0, 10.0)
    m = run_one(sc, "cfontsm", [f])[1]
    assert not m["diverged"] and max(m["rmse"]) < (20e-3 if rate == 250.0 else 10e-3), (f, m["rmse"], m["reason"])


@pytest.mark.slow
@pytest.mark.parametrize("rate", [500.0, 250.0])
def test_the_band_gains_track_the_nominal_arm_at_their_rate(rate):
    """Each controller, with the gains of the band of ``rate``, tracks the nominal scenario run at
    ``rate`` (10 s, scored over the last 5 s): no divergence, and an RMSE under 10 mrad on both
    joints, where the reference swings 0.5 rad (at 250 Hz the loop's delay of a period is 4 ms:
    3-8 mrad). The 1 kHz gains at 250 Hz do not (four of five go over 30 mrad)."""
    from cfontsm_ros.offline.compare import run_one
    from cfontsm_ros.offline.scenario import Scenario
    sc = Scenario.load("nominal").at_rate(rate)
    sc.duration, sc.metrics_window = 10.0, (5.0, 10.0)
    for kind in CONTROLLERS:
        m = run_one(sc, kind)[1]
        assert not m["diverged"] and max(m["rmse"]) < 10e-3, (kind, m["rmse"], m["reason"])


@pytest.mark.ros
@pytest.mark.process
def test_cfontsm_check_measures_and_judges_this_computer(tmp_path):
    out = tmp_path / "check.json"
    p = subprocess.run([sys.executable, "-m", "cfontsm_ros.tools.cli", "check", "--seconds", "1", "--rate", "250",
                        "--can", "cia402", "--json", str(out)], capture_output=True, text=True, timeout=120)
    assert p.returncode in (0, 1), p.stderr
    r = json.loads(out.read_text())
    first = r["probes"][0]["probe"]
    assert first["rate_hz"] == 250.0 and 100 < first["achieved_hz"] < 260, first
    assert first["sent"] > 100 and first["rtt_p50_ms"] > 0 and first["compute_p50_us"] > 0, first
    bridge = first["extra"]  # cycled in the second process, against emulated CiA 402 drives
    assert 100 < bridge["bridge_rate_hz"] < 260 and bridge["bridge_cycle_p50_us"] > 0, bridge
    assert (p.returncode == 0) == r["fits"] and ("verdict: the configuration fits" in p.stdout) == r["fits"]
