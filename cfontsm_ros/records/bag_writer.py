"""Run records as rosbag2 bags in MCAP storage, written through ``rosbags``, that survive a
crash: the bag is split into files of ``split_s`` seconds, and each finished file is listed
in ``metadata.yaml`` at once, so a process killed with SIGKILL leaves a bag that opens with
everything but the file being written (at most the last ``split_s``). ``ros2 bag info``,
``ros2 bag play``, Foxglove and PlotJuggler open it; ``cfontsm plot BAG`` draws it.

Messages go in as CDR bytes (what ``rclpy.serialization.serialize_message`` or a raw
subscription gives), stamped with the receive time in ns.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import yaml
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore

TYPESTORE = get_typestore(Stores.ROS2_JAZZY)


class BagWriter:
    def __init__(self, path, topics: dict, split_s: float = 1.0):
        """``topics``: name -> message type (``sensor_msgs/msg/JointState``)."""
        self.path = Path(path)
        if self.path.exists():
            raise FileExistsError(f"record: {self.path} exists already; a bag is never overwritten")
        self.path.mkdir(parents=True)
        self.topics, self.split_ns = dict(topics), int(split_s * 1e9)
        self._parts: list[dict] = []   # metadata of the finished files
        self._writer = None
        self._index = 0
        self._t_open = None
        self.count = 0

    def _open(self, t_ns: int) -> None:
        part = self.path / f".part{self._index}"
        self._writer = Writer(part, version=8, storage_plugin=StoragePlugin.MCAP)
        self._writer.open()
        self._conns = {t: self._writer.add_connection(t, m, typestore=TYPESTORE) for t, m in self.topics.items()}
        self._t_open = t_ns

    def _finish(self) -> None:
        """Close the file being written, move it into the bag, list it in metadata.yaml."""
        w, self._writer = self._writer, None
        w.close()
        part = w.path
        meta = yaml.safe_load((part / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
        src = part / meta["relative_file_paths"][0]
        name = f"{self.path.name}_{self._index}.mcap"
        shutil.move(str(src), str(self.path / name))
        shutil.rmtree(part)
        meta["relative_file_paths"] = [name]
        for f in meta.get("files", []):
            f["path"] = name
        self._parts.append(meta)
        self._index += 1
        self._write_metadata()

    def _write_metadata(self) -> None:
        parts = self._parts
        info = dict(parts[0])
        start = min(p["starting_time"]["nanoseconds_since_epoch"] for p in parts)
        end = max(p["starting_time"]["nanoseconds_since_epoch"] + p["duration"]["nanoseconds"] for p in parts)
        counts: dict = {}
        for p in parts:
            for t in p["topics_with_message_count"]:
                key = t["topic_metadata"]["name"]
                entry = counts.setdefault(key, {"topic_metadata": t["topic_metadata"], "message_count": 0})
                entry["message_count"] += t["message_count"]
        info.update(relative_file_paths=[n for p in parts for n in p["relative_file_paths"]],
                    files=[f for p in parts for f in p.get("files", [])],
                    starting_time={"nanoseconds_since_epoch": start}, duration={"nanoseconds": end - start},
                    message_count=sum(p["message_count"] for p in parts),
                    topics_with_message_count=list(counts.values()))
        tmp = self.path / ".metadata.yaml"
        tmp.write_text(yaml.safe_dump({"rosbag2_bagfile_information": info}, sort_keys=False))
        tmp.replace(self.path / "metadata.yaml")   # atomic: a reader sees the old or the new list

    def write(self, topic: str, t_ns: int, cdr: bytes) -> None:
        if self._writer is None:
            self._open(t_ns)
        elif t_ns - self._t_open >= self.split_ns:
            self._finish()
            self._open(t_ns)
        self._writer.write(self._conns[topic], t_ns, cdr)
        self.count += 1

    def close(self) -> None:
        if self._writer is not None:
            self._finish()
