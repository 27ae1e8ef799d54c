"""Pieces the nodes share: start-up and shutdown, QoS, parameter descriptors, diagnostics."""

from __future__ import annotations

import gc
import os
import signal
import struct
import sys
import threading

import rclpy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rclpy.clock import Clock, ClockType
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions

# High-rate state and command streams: the newest sample matters, older ones are useless.
# Best-effort subscribers match reliable and best-effort publishers alike.
STREAM_SUB = QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT,
                        history=HistoryPolicy.KEEP_LAST)
STREAM_PUB = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                        history=HistoryPolicy.KEEP_LAST)

STEADY = Clock(clock_type=ClockType.STEADY_TIME)

LEVEL = {"ok": DiagnosticStatus.OK, "warn": DiagnosticStatus.WARN, "error": DiagnosticStatus.ERROR}


def descriptor(doc: str, low: float | None = None, high: float | None = None,
               read_only: bool = False, constraints: str = "") -> ParameterDescriptor:
    d = ParameterDescriptor(description=doc, read_only=read_only, additional_constraints=constraints)
    if low is not None and high is not None:
        d.floating_point_range = [FloatingPointRange(from_value=float(low), to_value=float(high))]
    return d


def loop_values(summary: dict) -> dict:
    """A :class:`LoopStats` summary as diagnostics values: floats to 4 digits, counts whole."""
    return {k: f"{v:.4g}" if isinstance(v, float) else v for k, v in summary.items()}


def status(node, name: str, level: str, message: str, values: dict) -> DiagnosticStatus:
    return DiagnosticStatus(level=LEVEL[level], name=f"{node.get_name()}: {name}", message=message,
                            hardware_id="cfontsm_ros",
                            values=[KeyValue(key=k, value=str(v)) for k, v in values.items()])


def publish_diagnostics(node, publisher, statuses) -> None:
    msg = DiagnosticArray(status=list(statuses))
    msg.header.stamp = node.get_clock().now().to_msg()
    publisher.publish(msg)


EXECUTORS = ("single", "events")


LOOP_PARAMETERS = ("executor", "cpu_affinity", "middleware_priority", "thread_priority", "cpu_dma_latency")


def _loop_value(node, name: str):
    value = node.get_parameter(name).value
    return list(value) if name == "cpu_affinity" else value


def declare_loop_parameters(node, default: str = "events") -> None:
    """The loop's own parameters, read by :func:`run`: ``executor``, ``thread_priority``,
    ``middleware_priority``, ``cpu_affinity`` and ``cpu_dma_latency``."""
    node.declare_parameter("executor", default, descriptor(
        "rclpy executor: events (EventsExecutor, experimental in Jazzy) or single (SingleThreadedExecutor)",
        read_only=True, constraints=f"one of {list(EXECUTORS)}"))
    if node.get_parameter("executor").value not in EXECUTORS:
        raise ValueError(f"parameter 'executor' = {node.get_parameter('executor').value!r}: one of {list(EXECUTORS)}")
    for name, doc in (("thread_priority", "the thread running the callbacks"),
                      ("middleware_priority", "the process's other threads (DDS: receiving, sending)")):
        d = descriptor(f"SCHED_FIFO priority of {doc}, 0 = normal scheduling", read_only=True)
        d.integer_range = [IntegerRange(from_value=0, to_value=99, step=1)]
        node.declare_parameter(name, 0, d)
    every = list(range(os.cpu_count()))
    cpus = node.declare_parameter("cpu_affinity", every, descriptor(
        "CPUs every thread of the process runs on (default: all, as started)", read_only=True)).value
    if not cpus or not set(cpus) <= set(every):
        raise ValueError(f"parameter 'cpu_affinity' = {list(cpus)}: a non-empty subset of the CPUs {every}")
    d = descriptor("wake-up latency (µs) every CPU must keep while the process runs, asked of the "
                   "kernel's PM QoS (/dev/cpu_dma_latency, as cyclictest does; system-wide): 0 keeps "
                   "idle CPUs polling instead of halting; -1 = leave the system's setting", read_only=True)
    d.integer_range = [IntegerRange(from_value=-1, to_value=1_000_000, step=1)]
    node.declare_parameter("cpu_dma_latency", -1, d)


def _threads() -> list[int]:
    """Ids of this process's threads now."""
    return [int(t) for t in os.listdir("/proc/self/task")]


def _each_thread(tids, call) -> None:
    """``call(tid)`` for each thread id, skipping threads that ended meanwhile."""
    for tid in tids:
        try:
            call(tid)
        except ProcessLookupError:
            pass


def set_thread_priority(node, priority: int, threads=(0,), what: str = "executor thread",
                        name: str = "thread_priority") -> None:
    """Run ``threads`` (thread ids, 0 = the calling one: the executor's) under SCHED_FIFO at
    ``priority`` (1-99), as ros2_control's controller manager does for its loop; threads they
    start later inherit it. Not permitted (no CAP_SYS_NICE or rtprio limit): a warning, and
    normal priority."""
    if priority <= 0:
        return
    try:
        _each_thread(threads, lambda tid: os.sched_setscheduler(tid, os.SCHED_FIFO, os.sched_param(priority)))
    except OSError as exc:
        node.get_logger().warning(
            f"{name} {priority}: SCHED_FIFO refused ({exc.strerror}); running at normal priority. "
            "Allow it with an rtprio limit (limits.conf: '@realtime - rtprio 99') or CAP_SYS_NICE")
        return
    node.get_logger().info(f"{what} at SCHED_FIFO priority {priority}")


def set_middleware_priority(node, priority: int) -> None:
    """SCHED_FIFO at ``priority`` for every thread of the process but the calling one: the DDS
    threads that receive and send (and the drive emulator's), so a message's way to and from
    the executor does not wait on the normal scheduler either."""
    me = threading.get_native_id()
    others = [t for t in _threads() if t != me]
    set_thread_priority(node, priority, others, f"{len(others)} middleware threads", "middleware_priority")


def set_cpu_affinity(node, cpus) -> None:
    """Keep every thread of the process (executor, DDS) on ``cpus``; threads started later
    inherit it. A core of its own, with nothing else pinned there, keeps the loop's wake-ups
    prompt (ros2_control's controller manager has the same ``cpu_affinity``)."""
    cpus = set(cpus)
    if cpus == set(range(os.cpu_count())):
        return  # the default: as started (a taskset around the node stays in force)
    try:
        _each_thread(_threads(), lambda tid: os.sched_setaffinity(tid, cpus))
    except OSError as exc:  # EINVAL: none of them in this cgroup's cpuset
        node.get_logger().warning(f"cpu_affinity {sorted(cpus)} refused ({exc.strerror}); threads stay "
                                  f"on CPUs {sorted(os.sched_getaffinity(0))}")
        return
    node.get_logger().info(f"all threads on CPUs {sorted(cpus)}")


CPU_DMA_LATENCY = "/dev/cpu_dma_latency"


def hold_cpu_dma_latency(node, latency_us: int, path: str = CPU_DMA_LATENCY) -> int | None:
    """Ask the kernel to keep every CPU's wake-up latency at most ``latency_us`` µs for as long
    as the returned file descriptor stays open (the PM QoS interface: an s32 written to
    ``/dev/cpu_dma_latency``). With 0 an idle CPU polls instead of entering a sleep state, so
    the code a timer wakes runs without the wake-up's cost (on a VM a halted vCPU's, see the
    README), at the price of idle CPUs' power. Negative: not asked. Refused (no such file, no
    permission): a warning, and None."""
    if latency_us < 0:
        return None
    fd = None
    try:
        fd = os.open(path, os.O_WRONLY)
        os.write(fd, struct.pack("=i", latency_us))
    except OSError as exc:
        if fd is not None:
            os.close(fd)
        node.get_logger().warning(f"cpu_dma_latency {latency_us}: {path} refused it ({exc.strerror}); CPUs "
                                  "keep the system's idle states. It needs root or write access to the file")
        return None
    node.get_logger().info(f"CPU wake-up latency held at {latency_us} µs ({path}) while the node runs")
    return fd


def make_executor(kind: str, context=None):
    if kind == "events":
        from rclpy.experimental.events_executor import EventsExecutor
        # its constructor enables faulthandler on sys.stderr, which needs a file descriptor: under
        # a capture of sys.stderr (pytest's, a GUI's) give it the process's own
        stderr, sys.stderr = sys.stderr, sys.__stderr__
        try:
            return EventsExecutor(context=context)
        finally:
            sys.stderr = stderr
    from rclpy.executors import SingleThreadedExecutor
    return SingleThreadedExecutor(context=context)


def run(node_factory, args=None) -> int:
    """``main()`` of a node: rclpy parses ``--ros-args``; SIGINT and SIGTERM end the spin with
    the context still valid, so the node can send its last (safe) command, then exit 0.
    The signal handler only sets a flag that the loop reads between two ``spin_once``: an
    exception raised from it could land inside rclpy's message conversion and come out as
    some other error (e.g. a RuntimeError from pybind11, exit 1).
    A node that cannot start (bad parameters or parameter file) exits 1 with the reason on stderr.
    ``node_factory`` may return a list of nodes to spin in one process: one loop runs them all,
    with the last node's :data:`LOOP_PARAMETERS` (a warning names another's that differ), and
    they stop last first. Whatever fails once the nodes exist, each node's ``safe_stop`` runs."""
    name = getattr(node_factory, "__name__", "node")
    try:
        rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    except Exception as exc:  # e.g. a --params-file that is missing or not YAML
        print(f"{name}: cannot start: {exc}", file=sys.stderr)
        return 1

    stopping = []

    def stop(signum, frame):
        stopping.append(signum)

    signal.signal(signal.SIGINT, stop)
    signal.signal(signal.SIGTERM, stop)
    try:
        made = node_factory()
    except Exception as exc:  # parameter errors end up here: say which, exit non-zero
        print(f"{name}: cannot start: {exc}", file=sys.stderr)
        rclpy.try_shutdown()
        return 1
    nodes = made if isinstance(made, list) else [made]
    # Everything built so far lives until exit: move it out of the collector's sight, so a
    # full collection in the loop scans only what the loop made (tens of µs, not ~20 ms)
    gc.collect()
    gc.freeze()
    pm_qos = None
    try:
        # one loop for the process: the last node's settings (emulated_arm: the bridge's)
        main, loop = nodes[-1], {k: _loop_value(nodes[-1], k) for k in LOOP_PARAMETERS}
        for other in nodes[:-1]:
            if differ := [k for k in LOOP_PARAMETERS if _loop_value(other, k) != loop[k]]:
                other.get_logger().warning(f"{differ} are {main.get_name()}'s, {[loop[k] for k in differ]}: "
                                           "one loop runs the process's nodes")
        executor = make_executor(loop["executor"])
        set_cpu_affinity(main, loop["cpu_affinity"])
        set_middleware_priority(main, loop["middleware_priority"])
        set_thread_priority(main, loop["thread_priority"])
        pm_qos = hold_cpu_dma_latency(main, loop["cpu_dma_latency"])
        for node in nodes:
            executor.add_node(node)
        while not stopping:  # wakes at least every 0.1 s, so a signal is seen with no traffic at all
            executor.spin_once(timeout_sec=0.1)
    finally:
        for node in reversed(nodes):
            node.safe_stop()
            if getattr(node, "recording", None) is not None:
                node.recording.stop()
            node.destroy_node()
        rclpy.try_shutdown()
        if pm_qos is not None:
            os.close(pm_qos)  # the request ends with the file
    return 0
