"""Reading run records back: a rosbag2 bag (``cfontsm demo --record``, the ``recorder``
node) into the demo's analysis, and ``cfontsm plot BAG``."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from rosbags.rosbag2 import Reader

from .bag_writer import TYPESTORE

# the topic's last name component (the analysis' name) -> the field that carries the values
FIELDS = {"joint_states": "position", "motor_torque_cmd": "effort", "reference": "position"}
JOINT_STATE = "sensor_msgs/msg/JointState"


def find_topics(path, connections) -> dict:
    """``{topic: the analysis' name}``: the JointState topics of :data:`FIELDS` under whatever
    namespace they were recorded (``/arm/joint_states``; ``/controller/reference``, a renamed
    controller's ``/arm/ctrl/reference``); a ValueError if the bag holds one under two names."""
    topics = {c.topic: c.topic.rsplit("/", 1)[-1] for c in connections
              if c.msgtype == JOINT_STATE and c.topic.rsplit("/", 1)[-1] in FIELDS}
    for name in FIELDS:
        same = sorted(t for t, n in topics.items() if n == name)
        if len(same) > 1:
            raise ValueError(f"{path}: holds {name} under {len(same)} names {same}: which to plot is"
                             " ambiguous (cfontsm plot reads one arm's run)")
    return topics


def read_bag(path) -> dict:
    """``{joint_states, motor_torque_cmd, reference}``: lists of (stamp s, receipt s, values)."""
    data = {name: [] for name in FIELDS}
    with Reader(Path(path)) as reader:
        topics = find_topics(path, reader.connections)
        conns = [c for c in reader.connections if c.topic in topics]
        for conn, t_ns, raw in reader.messages(connections=conns) if conns else ():  # none: rosbags reads all
            name = topics[conn.topic]
            m = TYPESTORE.deserialize_cdr(raw, conn.msgtype)
            stamp = m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec
            data[name].append((stamp, t_ns * 1e-9, list(getattr(m, FIELDS[name]))))
    return data


def plot_bag(path, out_dir="plots") -> list:
    """The demo's tracking, error and torque plots of a bag with ``/controller/reference`` (a
    controller's or the demo's); of any other (a plant's), joint positions and commanded torques.
    The topics may be under a namespace (:func:`find_topics`)."""
    from .analysis import analyse, plot_analysis
    data, name = read_bag(path), Path(path).name
    if data["reference"]:
        res = analyse(data, t_from=0.0)
        print(f"{name}: RMSE per joint {[f'{1e3 * x:.3f} mrad' for x in res['rmse']]} over {res['samples']} "
              f"reference samples (the whole record: the demo's own figure leaves out its start)")
        return plot_analysis(res, out_dir, f"run record {name}")
    return plot_without_reference(data, name, out_dir)


def plot_without_reference(data: dict, name: str, out_dir) -> list:
    """``positions.png`` (joint_states, rad) and ``torques.png`` (motor_torque_cmd at the joint
    state stamps, N m; empty without commands) of :func:`read_bag`'s ``data``."""
    from ..offline.plots import plot_runs
    from ..offline.sim import Run
    js, cmd = sorted(data["joint_states"]), sorted(data["motor_torque_cmd"])
    if len(js) < 2:
        raise RuntimeError(f"{name}: nothing to plot: {len(js)} joint states and no /controller/reference")
    t, q = np.array([m[0] for m in js]), np.array([m[2] for m in js])
    tau = np.full_like(q, np.nan)
    if cmd:
        t_c, tau_c = np.array([c[0] for c in cmd]), np.array([c[2] for c in cmd])
        tau = np.column_stack([np.interp(t, t_c, tau_c[:, j]) for j in range(q.shape[1])])
    print(f"{name}: no /controller/reference (not a controller's or the demo's bag): joint positions and "
          f"commanded torques ({len(cmd)} commands), no tracking error")
    run = Run(t - t[0], q, np.full_like(q, np.nan), tau, np.zeros_like(q), np.zeros(q.shape, bool), False)
    return plot_runs(Path(out_dir), f"run record {name}", {"recorded": run}, reference=False)
