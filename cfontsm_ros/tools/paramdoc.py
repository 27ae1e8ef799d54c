"""The nodes' parameter tables for ``docs/nodes.md``, generated from what each node declares.

Each node is built in this process with rclpy (``bridge`` and ``drive_emulator`` on a python-can
``virtual`` bus, ``recorder`` writing into a temporary directory), never spun, and destroyed
again. A table row comes from the node's own ``declare_parameter`` call (name, default as the
code declares it, whatever overrides the construction needed) and from the descriptor the node
then reports (type, range, constraints, read-only, description). The parameters that every
node declares alike (the loop's) get one table of their own; rclpy's own (``use_sim_time``, ...)
are left out. DDS stays on loopback in a domain of its own, as for the demo.

    python -m cfontsm_ros.tools.paramdoc                      # the tables, on stdout
    python -m cfontsm_ros.tools.paramdoc --write docs/nodes.md   # between the markers there
    python -m cfontsm_ros.tools.paramdoc --check docs/nodes.md   # exit 1 if they are stale
"""

from __future__ import annotations

import argparse
import difflib
import os
import sys
import tempfile
from contextlib import contextmanager
from pathlib import Path

from .processes import ros_env

BEGIN = "<!-- BEGIN parameter tables: python -m cfontsm_ros.tools.paramdoc --write docs/nodes.md -->"
END = "<!-- END parameter tables -->"

# node (and its module under cfontsm_ros.nodes) -> (class, parameters set for its construction here)
NODES = {
    "controller": ("ControllerNode", {}),
    "sim_plant": ("SimPlantNode", {}),
    "bridge": ("BridgeNode", {"can.interface": "virtual", "can.channel": "paramdoc"}),
    "drive_emulator": ("DriveEmulatorNode", {"can.interface": "virtual", "can.channel": "paramdoc"}),
    "recorder": ("RecorderNode", {"path": None}),  # None: a new directory in a temporary one
}

def _fmt(value) -> str:
    """A default as a parameter file would write it."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return f"{value:.6g}"
    if isinstance(value, str):
        return f'"{value}"' if value == "" else value
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_fmt(v) for v in value) + "]"
    return str(value)


def _default(name: str, value) -> str:
    if name == "cpu_affinity" and list(value) == list(range(os.cpu_count())):
        return "all CPUs"  # declared as every CPU of the machine it runs on
    return _fmt(value)


def _type(d) -> str:
    from rclpy.parameter import Parameter

    return Parameter.Type(d.type).name.lower().replace("_array", "[]")  # DOUBLE_ARRAY -> double[]


def _range(d) -> str:
    parts = [f"[{_fmt(r.from_value)}, {_fmt(r.to_value)}]" for r in d.floating_point_range]
    parts += [f"{r.from_value}..{r.to_value}" for r in d.integer_range]
    if d.additional_constraints:
        parts.append(d.additional_constraints)
    return "; ".join(parts)


def _cell(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")


@contextmanager
def _declarations(record: dict):
    """Record ``(node name, parameter) -> default`` of every ``declare_parameter`` call."""
    from rclpy.node import Node

    declare = Node.declare_parameter

    def recording(self, name, value=None, *args, **kwargs):
        record.setdefault((self.get_name(), name), value)
        return declare(self, name, value, *args, **kwargs)

    Node.declare_parameter = recording
    try:
        yield
    finally:
        Node.declare_parameter = declare


def collect() -> dict[str, list[tuple]]:
    """node -> rows ``(name, type, default, range, read-only, description)``, in declaration order."""
    import importlib

    import rclpy
    from rclpy.node import Node

    ros_env()
    if rclpy.ok():
        raise RuntimeError("paramdoc builds the nodes in rclpy's default context: it must not be initialised yet")
    out = {}
    with tempfile.TemporaryDirectory() as tmp:
        args = ["--ros-args"]  # node-name:parameter:=value, as -p on each node's command line
        for node_name, (_, sets) in NODES.items():
            for k, v in sets.items():
                args += ["-p", f"{node_name}:{k}:={v if v is not None else Path(tmp) / node_name}"]
        rclpy.init(args=args)
        try:
            probe = Node("paramdoc_probe")
            rclpy_own = set(probe.get_parameters_by_prefix(""))  # what rclpy declares on any node
            probe.destroy_node()
            for node_name, (cls_name, _) in NODES.items():
                cls = getattr(importlib.import_module(f"cfontsm_ros.nodes.{node_name}"), cls_name)
                record: dict = {}
                with _declarations(record):
                    node = cls()
                try:
                    names = [n for (owner, n) in record if owner == node_name and n not in rclpy_own]
                    out[node_name] = [
                        (name, _type(d), _default(name, record[(node_name, name)]), _range(d),
                         "yes" if d.read_only else "", d.description)
                        for name, d in zip(names, node.describe_parameters(names))]
                finally:
                    node.safe_stop()
                    node.destroy_node()
        finally:
            rclpy.try_shutdown()
    return out


def _table(rows) -> list[str]:
    lines = ["| parameter | type | default | range / constraints | read-only | description |",
             "|---|---|---|---|---|---|"]
    for name, typ, default, rng, ro, doc in rows:
        lines.append(f"| `{name}` | {typ} | `{_cell(default)}` | {_cell(rng)} | {ro} | {_cell(doc)} |")
    return lines


def render(tables: dict[str, list[tuple]]) -> str:
    """Markdown: the parameters every node declares alike, then one table per node."""
    common = set.intersection(*(set(rows) for rows in tables.values()))
    first = next(iter(tables.values()))
    lines = ["### Every node", "",
             "Declared alike by " + ", ".join(f"`{n}`" for n in tables) + " (the process's loop):", ""]
    lines += _table([r for r in first if r in common])
    for node, rows in tables.items():
        lines += ["", f"### `{node}`", ""] + _table([r for r in rows if r not in common])
    return "\n".join(lines) + "\n"


def _replace(text: str, block: str, path: Path) -> str:
    if BEGIN not in text or END not in text:
        raise SystemExit(f"{path}: the markers are missing:\n{BEGIN}\n{END}")
    head, rest = text.split(BEGIN, 1)
    return head + BEGIN + "\n\n" + block + "\n" + END + rest.split(END, 1)[1]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m cfontsm_ros.tools.paramdoc", description=__doc__.splitlines()[0])
    group = ap.add_mutually_exclusive_group()
    group.add_argument("--write", type=Path, help="replace the tables between the markers in this file")
    group.add_argument("--check", type=Path, help="exit 1, with a diff, if this file's tables differ")
    args = ap.parse_args(argv)
    block = render(collect())
    if args.write is None and args.check is None:
        sys.stdout.write(block)
        return 0
    path = args.write or args.check
    text = path.read_text()
    new = _replace(text, block, path)
    if args.write is not None:
        path.write_text(new)
        return 0
    if new != text:
        sys.stdout.writelines(difflib.unified_diff(text.splitlines(True), new.splitlines(True), str(path),
                                                   "generated"))
        print(f"{path}: the parameter tables are stale; run python -m cfontsm_ros.tools.paramdoc --write {path}",
              file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
