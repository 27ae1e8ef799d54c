"""Keeps any DDS traffic of the tests on loopback, in a domain of this run's own; the markers'
shared rules; the fixtures of the tests that run nodes as processes.

Markers (``pytest -m "not process" -n 2`` is the fast loop): ``ros`` needs rclpy (skipped without it,
unless CFONTSM_REQUIRE_ROS=1, as in CI, makes its absence an error); ``process`` starts the
package's nodes or tools as processes; ``can`` runs the CAN path; ``slow`` takes over ~10 s.
"""

import importlib.util
import os
import signal
import time

import pytest
from _pytest.runner import runtestprotocol

from cfontsm_ros.runtime.capacity import RATES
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


# The premise of the tests that run nodes or the CAN path in real time: this computer gets its
# CPU. A virtual machine's host can take it back (steal time, /proc/stat): on this kind of shared
# 2-core VM, 36-48 % for minutes at a time on a bad day, 0-10 % otherwise. A test that fails
# while the host stole more than STEAL_LIMIT of the CPU runs once more, once a 5 s window is
# back under it (at most STEAL_WAIT s later): failing again with less steal is a failure,
# failing again under as much a skip naming the figures. Every such rerun is printed.
STEAL_LIMIT, STEAL_WAIT = 0.15, 120.0
_REALTIME = {"process", "can"}
_HOST_NOTES = []


def _cpu_times():
    """(steal, total) jiffies of all CPUs since boot, or None where /proc/stat has no steal."""
    try:
        with open("/proc/stat") as f:
            fields = [int(x) for x in f.readline().split()[1:9]]
    except (OSError, ValueError):
        return None
    return (fields[7], sum(fields)) if len(fields) == 8 else None


def _stolen(since) -> float:
    now = _cpu_times()
    return (now[0] - since[0]) / max(1, now[1] - since[1])


def _failed(reports) -> bool:
    return any(r.failed for r in reports)


def pytest_runtest_protocol(item, nextitem):
    if not _REALTIME & set(item.keywords) or (start := _cpu_times()) is None:
        return None  # pytest's own protocol
    item.ihook.pytest_runtest_logstart(nodeid=item.nodeid, location=item.location)
    reports = runtestprotocol(item, nextitem=nextitem, log=False)
    stolen = _stolen(start)
    if _failed(reports) and stolen > STEAL_LIMIT:
        end = time.monotonic() + STEAL_WAIT
        while time.monotonic() < end:
            window = _cpu_times()
            time.sleep(5.0)
            if _stolen(window) <= STEAL_LIMIT:
                break
        first = next(r for r in reports if r.failed)
        item._initrequest()  # fresh fixture values for the second run
        start = _cpu_times()
        reports = runtestprotocol(item, nextitem=nextitem, log=False)
        again = _stolen(start)
        note = (f"{item.nodeid}: failed while the host stole {stolen:.0%} of the CPU (limit {STEAL_LIMIT:.0%}), "
                f"ran again ({again:.0%} stolen): ")
        if _failed(reports) and again > STEAL_LIMIT:
            for r in reports:
                if r.failed:
                    r.outcome, r.longrepr = "skipped", (str(item.path), item.location[1],
                                                        f"Skipped: {note}failed again, the host short both times")
            _HOST_NOTES.append(note + "failed again, skipped")
        else:
            _HOST_NOTES.append(note + ("failed again" if _failed(reports) else "passed"))
            for r in reports:
                r.sections.append(("first run, under steal", str(first.longrepr)[-2000:]))
    for r in reports:
        item.ihook.pytest_runtest_logreport(report=r)
    item.ihook.pytest_runtest_logfinish(nodeid=item.nodeid, location=item.location)
    return True


@pytest.fixture(scope="session", autouse=True)
def _measure_stack_rate(request):
    """Measure :func:`nodehelp.stack_rate` before the first test, when the run has process tests:
    later, a module's own publishers on motor_torque_cmd (test_bridge_nodes') would be a second
    commander of the check's bridge, which then faults and fits no rate."""
    if any("process" in item.keywords for item in request.session.items):
        from nodehelp import stack_rate
        stack_rate()


def pytest_terminal_summary(terminalreporter):
    if "CFONTSM_TEST_RATE" in os.environ:  # measured (or set) for this run's process tests
        why = os.environ.get("CFONTSM_TEST_RATE_WHY", "set by the caller")
        terminalreporter.write_line(f"process tests ran the stack at {os.environ['CFONTSM_TEST_RATE']} Hz, "
                                    f"test_whole_stack at {min(RATES):g} Hz ({why})")
    for note in _HOST_NOTES:
        terminalreporter.write_line(f"host steal: {note}")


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
