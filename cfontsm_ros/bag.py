"""Reading run records back: a rosbag2 bag (``cfontsm demo --record``, the ``recorder``
node) into the demo's analysis, and ``cfontsm plot BAG``."""

from __future__ import annotations

from pathlib import Path

from rosbags.rosbag2 import Reader

from .record import TYPESTORE

# topic in the bag -> (the analysis' name, the field that carries the values)
FIELDS = {"/joint_states": ("joint_states", "position"), "/motor_torque_cmd": ("motor_torque_cmd", "effort"),
          "/controller/reference": ("reference", "position")}


def read_bag(path) -> dict:
    """``{joint_states, motor_torque_cmd, reference}``: lists of (stamp s, receipt s, values)."""
    data = {name: [] for name, _ in FIELDS.values()}
    with Reader(Path(path)) as reader:
        conns = [c for c in reader.connections if c.topic in FIELDS]
        for conn, t_ns, raw in reader.messages(connections=conns):
            name, field = FIELDS[conn.topic]
            m = TYPESTORE.deserialize_cdr(raw, conn.msgtype)
            stamp = m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec
            data[name].append((stamp, t_ns * 1e-9, list(getattr(m, field))))
    return data


def plot_bag(path, out_dir="plots") -> list:
    from .demo import analyse, plot_analysis
    res = analyse(read_bag(path), t_from=0.0)
    print(f"{Path(path).name}: RMSE per joint {[f'{1e3 * x:.3f} mrad' for x in res['rmse']]} over "
          f"{res['samples']} reference samples (the whole record: the demo's own figure leaves out its start)")
    return plot_analysis(res, out_dir, f"run record {Path(path).name}")
