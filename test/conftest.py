"""Keeps any DDS traffic of the tests on loopback, in a domain of this run's own; the
fixtures of the tests that run nodes as processes."""

import os
import signal

import pytest

from cfontsm_ros.demo import ros_env

# Loopback, and a domain of this run's own for the tests' nodes and the nodes they start:
# CFONTSM_DOMAIN_ID if set (.ci/run sets one), else a random one, never the ROS_DOMAIN_ID
# exported in the shell, which on the arm's computer may be the live arm's.
ros_env()


@pytest.fixture(scope="module")
def rec():
    """A test node recording the demo's topics and calling the nodes' services."""
    from cfontsm_ros.demo import Recorder
    r = Recorder()
    yield r
    r.close()


@pytest.fixture
def nodes():
    """``nodes(name, params, extra)`` starts a node process; all are stopped afterwards."""
    from cfontsm_ros.demo import start_node, stop_node
    procs = []

    def start(name, params=(), extra=()):
        procs.append(start_node(name, params, extra))
        return procs[-1]

    yield start
    for p in procs:
        if p.poll() is None:
            os.kill(p.pid, signal.SIGCONT)
        stop_node(p)
