"""Starting and stopping the package's nodes as processes, as ``ros2 run`` would, with DDS on
loopback in a domain of their own: what the demo, the benchmarks and the tests use."""

from __future__ import annotations

import math
import os
import random
import signal
import subprocess
import sys
import time

from ..config import config_dir


def ros_env() -> dict:
    """This process's environment with DDS kept on loopback and a ROS_DOMAIN_ID of its own,
    for the nodes it starts: ``CFONTSM_DOMAIN_ID`` if set, else a random one that is never the
    ``ROS_DOMAIN_ID`` exported in the shell (it may be a live arm's), kept for the process."""
    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    if "CFONTSM_DOMAIN_ID" not in os.environ:
        shell = os.environ.get("ROS_DOMAIN_ID")
        os.environ["CFONTSM_DOMAIN_ID"] = str(random.choice([d for d in range(1, 101) if str(d) != shell]))
    os.environ["ROS_DOMAIN_ID"] = os.environ["CFONTSM_DOMAIN_ID"]
    return dict(os.environ)


def start_node(module: str, params=(), extra=()) -> subprocess.Popen:
    """``python -m cfontsm_ros.nodes.<module> --ros-args ...``: what ``ros2 run`` would start."""
    cmd = [sys.executable, "-m", f"cfontsm_ros.nodes.{module}", "--ros-args"]
    for f in params:
        cmd += ["--params-file", str(f)]
    for e in extra:
        cmd += ["-p", e]
    return subprocess.Popen(cmd, env=ros_env(), stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)


def check_alive(names, procs) -> None:
    """RuntimeError naming each of ``procs`` (named ``names``) that has exited, with its output's end."""
    dead = [f"{n} exited with {p.returncode}: {p.stdout.read().strip()[-500:] if p.stdout else ''}"
            for n, p in zip(names, procs) if p.poll() is not None]
    if dead:
        raise RuntimeError("; ".join(dead))


def split_cpus(pin: bool) -> tuple[list, list]:
    """``(loop, rest)``: the CPUs for the controller and for everything else, as
    ``cpu_affinity`` values. Pinned, the loop gets the last CPU and this process moves to the
    rest; otherwise both are every CPU (the nodes' default) and nothing is moved."""
    every = list(range(os.cpu_count()))
    if not pin or len(every) < 2:
        return every, every
    os.sched_setaffinity(0, every[:-1])
    return every[-1:], every[:-1]


def stop_node(proc: subprocess.Popen, timeout: float = 10.0) -> int:
    if proc.poll() is None:
        proc.send_signal(signal.SIGINT)
        try:
            proc.wait(timeout)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
    return proc.returncode


def _free_port() -> int:
    import socket
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _wait_for_port(port: int, proc: subprocess.Popen, timeout: float = 20.0) -> None:
    import socket
    end = time.monotonic() + timeout
    while time.monotonic() < end and proc.poll() is None:
        try:
            socket.create_connection(("127.0.0.1", port), 0.2).close()
            return
        except OSError:
            time.sleep(0.1)
    raise RuntimeError(f"drive_emulator did not serve port {port} within {timeout:g} s")


def stall_args(state_timeout: float) -> list[str]:
    """emulated_arm's parameters for a stack given ``state_timeout`` s against stalls: the
    bridge's feedback and command timeouts that long, CiA 402 heartbeats at a third of it (three
    missed are a fault; at least 100 ms), and the drives' own watchdog at twice it (at least
    100 ms), so a stall trips the bridge's own checks first."""
    return [f"bridge:feedback_timeout:={state_timeout}", f"bridge:command_timeout:={state_timeout}",
            f"cia402.heartbeat_ms:={max(100, math.ceil(1000 * state_timeout / 3))}",
            f"drive_timeout_ms:={max(100, round(2000 * state_timeout))}"]


def start_hardware(protocol: str, extra=(), emulator_extra=()) -> list:
    """drive_emulator (serving a virtual CAN bus on a loopback port) and bridge for
    ``protocol`` (config/hardware_<protocol>.yaml); returns them, bridge first."""
    port = _free_port()
    hw = config_dir() / f"hardware_{protocol}.yaml"
    emulator = start_node("drive_emulator", [hw], ["can.interface:=virtual", "can.channel:=cfontsm",
                                                   f"serve_port:={port}", *emulator_extra])
    try:
        _wait_for_port(port, emulator)
    except BaseException:
        stop_node(emulator)
        raise
    bridge = start_node("bridge", [hw], ["can.interface:=remote", f"can.channel:=ws://127.0.0.1:{port}/",
                                         *extra])
    return [bridge, emulator]


