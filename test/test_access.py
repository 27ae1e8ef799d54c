"""Who may move the arm, as processes: a foreign node (``/ceo_fuzzer``) publishes torque
commands and calls the services of the bridge (emulated drives), sim_plant and the controller.
None of its torque reaches the drives or the plant, every refusal names it, and the allowed
controller's commands are used again once it is gone (on sim_plant, the controller tracks)."""

import json
import subprocess
import sys

import numpy as np
import pytest
from nodehelp import CFG, clear, diag, enable, rate_args, start_loop, wait_for

from cfontsm_ros.tools.observer import PLANT_STATUS, enable_nodes, wait_heard
from cfontsm_ros.tools.processes import ros_env

pytestmark = [pytest.mark.ros, pytest.mark.process, pytest.mark.slow]

FOREIGN = [-17.5, 9.5]  # N m, joint side: within the limits, far from what the controller asks here
FUZZER = """
import json, sys, time, rclpy
from sensor_msgs.msg import JointState
from std_srvs.srv import SetBool, Trigger
calls, seconds, tau = json.loads(sys.argv[1]), float(sys.argv[2]), json.loads(sys.argv[3])
rclpy.init()
node = rclpy.create_node("ceo_fuzzer")
pub = node.create_publisher(JointState, "/motor_torque_cmd", 10)
clients = {s: node.create_client(SetBool if s.endswith("enable") else Trigger, s) for s in calls}
end = time.monotonic() + 30
while not pub.get_subscription_count() and time.monotonic() < end:
    rclpy.spin_once(node, timeout_sec=0.05)
msg, futures, sent = JointState(name=["joint1", "joint2"], effort=tau), {}, 0

def call():
    for s, cli in clients.items():
        if s not in futures and cli.service_is_ready():
            futures[s] = cli.call_async(SetBool.Request(data=True) if s.endswith("enable") else Trigger.Request())

end = time.monotonic() + seconds
while time.monotonic() < end:  # commands at about 200 Hz, the calls once their servers are seen
    msg.header.stamp = node.get_clock().now().to_msg()
    pub.publish(msg)
    sent += 1
    call()
    rclpy.spin_once(node, timeout_sec=0.005)
end = time.monotonic() + 30
while time.monotonic() < end:  # until every call is answered; "call again" is taken at its word
    for s, f in list(futures.items()):
        if f.done() and f.result().message.endswith("call again"):
            del futures[s]
    if len(futures) == len(clients) and all(f.done() for f in futures.values()):
        break
    call()
    rclpy.spin_once(node, timeout_sec=0.05)
print(json.dumps({"sent": sent, **{s: [f.result().success, f.result().message] for s, f in futures.items()}}))
"""


def fuzz(rec, calls, seconds=3.0):
    """Run the foreign node for ``seconds`` of commands (and until its calls are answered),
    spinning ``rec`` meanwhile; its report: commands sent, and (success, message) per service."""
    p = subprocess.Popen([sys.executable, "-c", FUZZER, json.dumps(calls), str(seconds), json.dumps(FOREIGN)],
                         env=ros_env(), stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    while p.poll() is None:
        rec.spin_for(0.1)
    out = p.stdout.read()
    assert p.returncode == 0, out
    report = json.loads(out.strip().splitlines()[-1])
    assert report["sent"] > 100 and set(report) == {"sent", *calls}, report
    for service in calls:
        ok, message = report[service]
        assert not ok and message.startswith("refused: ['/ceo_fuzzer'] have a client of " + service), (service, message)
    return report


def efforts(rec):
    """Every joint_states effort recorded so far (the torque applied: the plant's, or what the
    drives report)."""
    from rclpy.serialization import deserialize_message
    return np.array([deserialize_message(raw, rec.JointState).effort for _, raw in rec.raw["joint_states"]])


def assert_no_foreign_torque(rec):
    e = efforts(rec)
    assert len(e) > 100, len(e)  # a sample: the recorder drops many under load
    near = np.abs(e - FOREIGN).max(axis=1) < 0.5
    assert not near.any(), e[near][:5]


def refused_by(rec, status):
    d = diag(rec, status)
    assert int(d["calls_refused"]) >= 1 and "['/ceo_fuzzer']" in d["last_refused_call"], d


def test_sim_plant_and_controller_obey_neither_foreign_commands_nor_calls(rec, nodes):
    start_loop(rec, nodes)
    rec.spin_for(1.0)
    clear(rec)
    fuzz(rec, ["/sim_plant/reset", "/controller/enable"])
    assert_no_foreign_torque(rec)
    d = diag(rec, "sim_plant: plant")
    assert d["foreign_publishers"] == "['/ceo_fuzzer']" and int(d["commands_dropped"]) > 100, d
    refused_by(rec, "sim_plant: plant")
    refused_by(rec, "controller: loop")
    # gone, the controller runs as before (re-enabled by the operator if the arm fell meanwhile)
    enable(rec)
    rec.spin_for(1.0)
    assert diag(rec)["mode"] == "running"
    assert diag(rec, "sim_plant: plant")["command"] == "fresh"


BRIDGE = [CFG / "hardware_mit.yaml"]
# as the demo runs it: link-side encoders, and timeouts over a loaded host's stalls (not the subject)
ARM = ["feedback:=link", "drive_timeout_ms:=2000", "bridge:feedback_timeout:=1.0", "bridge:command_timeout:=0.5"]
# The controller stays disabled beside the bridge: its (zero) commands at 1 kHz are what the
# bridge must keep using. Enabled, its swing of the emulated arm faults on this loaded 2-core
# machine now and then (test_whole_stack's too): tracking is not the subject here.
CONTROLLER = ["state_timeout:=0.5"]


def _bridge_enabled(rec, nodes, controller=True):
    nodes("emulated_arm", BRIDGE, [*ARM, *rate_args("bridge")])
    if controller:
        nodes("controller", [CFG / "controller.yaml"], [*CONTROLLER, *rate_args()])
    clear(rec)
    wait_for(rec, lambda: len(rec.decode()["joint_states"]) > 50, 30, "joint_states from the bridge")
    enable_nodes(rec, ["bridge"])
    if controller:
        wait_heard(rec, PLANT_STATUS["can"])
    clear(rec)


def _recovers(rec):
    """The operator resets the bridge's fault and enables it again (refused until the graph
    forgets the foreign node's clients); the controller's commands are used again."""
    from std_srvs.srv import Trigger
    wait_for(rec, lambda: rec.call("bridge/reset_fault", Trigger, Trigger.Request(), 5.0)[0], 20, "reset_fault")
    enable_nodes(rec, ["bridge"])
    wait_heard(rec, PLANT_STATUS["can"])
    bus = diag(rec, "bridge: bus")
    assert bus["mode"] == "running" and bus["command"] == "fresh", bus


def test_the_bridge_beside_the_controller_takes_no_foreign_torque(rec, nodes):
    _bridge_enabled(rec, nodes)
    fuzz(rec, ["/bridge/enable", "/bridge/reset_fault", "/bridge/set_zero"])
    assert_no_foreign_torque(rec)
    bus = diag(rec, "bridge: bus")
    assert bus["mode"] == "fault" and "/ceo_fuzzer" in bus["cause"], bus
    assert bus["foreign_publishers"] == "['/ceo_fuzzer']", bus
    refused_by(rec, "bridge: bus")
    _recovers(rec)


def test_a_foreign_commander_alone_faults_the_bridge_naming_it(rec, nodes):
    """The case the two-commanders check cannot see: one foreign publisher while the
    controller is down, the bridge enabled."""
    _bridge_enabled(rec, nodes, controller=False)
    # 6 s: its commands count once the bridge's graph names it (a second or more on a loaded host)
    fuzz(rec, [], seconds=6.0)
    assert_no_foreign_torque(rec)
    bus = diag(rec, "bridge: bus")
    assert bus["mode"] == "fault" and bus["cause"].startswith("11 commands on /motor_torque_cmd while foreign "
                                                              "publisher(s) ['/ceo_fuzzer'] published there"), bus
    nodes("controller", [CFG / "controller.yaml"], CONTROLLER)
    _recovers(rec)
