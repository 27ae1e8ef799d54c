"""An identification experiment's bag (``cfontsm identify --excite``) as a
:class:`~cfontsm_ros.offline.identify.Record`: the link angles and applied torque of
``joint_states``, the motor angles of ``motor_states`` where recorded, while the controller ran
(its ``reference``'s stamps bound the run). Topics under any one namespace, as ``cfontsm plot``
finds them."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from rosbags.rosbag2 import Reader

from ..offline.identify import Record
from .bag_reader import JOINT_STATE
from .bag_writer import TYPESTORE

TOPICS = ("joint_states", "motor_states", "reference")
DIAGNOSTICS = "diagnostic_msgs/msg/DiagnosticArray"


def read_experiment(path) -> tuple[Record, str]:
    """``(record, feedback)``: the run, and what the link angles were (``measured``, or
    ``estimated`` where a bridge with ``feedback: motor`` published an estimate, whose
    diagnostics say so: then the record's link angles are the motor angles' and ``th`` is None,
    so the fit is the rigid one on what was measured). ValueError naming what is missing."""
    series = {name: ([], [], []) for name in TOPICS}
    feedback = "measured"
    with Reader(Path(path)) as reader:
        conns = [c for c in reader.connections if c.msgtype == JOINT_STATE and c.topic.rsplit("/", 1)[-1] in TOPICS
                 or c.msgtype == DIAGNOSTICS]
        for name in TOPICS:
            same = sorted({c.topic for c in conns if c.topic.rsplit("/", 1)[-1] == name})
            if len(same) > 1:
                raise ValueError(f"{path}: holds {name} under {len(same)} names {same}: one arm's run is read")
        for conn, _, raw in reader.messages(connections=conns) if conns else ():
            m = TYPESTORE.deserialize_cdr(raw, conn.msgtype)
            if conn.msgtype == DIAGNOSTICS:
                if any(kv.key == "feedback" and kv.value == "motor" for s in m.status for kv in s.values):
                    feedback = "estimated"
                continue
            t, pos, eff = series[conn.topic.rsplit("/", 1)[-1]]
            t.append(m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec)
            pos.append(np.array(m.position, float))
            eff.append(np.array(m.effort, float))
    t_ref = series["reference"][0]
    if len(t_ref) < 2:
        raise ValueError(f"{path}: no controller reference recorded: not an identification run (cfontsm identify --excite)")
    lo, hi = min(t_ref), max(t_ref)

    def during(name, field):
        t, pos, eff = series[name]
        if not t:
            return None, None
        t = np.array(t)
        order = np.argsort(t)
        x = np.array(pos if field == "position" else eff)[order]
        t = t[order]
        sel = (t >= lo) & (t <= hi)
        return t[sel], x[sel]

    t, q = during("joint_states", "position")
    if t is None or len(t) < 100:
        raise ValueError(f"{path}: {0 if t is None else len(t)} joint_states while the controller ran: too few")
    _, tau = during("joint_states", "effort")
    if tau.shape != q.shape:
        raise ValueError(f"{path}: joint_states carry no effort (the torque applied): nothing to identify from")
    t_th, th = during("motor_states", "position")
    if feedback == "estimated":  # the joint states are an estimate from the motor angles: fit what was measured
        if t_th is None:
            raise ValueError(f"{path}: the link angles were estimated but no motor_states were recorded")
        return Record(t_th, th, np.column_stack([np.interp(t_th, t, tau[:, j]) for j in range(2)])), feedback
    return Record(t, q, tau, th, t_th=t_th), feedback
