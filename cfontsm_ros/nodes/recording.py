"""The ``record`` parameter every node has: a ``recorder`` child process writing the node's own
topics (under the names the node has for them) into a bag, stopped with the node."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

from .common import descriptor


def own_topic(node, topic: str) -> str:
    """The full name of ``node``'s publisher or subscription that is ``topic`` (a :data:`TYPES`
    name) relative to its namespace, absolute, or (``controller/reference``) its private
    ``~/reference``: as the node resolves it, with its namespace, name and remap rules."""
    own = {e.topic_name for e in (*node.publishers, *node.subscriptions)}
    forms = [topic, "/" + topic] + (["~/" + topic.split("/", 1)[1]] if "/" in topic else [])
    for name in map(node.resolve_topic_name, forms):
        if name in own:
            return name
    raise ValueError(f"parameter 'record': the node has no topic {topic!r} (it has {sorted(own)})")


def start_recording(node, topics) -> None:
    """The ``record`` parameter of a node: when set, a ``recorder`` child process writes
    ``topics`` (:data:`TYPES` names) into that bag, under the names the node has for them
    (:func:`own_topic`, passed as remap rules). It is told to stop (SIGINT) when the node stops
    or dies, even by SIGKILL (the recorder's ``parent_pid``), so its bag is then complete."""
    path = node.declare_parameter("record", "", descriptor(
        "write the node's topics to a rosbag2 (MCAP) bag in this new directory; empty: off",
        read_only=True)).value
    node.recording = None
    if not path:
        return

    topics = [t.lstrip("/") for t in topics]
    names = [own_topic(node, t) for t in topics]
    remaps = [a for t, n in zip(topics, names) if n != "/" + t for a in ("-r", f"/{t}:={n}")]
    before = [node.count_subscribers(t) for t in names]
    proc = subprocess.Popen(
        [sys.executable, "-m", "cfontsm_ros.nodes.recorder", "--ros-args", "-r", f"__node:={node.get_name()}_recorder",
         *remaps, "-p", f"path:={path}", "-p", f"topics:=[{','.join(topics)}]", "-p", f"parent_pid:={os.getpid()}"])
    node.recording = Recording(proc)
    # start-up waits until the recorder listens, so it misses none of this node's messages
    end = time.monotonic() + 20.0
    while any(node.count_subscribers(t) <= b for t, b in zip(names, before)):
        if proc.poll() is not None or time.monotonic() > end:
            raise RuntimeError(f"parameter 'record' = {path!r}: the recorder did not start "
                               f"(exit {proc.poll()})")
        time.sleep(0.05)


class Recording:
    """The ``recorder`` child process of a node; :meth:`stop` ends it with its bag complete."""

    def __init__(self, proc: subprocess.Popen):
        self.proc = proc

    def stop(self, timeout: float = 10.0) -> None:
        p = self.proc
        if p.poll() is None:
            p.send_signal(signal.SIGINT)
            try:
                p.wait(timeout)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()


