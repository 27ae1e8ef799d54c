"""References: ``at(t)`` (the loop's plain-Python lists) against ``sample(t)`` and the
conditions each trajectory is built to meet."""

import numpy as np
import pytest

from cfontsm_ros.control.trajectory import BlendIn, MinimumJerk, Sinusoids, Spline

SINUS = Sinusoids([{"amplitude": [0.5, 0.4], "frequency_hz": [0.25, 0.4], "phase": [0.0, 1.0]},
                   {"amplitude": [0.1, 0.05], "frequency_hz": [1.5, 2.0]}], offset=[-1.0, 0.3])
TIMES = [0.2, 0.9, 1.4, 2.6]
POINTS = np.array([[-0.9, 0.35], [-0.5, 0.1], [-0.7, 0.6], [-0.2, 0.0]])
V0, A0 = [0.3, -0.2], [1.0, 0.5]


def _spline():
    return Spline(TIMES, POINTS, V0, A0)


def _close(at, sample):
    for got, want in zip(at, sample):
        assert type(got) is list and all(type(x) is float for x in got)
        np.testing.assert_allclose(got, want, rtol=1e-9, atol=1e-9)


@pytest.mark.parametrize("make", [
    lambda: SINUS,
    _spline,
    lambda: BlendIn(SINUS, [-0.9, 0.35], 0.5, 2.0),
    lambda: BlendIn(_spline(), [-1.0, 0.2], 0.3, 1.0),
    lambda: MinimumJerk([[0.0, 0.0], [0.5, -0.3], [0.2, 0.1]], 0.8, 0.2),  # the base class's at()
], ids=["sinusoids", "spline", "blend-sinusoids", "blend-spline", "min-jerk"])
def test_at_is_sample_as_lists(make):
    traj = make()
    for t in np.concatenate([np.linspace(-0.5, 4.0, 211), TIMES]).tolist():
        _close(traj.at(t), traj.sample(t))


def test_spline_at_meets_its_conditions():
    s = _spline()
    for t, p in zip(TIMES, POINTS):
        np.testing.assert_allclose(s.at(t)[0], p, atol=1e-12)
    q, dq, ddq = s.at(TIMES[0])
    np.testing.assert_allclose(dq, V0, atol=1e-9)
    np.testing.assert_allclose(ddq, A0, atol=1e-9)
    q, dq, ddq = s.at(TIMES[-1] - 1e-9)                 # comes to rest at the end
    np.testing.assert_allclose(dq + ddq, 0.0, atol=1e-6)
    q, dq, ddq = s.at(10.0)                             # holds the end
    np.testing.assert_allclose(q, POINTS[-1], atol=1e-12)
    assert dq == ddq == [0.0, 0.0]
    # acceleration continuous across the knots (a quintic spline: C^4)
    for t in TIMES[1:-1]:
        np.testing.assert_allclose(s.at(t - 1e-7)[2], s.at(t + 1e-7)[2], atol=1e-4)


def test_blend_in_starts_at_rest_from_the_pose_and_ends_on_the_trajectory():
    b = BlendIn(SINUS, [-0.9, 0.35], 0.5, 2.0)
    assert b.at(0.5) == ([-0.9, 0.35], [0.0, 0.0], [0.0, 0.0])
    assert b.at(2.5) == SINUS.at(2.5) and b.at(3.0) == SINUS.at(3.0)


def test_a_csv_reference_starts_and_ends_at_rest_with_continuous_acceleration(tmp_path):
    from cfontsm_ros.control.trajectory import CsvTrajectory
    f = tmp_path / "ref.csv"
    f.write_text("t,q1,q2\n0,0,0\n1,0.4,-0.2\n2,0.0,0.1\n")
    traj = CsvTrajectory(f)
    q, dq, ddq = traj.sample(np.array([0.0, 1.0, 2.0]))
    np.testing.assert_allclose(q, [[0, 0], [0.4, -0.2], [0.0, 0.1]], atol=1e-12)  # through the points
    for t in (0.0, 2.0):  # no step at either end: velocity and acceleration reach zero there
        _, dq_in, ddq_in = traj.sample(t + (1e-6 if t == 0.0 else -1e-6))
        assert np.abs(dq_in).max() < 1e-5 and np.abs(ddq_in).max() < 1e-4, (t, dq_in, ddq_in)
    _close(traj.at(1.3), traj.sample(1.3))
