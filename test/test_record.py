"""Run records: crash-safe rosbag2 bags (MCAP) written through rosbags, read back with
rosbags, from the demo, from a node's ``record`` parameter, and after a SIGKILL."""

import os
import signal
import sys
import time

import numpy as np
import pytest
import yaml
from nodehelp import stack_rate
from rosbags.rosbag2 import Reader

from cfontsm_ros.records.bag_writer import BagWriter


def cdr_joint_state(i: int, n: int = 1) -> bytes:
    """A JointState of ``n`` joints stamped ``i`` s, position (rad) and effort (N m) ``i``."""
    from cfontsm_ros.records.bag_writer import TYPESTORE
    JS = TYPESTORE.types["sensor_msgs/msg/JointState"]
    Header, Time = TYPESTORE.types["std_msgs/msg/Header"], TYPESTORE.types["builtin_interfaces/msg/Time"]
    m = JS(header=Header(stamp=Time(sec=i, nanosec=0), frame_id=""), name=[f"joint{j + 1}" for j in range(n)],
           position=np.full(n, float(i)), velocity=np.zeros(n), effort=np.full(n, float(i)))
    return TYPESTORE.serialize_cdr(m, "sensor_msgs/msg/JointState")


def test_bag_survives_a_crash_with_all_but_the_open_file(tmp_path):
    bag = BagWriter(tmp_path / "run", {"/joint_states": "sensor_msgs/msg/JointState"}, split_s=1.0)
    t0 = 1_700_000_000_000_000_000
    for i in range(250):                      # 2.5 s at 100 Hz; never closed, as after SIGKILL
        bag.write("/joint_states", t0 + i * 10_000_000, cdr_joint_state(i))
    with Reader(tmp_path / "run") as r:
        msgs = list(r.messages())
        assert r.message_count == len(msgs) == 200          # the two finished files
        assert [c.topic for c in r.connections] == ["/joint_states"]
    bag.close()
    with Reader(tmp_path / "run") as r:
        assert r.message_count == 250 and r.start_time == t0
        assert r.end_time - t0 in (249 * 10_000_000, 249 * 10_000_000 + 1)  # rosbags: end exclusive


def test_bag_never_overwrites(tmp_path):
    (tmp_path / "run").mkdir()
    with pytest.raises(FileExistsError):
        BagWriter(tmp_path / "run", {"/joint_states": "sensor_msgs/msg/JointState"})


def test_plot_of_a_bag_without_reference_draws_positions_and_torques(tmp_path, capsys):
    """A plant's bag (its ``record`` parameter) has no /controller/reference: ``cfontsm plot``
    draws what it has and says so."""
    from cfontsm_ros.tools.cli import main
    bag = BagWriter(tmp_path / "plant_bag",
                    {t: "sensor_msgs/msg/JointState" for t in ("/joint_states", "/motor_torque_cmd")})
    for i in range(20):
        for t in ("/joint_states", "/motor_torque_cmd"):
            bag.write(t, i * 1_000_000, cdr_joint_state(i, 2))
    bag.close()
    assert main(["plot", str(tmp_path / "plant_bag"), "--out", str(tmp_path / "plots")]) == 0
    assert "no /controller/reference" in capsys.readouterr().out
    assert {f.name for f in (tmp_path / "plots").iterdir()} == {"positions.png", "torques.png"}


def test_plot_of_a_bag_recorded_under_a_namespace(tmp_path, capsys):
    """A controller's bag under ``-r __ns:=/arm -r __node:=ctrl`` (its topics' names, as in
    test_node_record_parameter_under_a_namespace_and_a_new_name): ``cfontsm plot`` finds them by
    their last name and their type."""
    from cfontsm_ros.records.bag_reader import read_bag
    from cfontsm_ros.tools.cli import main
    topics = ("/arm/joint_states", "/arm/motor_torque_cmd", "/arm/ctrl/reference")
    bag = BagWriter(tmp_path / "ctrl_bag", {t: "sensor_msgs/msg/JointState" for t in topics})
    for i in range(20):
        for t in topics:
            bag.write(t, i * 1_000_000, cdr_joint_state(i, 2))
    bag.close()
    data = read_bag(tmp_path / "ctrl_bag")
    assert {k: len(v) for k, v in data.items()} == {"joint_states": 20, "motor_torque_cmd": 20, "reference": 20}
    assert main(["plot", str(tmp_path / "ctrl_bag"), "--out", str(tmp_path / "plots")]) == 0
    assert "RMSE per joint ['0.000 mrad', '0.000 mrad'] over 20 reference samples" in capsys.readouterr().out
    assert {f.name for f in (tmp_path / "plots").iterdir()} == {"tracking.png", "errors.png", "torques.png"}


def test_plot_of_an_experiments_bag_without_commands(tmp_path, capsys):
    """An identification experiment records joint_states and the reference, not the commands:
    ``cfontsm plot`` draws the tracking, and the torque plot is empty."""
    from cfontsm_ros.tools.cli import main
    topics = ("/joint_states", "/controller/reference")
    bag = BagWriter(tmp_path / "experiment", {t: "sensor_msgs/msg/JointState" for t in topics})
    for i in range(20):
        for t in topics:
            bag.write(t, i * 1_000_000, cdr_joint_state(i, 2))
    bag.close()
    assert main(["plot", str(tmp_path / "experiment"), "--out", str(tmp_path / "plots")]) == 0
    assert "over 20 reference samples" in capsys.readouterr().out
    assert {f.name for f in (tmp_path / "plots").iterdir()} == {"tracking.png", "errors.png", "torques.png"}


@pytest.mark.parametrize("topics,error", [
    (("/arm/joint_states", "/leg/joint_states"), ("{path}: holds joint_states under 2 names ['/arm/joint_states',"
                                                  " '/leg/joint_states']: which to plot is ambiguous (cfontsm plot"
                                                  " reads one arm's run)")),
    (("/arm/drive_emulator/plant_state",), "bag: nothing to plot: 0 joint states and no /controller/reference"),
])
def test_plot_of_a_bag_without_one_run_to_plot_is_one_error_line(tmp_path, capsys, topics, error):
    from cfontsm_ros.tools.cli import main
    bag = BagWriter(tmp_path / "bag", {t: "sensor_msgs/msg/JointState" for t in topics})
    for t in topics:
        bag.write(t, 0, cdr_joint_state(0, 2))
    bag.close()
    assert main(["plot", str(tmp_path / "bag"), "--out", str(tmp_path / "plots")]) == 2
    assert capsys.readouterr().err == f"cfontsm plot: error: {error.format(path=tmp_path / 'bag')}\n"


@pytest.mark.ros
@pytest.mark.process
def test_demo_record_holds_what_the_nodes_published(tmp_path):
    from cfontsm_ros.records.bag_reader import read_bag
    from cfontsm_ros.tools.demo import demo
    # 5 s: the recorder may start a second or more after the controller on a loaded host, and the
    # record must still hold over 2 s of commands. 0.5 s allowed for a stalled process, as in
    # test_whole_stack: the test is about the record (beside a busy loop a 339 ms stale state faulted it)
    s = demo(duration=5.0, plot_dir=None, record=tmp_path / "demo_bag", json_path=tmp_path / "s.json",
             rate_hz=stack_rate(), state_timeout=0.5)
    assert s["exit_codes"]["recorder"] == 0
    with Reader(tmp_path / "demo_bag") as r:
        counts = {c.topic: c.msgcount for c in r.connections}
    assert set(counts) == {"/joint_states", "/motor_torque_cmd", "/controller/reference", "/controller/state",
                           "/diagnostics"}
    assert counts["/diagnostics"] >= 3, counts
    data = read_bag(tmp_path / "demo_bag")
    # most of the commands the controller published while recording (one per tick; under load
    # the recorder drops some: best effort, depth 1), whatever the machine's speed
    stamps = [st for st, _, _ in data["motor_torque_cmd"]]
    published = float(s["controller_diagnostics"]["rate_hz"]) * (stamps[-1] - stamps[0])
    assert counts["/motor_torque_cmd"] > 0.5 * published > stack_rate(), (counts, published)  # over 2 s of them
    assert len(data["reference"]) == counts["/controller/reference"]
    from cfontsm_ros.tools.cli import main
    assert main(["plot", str(tmp_path / "demo_bag"), "--out", str(tmp_path / "plots")]) == 0
    assert {f.name for f in (tmp_path / "plots").iterdir()} == {"tracking.png", "errors.png", "torques.png"}


@pytest.mark.ros
@pytest.mark.process
def test_node_record_parameter_and_sigkill(tmp_path):
    """sim_plant records through its ``record`` parameter; the recorder is SIGKILLed
    mid-run and its bag still opens with all but the last second."""
    from cfontsm_ros.config import config_dir
    from cfontsm_ros.tools.processes import ros_env, start_node, stop_node
    ros_env()
    rate = stack_rate()
    plant = start_node("sim_plant", [config_dir() / "sim_plant.yaml"], [f"record:={tmp_path / 'plant_bag'}",
                                                                        f"rate_hz:={rate}"])
    try:
        deadline = time.monotonic() + 30
        while not (tmp_path / "plant_bag" / "metadata.yaml").exists():   # the first second is done
            assert time.monotonic() < deadline and plant.poll() is None, plant.stdout.read()
            time.sleep(0.2)
        time.sleep(2.5)
        import subprocess
        pid = int(subprocess.run(["pgrep", "-f", f"path:={tmp_path / 'plant_bag'}"], capture_output=True,
                                 text=True).stdout.split()[0])
        t_kill = time.time_ns()
        os.kill(pid, signal.SIGKILL)
        with Reader(tmp_path / "plant_bag") as r:
            start, end = r.start_time, r.end_time
            counts = {c.topic: c.msgcount for c in r.connections}
        assert (t_kill - end) / 1e9 < 1.5, (t_kill - end) / 1e9   # all but about the last second
        span = (end - start) / 1e9
        # what a loaded plant published in the span recorded: most of one state per period
        assert span > 1.5 and counts["/joint_states"] > 0.5 * rate * span, (span, counts)
    finally:
        assert stop_node(plant) == 0


@pytest.mark.ros
@pytest.mark.process
def test_recorder_stops_and_closes_its_bag_when_its_node_is_killed(tmp_path):
    """The node recording through ``record`` is SIGKILLed: its recorder is told (parent_pid,
    PR_SET_PDEATHSIG), closes the bag and exits; a recorder whose parent is already gone does
    not start."""
    import subprocess

    from cfontsm_ros.config import config_dir
    from cfontsm_ros.tools.processes import ros_env, start_node
    ros_env()
    bag = tmp_path / "plant_bag"
    plant = start_node("sim_plant", [config_dir() / "sim_plant.yaml"], [f"record:={bag}", f"rate_hz:={stack_rate()}"])
    try:
        deadline = time.monotonic() + 30
        while not (bag / "metadata.yaml").exists():
            assert time.monotonic() < deadline and plant.poll() is None, plant.stdout.read()
            time.sleep(0.2)
        pid = int(subprocess.run(["pgrep", "-f", f"path:={bag}"], capture_output=True, text=True).stdout.split()[0])
    finally:
        plant.kill()
        plant.wait()
    deadline = time.monotonic() + 15
    while os.path.exists(f"/proc/{pid}") and open(f"/proc/{pid}/stat").read().split()[2] != "Z":
        assert time.monotonic() < deadline, "the recorder outlived its node"
        time.sleep(0.1)
    with Reader(bag) as r:
        assert {c.topic: c.msgcount for c in r.connections}["/joint_states"] > 0.3 * stack_rate()  # over its first second
    gone = subprocess.run([sys.executable, "-m", "cfontsm_ros.nodes.recorder", "--ros-args",
                           "-p", f"path:={tmp_path / 'b2'}",
                           "-p", "parent_pid:=999999999"], env=ros_env(), capture_output=True, text=True, timeout=60)
    assert gone.returncode == 1 and "parent_pid" in gone.stderr, gone.stderr


@pytest.mark.ros
@pytest.mark.process
def test_node_record_parameter_under_a_namespace_and_a_new_name(tmp_path):
    """Under ``-r __ns:=/arm`` (and the controller renamed) each node records its topics as it
    names them: relative ones in /arm, ``~/reference`` under its new name, ``/diagnostics``."""
    import subprocess

    from cfontsm_ros.tools.processes import ros_env, stop_node
    bags = {"sim_plant": tmp_path / "plant_bag", "controller": tmp_path / "ctrl_bag"}
    procs = [subprocess.Popen([sys.executable, "-m", f"cfontsm_ros.nodes.{node}", "--ros-args", "-r", "__ns:=/arm",
                               *(["-r", "__node:=ctrl"] if node == "controller" else []), "-p", f"record:={bag}"],
                              env=ros_env(), stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
             for node, bag in bags.items()]
    def heard(bag):  # by the metadata rewritten after each one-second file
        try:
            info = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
        except (OSError, TypeError, KeyError, yaml.YAMLError):  # not yet written
            return False
        counts = {t["topic_metadata"]["name"]: t["message_count"] for t in info["topics_with_message_count"]}
        return min(counts.get(t, 0) for t in ("/arm/joint_states", "/arm/motor_torque_cmd", "/diagnostics")) > 0

    try:  # until each has heard the other's topic too (discovery here took up to 3 s)
        deadline = time.monotonic() + 30
        while not all(heard(b) for b in bags.values()):
            assert time.monotonic() < deadline and all(p.poll() is None for p in procs)
            time.sleep(0.2)
    finally:
        codes = [stop_node(p) for p in procs]
    assert codes == [0, 0], [p.stdout.read() for p in procs]
    counts = {}
    for node, bag in bags.items():
        with Reader(bag) as r:
            counts[node] = {c.topic: c.msgcount for c in r.connections}
    assert set(counts["sim_plant"]) == {"/arm/joint_states", "/arm/motor_states", "/arm/motor_torque_cmd", "/diagnostics"}
    assert set(counts["controller"]) == {"/arm/joint_states", "/arm/motor_torque_cmd", "/arm/ctrl/reference",
                                         "/arm/ctrl/state", "/diagnostics"}
    for c in counts.values():
        assert min(c["/arm/joint_states"], c["/arm/motor_torque_cmd"], c["/diagnostics"]) > 0, counts
