"""Joint matching, joint-state checks and loop statistics (no ROS)."""

import math

import numpy as np
import pytest

from cfontsm_ros.runtime.checks import JointMap, check_state
from cfontsm_ros.runtime.stats import LoopStats

J = JointMap(["joint1", "joint2"])


def check(names=("joint2", "joint1"), pos=(0.2, 0.1), vel=(2.0, 1.0), stamp=10.0, now=10.001,
          last=None):
    return check_state(J, list(names), list(pos), list(vel), stamp, now, 0.02, last)[:2]


def test_matched_by_name_not_order():
    q, dq = check()
    np.testing.assert_array_equal(q, [0.1, 0.2])
    np.testing.assert_array_equal(dq, [1.0, 2.0])


def test_extra_joints_ignored_velocity_optional():
    q, dq = check(names=("a", "joint1", "joint2"), pos=(9.0, 0.1, 0.2), vel=())
    np.testing.assert_array_equal(q, [0.1, 0.2])
    assert dq is None


@pytest.mark.parametrize("kwargs,words", [
    (dict(pos=(0.1,)), "inconsistent lengths"),
    (dict(vel=(1.0,)), "inconsistent lengths"),
    (dict(names=("joint1", "elbow")), "missing"),
    (dict(names=("joint1", "joint1")), "missing"),
    (dict(pos=(math.nan, 0.1)), "non-finite position"),
    (dict(pos=(math.inf, 0.1)), "non-finite position"),
    (dict(vel=(-math.inf, 0.1)), "non-finite velocity"),
    (dict(stamp=9.9), "stale"),
    (dict(stamp=math.nan), "stale"),
    (dict(stamp=10.5), "future"),
    (dict(last=10.0005), "went back"),
])
def test_bad_states_name_the_cause(kwargs, words):
    with pytest.raises(ValueError, match=words):
        check(**kwargs)


def test_effort_is_matched_and_checked():
    q, dq, tau = check_state(J, ["joint2", "joint1"], [0.2, 0.1], [], 10.0, 10.001, 0.02, None,
                             [5.0, 3.0])
    np.testing.assert_array_equal(tau, [3.0, 5.0])
    with pytest.raises(ValueError, match="non-finite effort"):
        check_state(J, ["joint1", "joint2"], [0.1, 0.2], [], 10.0, 10.001, 0.02, None, [math.nan, 0])
    with pytest.raises(ValueError, match="inconsistent"):
        check_state(J, ["joint1", "joint2"], [0.1, 0.2], [], 10.0, 10.001, 0.02, None, [1.0])


@pytest.mark.parametrize("pos", [(None, 0.1), ([0.1], 0.2)])
def test_values_that_are_not_numbers_are_a_value_error(pos):
    with pytest.raises(ValueError, match="must be numbers"):  # not a TypeError, which the tick would not catch
        check(pos=pos)


def test_duplicate_names_rejected():
    with pytest.raises(ValueError, match="duplicate"):
        check(names=("joint1", "joint2", "joint1"), pos=(0, 0, 0), vel=(0, 0, 0))


def test_loop_stats():
    s = LoopStats(1e-3, window=100)
    t = 0.0
    for k in range(200):
        s.tick(t, t + 20e-6, t + 30e-6 + (2e-3 if k == 150 else 0.0), 0.5e-3)
        t += 1e-3 if k % 50 else 1.5e-3
    out = s.summary()
    assert out["ticks"] == 200 and out["overruns"] == 1
    assert out["period_p50_ms"] == pytest.approx(1.0)
    assert out["period_max_ms"] == pytest.approx(1.5)
    assert out["compute_p99_us"] == pytest.approx(20.0)
    assert out["latency_p50_ms"] == pytest.approx(0.5)


def test_limits_name_the_joint():
    from cfontsm_ros.runtime.checks import check_limit

    def check(x, limits):
        check_limit(["joint1", "joint2"], x, limits, "tracking error", "tracking_error_limit", "rad")
    check([0.1, -0.2], [0.2, 0.2])
    check([5.0, -5.0], [0.0, 0.0])  # 0: no limit
    with pytest.raises(ValueError, match=r"tracking error -0.201 rad on joint2 over tracking_error_limit 0.2 rad"):
        check([0.1, -0.201], [0.2, 0.2])
    with pytest.raises(ValueError, match="joint1"):
        check([np.nan, 0.0], [0.2, 0.2])
    with pytest.raises(ValueError, match=r"\+0.500 rad on joint2"):  # the largest excess of those over
        check([0.3, 0.5], [0.2, 0.2])
    with pytest.raises(ValueError, match=r"\+0.300 rad on joint1 over tracking_error_limit 0.1"):  # per joint
        check([0.3, 0.5], [0.1, 0.45])
