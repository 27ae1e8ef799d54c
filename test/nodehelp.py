"""Helpers of the tests that run nodes as processes (the fixtures are in conftest.py)."""

import os
import time

from cfontsm_ros.config import config_dir
from cfontsm_ros.runtime.capacity import RATES
from cfontsm_ros.tools.observer import PLANT_STATUS, wait_heard

CFG = config_dir()


def stack_rate() -> float:
    """The rate (Hz) the process tests whose subject is not timing run the stack at: the highest
    that ``cfontsm check --can mit`` finds this computer holds at the start of the run (1000,
    500 or 250 Hz; a busy or slow machine gets a lower one), measured once per run and kept in
    CFONTSM_TEST_RATE (set it to choose). With the MIT stack's ``emulated_arm`` beside it, the
    heavier of the stacks: without it, with one core busy, the check found 1000 Hz fit where the
    stacks ran at 460-750 Hz and faulted. When no rate fits, the
    lowest band with gains of its own, 250 Hz (the summary line says why): below it the tests'
    tracking bounds, set for the gains, are not theirs to meet (at 100 Hz, on the 250 Hz gains,
    the sim stack tracked at 39 mrad against its 20)."""
    if "CFONTSM_TEST_RATE" not in os.environ:
        from cfontsm_ros.tools.check import check
        result = check(1000.0, 0.5, "cfontsm", seconds=2.0, can="mit")
        r = result["recommended"]
        os.environ["CFONTSM_TEST_RATE"] = f"{r['rate_hz'] if r else min(RATES):g}"
        os.environ["CFONTSM_TEST_RATE_WHY"] = "; ".join(
            f"{e['probe']['rate_hz']:g} Hz: {'fits' if e['fits'] else ', '.join(e['why'])}" for e in result["probes"]) \
            + ("" if r else "; none fits: the lowest band with gains")
    return float(os.environ["CFONTSM_TEST_RATE"])


def rate_args(node: str = "") -> list:
    """``rate_hz`` at :func:`stack_rate` for a node's ``-p`` arguments (with ``node``, for the
    node of that name only: ``bridge`` inside ``emulated_arm``)."""
    return [f"{node + ':' if node else ''}rate_hz:={stack_rate():.1f}"]


def clear(rec):
    for v in (*rec.data.values(), *rec.raw.values()):
        v.clear()
    rec.diagnostics.clear()


def wait_for(rec, cond, timeout, what):
    assert rec.spin_for(timeout, until=cond), f"timed out after {timeout} s waiting for {what}"


def enable(rec, timeout=20.0):
    """Enable the controller once sim_plant hears its commands, retrying up to ``timeout`` s."""
    wait_heard(rec, PLANT_STATUS["sim"])
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        ok, why = rec.enable(True)
        if ok:
            return
        rec.spin_for(0.3)
    raise AssertionError(f"enable failed: {why}")


def diag(rec, name="controller: loop"):
    """The first status ``name`` made after this call. The controller's says when
    (``steady_time_s``, this machine's monotonic clock): one published before a fault can
    arrive after the fault's first zero command."""
    since = time.perf_counter()
    rec.diagnostics.pop(name, None)
    wait_for(rec, lambda: name in rec.diagnostics and float(rec.diagnostics[name].get("steady_time_s", "inf")) > since,
             5.0, f"diagnostics '{name}'")
    return rec.diagnostics[name]


def start_loop(rec, nodes, run=True, state_timeout=0.5):
    """sim_plant and controller up, joint states flowing, the controller enabled if ``run``.
    ``state_timeout`` 0.5 s: this shared 2-core machine stalls processes for 50-65 ms now and
    then, a fault that is not these tests' subject; tests of a stale state give theirs."""
    plant = nodes("sim_plant", [CFG / "sim_plant.yaml"], rate_args())
    ctrl = nodes("controller", [CFG / "controller.yaml"], [f"state_timeout:={state_timeout}", *rate_args()])
    clear(rec)
    wait_for(rec, lambda: len(rec.decode()["joint_states"]) > 50, 30, "joint_states")
    if run:
        enable(rec)
    return plant, ctrl


def last_cmd(rec):
    return rec.decode()["motor_torque_cmd"][-1][2] if rec.decode()["motor_torque_cmd"] else None



class ParameterClient:
    """``set(params) -> (results, values)`` on the parameter services of ``node``: the
    results of one SetParameters call of all of ``params``, then the values read back. One
    client for many sets, as a tuning tool keeps one (each new client is discovered anew by
    the node's middleware, work a burst of sets need not add to the loop's)."""

    def __init__(self, rec, node="controller"):
        from rcl_interfaces.srv import GetParameters, SetParameters
        self.rec = rec
        self.cli = rec.node.create_client(SetParameters, f"{node}/set_parameters")
        self.get = rec.node.create_client(GetParameters, f"{node}/get_parameters")
        if not (self.cli.wait_for_service(timeout_sec=20.0) and self.get.wait_for_service(timeout_sec=20.0)):
            self.close()
            raise AssertionError(f"no parameter services of {node} in 20 s")

    def _call(self, client, request, what):
        """The response, asking again up to twice: a response can be lost while the server
        still matches this new client's reader (once in CI, 10 s without one). A set of the
        same values is idempotent."""
        for _ in range(3):
            fut = client.call_async(request)
            if self.rec.spin_for(5.0, until=fut.done):
                return fut.result()
        raise AssertionError(f"no response to {what} in 3 tries of 5 s")

    def set(self, params):
        from rcl_interfaces.srv import GetParameters, SetParameters
        from rclpy.parameter import Parameter
        results = self._call(self.cli, SetParameters.Request(
            parameters=[Parameter(k, value=v).to_parameter_msg() for k, v in params.items()]), "set_parameters").results
        got = self._call(self.get, GetParameters.Request(names=list(params)), "get_parameters")
        return results, [list(v.double_array_value) or v.double_value for v in got.values]

    def close(self):
        self.rec.node.destroy_client(self.cli)
        self.rec.node.destroy_client(self.get)


def set_params(rec, params, node="controller"):
    """One set through a client of its own (:class:`ParameterClient`), as ``ros2 param set``."""
    client = ParameterClient(rec, node)
    try:
        return client.set(params)
    finally:
        client.close()
