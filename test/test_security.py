"""DDS security (SROS2 enclaves, enforced): sim_plant and the controller enrolled, an
operator enrolled, and a foreign node that is not: its commands never reach the plant, which
does not even see it. Needs a Fast DDS built with its security plugins; where it has none, the
enforced run skips with the error that trying gave (docs/security.md says what was verified)."""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
from sros import have_openssl, make_keystore, openssl

from cfontsm_ros.config import config_dir
from cfontsm_ros.tools.processes import ros_env, stop_node

CFG = config_dir()
ENCLAVES = {"sim_plant": "/cfontsm_ros/sim_plant", "controller": "/cfontsm_ros/controller",
            "operator": "/cfontsm_ros/operator"}  # as the launch files and docs/security.md name them
needs_openssl = pytest.mark.skipif(not have_openssl(), reason="needs the openssl command line")

# The operator (the observer, enrolled through ROS_SECURITY_ENCLAVE_OVERRIDE as ros2cli tools
# are): enables the controller, starts the foreign node with the environment it is given,
# records the plant's applied torque meanwhile, and reports.
OPERATOR = """
import json, subprocess, sys, time
import numpy as np
from rclpy.serialization import deserialize_message
sys.path.insert(0, sys.argv[1])
from nodehelp import clear, diag, enable
from test_access import FOREIGN, FUZZER
from cfontsm_ros.tools.observer import Observer
rec = Observer()
clear(rec)
rec.spin_for(30.0, until=lambda: len(rec.raw["joint_states"]) > 50)
enable(rec)
clear(rec)
fuzzer = subprocess.Popen([sys.executable, "-c", FUZZER, "[]", "3.0", json.dumps(FOREIGN)], env=json.loads(sys.argv[2]),
                          stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
while fuzzer.poll() is None:
    rec.spin_for(0.1)
e = np.array([deserialize_message(raw, rec.JointState).effort for _, raw in rec.raw["joint_states"]])
print(json.dumps(dict(fuzzer=fuzzer.returncode, fuzzer_out=fuzzer.stdout.read()[-2000:], samples=len(e),
                      foreign=int((np.abs(e - FOREIGN).max(axis=1) < 0.5).sum()),
                      plant=diag(rec, "sim_plant: plant"), controller=diag(rec)["mode"])))
rec.close()
"""


def secure_env(keystore, enclave=None) -> dict:
    env = ros_env() | {"ROS_SECURITY_ENABLE": "true", "ROS_SECURITY_STRATEGY": "Enforce",
                       "ROS_SECURITY_KEYSTORE": str(keystore)}
    return env | ({"ROS_SECURITY_ENCLAVE_OVERRIDE": enclave} if enclave else {})


def security_error(keystore) -> str:
    """"" if an enrolled node starts with enforcement on here, else the error it gave."""
    p = subprocess.run([sys.executable, "-c", "import rclpy; rclpy.init(); rclpy.create_node('probe')"],
                       env=secure_env(keystore, ENCLAVES["operator"]), capture_output=True, text=True, timeout=60)
    lines = [ln for ln in p.stderr.splitlines() if "Error" in ln]
    return "" if p.returncode == 0 else (lines[-1] if lines else p.stderr.strip()[-500:])


@pytest.fixture(scope="module")
def keystore(tmp_path_factory):
    return make_keystore(tmp_path_factory.mktemp("keystore"), int(ros_env()["ROS_DOMAIN_ID"]), ENCLAVES.values())


@needs_openssl
def test_the_keystore_is_signed_by_its_ca(keystore):
    ca = keystore / "public" / "ca.cert.pem"
    signed = sorted(keystore.rglob("*.p7s"))
    assert len(signed) == 1 + 2 * len(ENCLAVES)   # governance, and per enclave its copy and permissions
    for p7s in signed:
        assert "Verification successful" in openssl("smime", "-verify", "-in", p7s, "-CAfile", ca, "-out", os.devnull)
    for name in ENCLAVES.values():
        d = keystore / "enclaves" / name.strip("/")
        assert openssl("verify", "-CAfile", ca, d / "cert.pem").strip().endswith(": OK")
        assert f"CN = {name}" in openssl("x509", "-noout", "-subject", "-in", d / "cert.pem")
        assert {f.name for f in d.iterdir()} == {"cert.pem", "key.pem", "identity_ca.cert.pem", "permissions_ca.cert.pem",
                                                 "governance.p7s", "permissions.p7s", "permissions.xml"}


@needs_openssl
@pytest.mark.ros
@pytest.mark.process
@pytest.mark.slow
@pytest.mark.parametrize("enforced", [False, True], ids=["plain", "enforced"])
def test_an_unenrolled_node_cannot_command_the_plant(keystore, enforced):
    """Plain, the allow-list stops the foreign node's commands (and names it); enforced, DDS
    keeps it out: the plant never hears it. The plain run checks this test's own machinery
    where the enforced one cannot run."""
    if enforced and (why := security_error(keystore)):
        pytest.skip(f"DDS security cannot be enforced here: {why}")
    env = (lambda node: secure_env(keystore, ENCLAVES[node])) if enforced else (lambda node: ros_env())
    procs = [subprocess.Popen([sys.executable, "-m", f"cfontsm_ros.nodes.{node}", "--ros-args", "--params-file",
                               str(CFG / f"{node}.yaml"), *extra], env=env(node),
                              stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
             for node, extra in (("sim_plant", []), ("controller", ["-p", "state_timeout:=0.5"]))]
    try:
        out = subprocess.run([sys.executable, "-c", OPERATOR, str(Path(__file__).parent), json.dumps(ros_env())],
                             env=env("operator"), capture_output=True, text=True, timeout=180)
    finally:
        codes = [stop_node(p) for p in procs]
    assert out.returncode == 0, out.stderr[-3000:]
    r = json.loads(out.stdout.strip().splitlines()[-1])
    assert r["fuzzer"] == 0 and r["samples"] > 100 and r["foreign"] == 0, r
    assert r["plant"]["foreign_publishers"] == ("none" if enforced else "['/ceo_fuzzer']"), r["plant"]
    if enforced:   # it never got in, so nothing stopped the controller's commands
        assert r["controller"] == "running" and r["plant"]["command"] == "fresh", r
    assert codes == [0, 0], [p.stdout.read()[-2000:] for p in procs]
