"""Keeps any DDS traffic of the tests on loopback, in a domain of this run's own; the markers'
shared rules; the fixtures of the tests that run nodes as processes.

Markers (``pytest -m "not process" -n 2`` is the fast loop): ``ros`` needs rclpy (skipped without it,
unless CFONTSM_REQUIRE_ROS=1, as in CI, makes its absence an error); ``process`` starts the
package's nodes or tools as processes; ``can`` runs the CAN path; ``slow`` takes over ~10 s.
"""

import importlib.util
import os
import signal

import pytest

from cfontsm_ros.tools.processes import ros_env

# Loopback, and a domain of this run's own for the tests' nodes and the nodes they start:
# CFONTSM_DOMAIN_ID if set (.ci/run sets one), else a random one, never the ROS_DOMAIN_ID
# exported in the shell, which on the arm's computer may be the live arm's.
_SHELL_DOMAIN = os.environ.setdefault("CFONTSM_SHELL_DOMAIN_ID", os.environ.get("ROS_DOMAIN_ID", ""))
ros_env()
# Under pytest-xdist (-n 2) each worker has a domain of its own, so one worker's nodes never
# show in the other's graph: worker N moves 37 N domains on (within 1..100, never the shell's).
_WORKER = int(os.environ.get("PYTEST_XDIST_WORKER", "gw0")[2:])
if _WORKER:
    _base = int(os.environ["CFONTSM_DOMAIN_ID"])
    os.environ["CFONTSM_DOMAIN_ID"] = next(
        str(d) for d in ((_base - 1 + step) % 100 + 1 for step in range(37 * _WORKER, 37 * _WORKER + 100))
        if str(d) != _SHELL_DOMAIN)
    ros_env()

HAVE_ROS = importlib.util.find_spec("rclpy") is not None or os.environ.get("CFONTSM_REQUIRE_ROS") == "1"


def pytest_collection_modifyitems(config, items):
    skip = pytest.mark.skip(reason="needs rclpy: pip install -e '.[ros]' (CPython 3.11)")
    for item in items:
        if "ros" in item.keywords and not HAVE_ROS:
            item.add_marker(skip)


def pytest_terminal_summary(terminalreporter):
    if "CFONTSM_TEST_RATE" in os.environ:  # measured (or set) for this run's process tests
        why = os.environ.get("CFONTSM_TEST_RATE_WHY", "set by the caller")
        terminalreporter.write_line(f"process tests ran the stack at {os.environ['CFONTSM_TEST_RATE']} Hz ({why})")


@pytest.fixture(scope="module")
def rec():
    """A test node recording the stack's topics and calling the nodes' services."""
    from cfontsm_ros.tools.observer import Observer
    r = Observer()
    yield r
    r.close()


@pytest.fixture
def nodes():
    """``nodes(name, params, extra)`` starts a node process; all are stopped afterwards."""
    from cfontsm_ros.tools.processes import start_node, stop_node
    procs = []

    def start(name, params=(), extra=()):
        procs.append(start_node(name, params, extra))
        return procs[-1]

    yield start
    for p in procs:
        if p.poll() is None:
            os.kill(p.pid, signal.SIGCONT)
        stop_node(p)
