"""``cfontsm demo``: sim_plant and controller as two processes on loopback, measured from
the topics: RMSE per joint, loop statistics, a plot and optionally a JSON summary."""

from __future__ import annotations

import contextlib
import json
import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from .config import config_dir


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


def drive_timeout_ms(state_timeout: float) -> int:
    """The emulated drives' watchdog for a stack given ``state_timeout`` s against stalls:
    twice that (at least 100 ms), so a stall trips the bridge's own checks first."""
    return max(100, round(2000 * state_timeout))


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


_STOP: list = []  # signals seen under stop_on_signals()


@contextlib.contextmanager
def stop_on_signals():
    """SIGINT and SIGTERM only note the signal; :meth:`Recorder.spin_for` then raises
    KeyboardInterrupt in plain Python (a raise from the handler itself could land inside rclpy
    and come out as another error). A second signal changes nothing, so clean-up goes on."""
    old = {s: signal.signal(s, lambda signum, frame: _STOP.append(signum)) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for s, handler in old.items():
            signal.signal(s, handler)
        _STOP.clear()


class Recorder:
    """A node that records the demo's topics (stamps in s) and talks to the controller."""

    def __init__(self, record: bool = True):
        import rclpy
        from diagnostic_msgs.msg import DiagnosticArray
        from rclpy.node import Node
        from rclpy.signals import SignalHandlerOptions
        from sensor_msgs.msg import JointState
        from std_srvs.srv import SetBool

        from .nodes.common import STREAM_SUB

        rclpy.init(signal_handler_options=SignalHandlerOptions.NO)  # signals: see stop_on_signals
        self.rclpy = rclpy
        self.node = Node("cfontsm_demo")
        self.data = {"joint_states": [], "motor_torque_cmd": [], "reference": []}
        self.diagnostics = {}

        self.raw = {k: [] for k in self.data}
        self.applied = None

        def keep(topic):
            def cb(raw: bytes):  # serialized: deserialising 3 kHz of messages costs a core
                self.raw[topic].append((time.monotonic(), raw))
            return cb

        if record:  # the 1 kHz topics; without them only diagnostics are read
            for topic in ("joint_states", "motor_torque_cmd", "controller/reference"):
                self.node.create_subscription(JointState, topic, keep(topic.split("/")[-1]), STREAM_SUB,
                                              raw=True)
        self.JointState = JointState
        self.node.create_subscription(DiagnosticArray, "/diagnostics", self._on_diag, 10)
        self._clients = {}
        self.SetBool = SetBool

    def decode(self) -> dict:
        """Turn what arrived since the last call into ``data[topic]``: (stamp s, receipt s, values)."""
        from rclpy.serialization import deserialize_message

        field = {"joint_states": "position", "motor_torque_cmd": "effort", "reference": "position"}
        for topic, raws in self.raw.items():
            for t_rx, raw in raws:
                m = deserialize_message(raw, self.JointState)
                st = m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec
                self.data[topic].append((st, t_rx, list(getattr(m, field[topic]))))
                if topic == "joint_states":
                    self.applied = list(m.effort)  # the newest torque the plant applied
            raws.clear()
        return self.data

    def _on_diag(self, msg):
        for s in msg.status:
            self.diagnostics[s.name] = {"level": int.from_bytes(s.level, "little") if isinstance(s.level, bytes) else int(s.level),
                                        "message": s.message, **{kv.key: kv.value for kv in s.values}}

    def spin_for(self, seconds: float, until=None) -> bool:
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            if _STOP:
                raise KeyboardInterrupt
            self.rclpy.spin_once(self.node, timeout_sec=0.05)
            if until is not None and until():
                return True
        return until is None

    def call(self, service: str, srv_type, request, timeout: float = 30.0) -> tuple[bool, str]:
        """Call a service whose response has success and message (SetBool, Trigger)."""
        client = self._clients.get(service)
        if client is None:
            client = self._clients[service] = self.node.create_client(srv_type, service)
        if not client.wait_for_service(timeout_sec=timeout):
            return False, f"{service} not available"
        fut = client.call_async(request)
        self.spin_for(timeout, until=fut.done)
        res = fut.result()
        return (res.success, res.message) if res else (False, "no answer")

    def enable(self, on: bool = True, timeout: float = 30.0, node: str = "controller") -> tuple[bool, str]:
        return self.call(f"{node}/enable", self.SetBool, self.SetBool.Request(data=on), timeout)

    def close(self):
        self.node.destroy_node()
        self.rclpy.try_shutdown()


def analyse(data: dict, t_from: float) -> dict:
    """RMSE and rates from recorded topics; errors taken at the reference stamps, from
    t_from seconds after the first reference on."""
    ref = data["reference"]
    js = data["joint_states"]
    cmd = data["motor_torque_cmd"]
    if len(ref) < 10 or len(js) < 10:
        raise RuntimeError(f"too little data: {len(ref)} references, {len(js)} joint states")
    t_r = np.array([r[0] for r in ref])
    q_d = np.array([r[2] for r in ref])
    t_j = np.array([r[0] for r in js])
    q = np.array([r[2] for r in js])
    order = np.argsort(t_j)
    t_j, q = t_j[order], q[order]
    sel = t_r >= t_r[0] + t_from
    q_at = np.column_stack([np.interp(t_r, t_j, q[:, i]) for i in range(q.shape[1])])
    e = (q_d - q_at)[sel]
    if not len(e):
        raise RuntimeError(f"no reference after the first {t_from:g} s: the controller stopped running"
                           f" ({len(ref)} references over {t_r[-1] - t_r[0]:.2f} s)")
    t_c = np.array([c[1] for c in cmd])
    span = t_c[-1] - t_c[0] if len(t_c) > 1 else np.nan
    t_js = np.array([r[1] for r in js])
    return {
        "rmse": np.sqrt(np.mean(e**2, axis=0)).tolist(),
        "max_abs_error": np.max(np.abs(e), axis=0).tolist(),
        "command_rate_hz": float((len(t_c) - 1) / span),
        "joint_state_rate_hz": float((len(t_js) - 1) / (t_js[-1] - t_js[0])),
        "samples": int(sel.sum()),
        "t": (t_r - t_r[0]).tolist(), "q_d": q_d.tolist(), "q": q_at.tolist(),
        "tau": np.column_stack([np.interp(t_r, np.array([c[0] for c in cmd]), np.array([c[2][i] for c in cmd]))
                                for i in range(q.shape[1])]).tolist(),
    }


def plot_analysis(res: dict, out_dir, title: str) -> list:
    """The offline comparison's tracking, error and torque plots from :func:`analyse`'s result."""
    from .plots import plot_runs
    from .sim import Run
    t = np.array(res["t"])
    run = Run(t, np.array(res["q"]), np.array(res["q_d"]), np.array(res["tau"]),
              np.zeros((len(t), 2)), np.zeros((len(t), 2), bool), False)
    return plot_runs(Path(out_dir), title, {"controller": run})


PLANT_STATUS = {"sim": "sim_plant: plant", "can": "bridge: bus"}  # what takes the commands, per stack


def wait_heard(rec: Recorder, status: str, timeout: float = 30.0, check=lambda: None) -> None:
    """Wait until the diagnostics ``status`` of what takes the commands (``sim_plant: plant``,
    ``bridge: bus``) says they arrive fresh. Enabled before then, the controller runs its law
    against an arm that does not get its torque: the reference blends in, the arm stays, and
    the following error faults it (the commands were heard 0.7-2.9 s after the joint states)."""
    rec.diagnostics.pop(status, None)  # an earlier process's word does not count
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        check()
        if rec.spin_for(1.0, until=lambda: rec.diagnostics.get(status, {}).get("command") == "fresh"):
            return
    raise RuntimeError(f"{status}: the controller's commands not heard within {timeout:g} s "
                       f"({rec.diagnostics.get(status, {}).get('command', 'no diagnostics')})")


def enable_nodes(rec: Recorder, nodes, tries: int = 20, check=lambda: None, heard_by: str | None = None) -> None:
    """Call ``<node>/enable`` for each node in order, retrying: a node may not have matched
    its inputs yet. ``check`` runs before each try (raise to give up). With ``heard_by``, the
    controller is enabled only once that status says its commands arrive (:func:`wait_heard`)."""
    for node in nodes:
        if node == "controller" and heard_by:
            wait_heard(rec, heard_by, check=check)
        for _ in range(tries):
            check()
            ok, why = rec.enable(True, node=node, timeout=5.0)
            if ok:
                break
            rec.spin_for(0.5)
        else:
            raise RuntimeError(f"{node} did not enable: {why}")


def _check_alive(names, procs) -> None:
    dead = [f"{n} exited with {p.returncode}: {p.stdout.read().strip()[-500:] if p.stdout else ''}"
            for n, p in zip(names, procs) if p.poll() is not None]
    if dead:
        raise RuntimeError("; ".join(dead))


def demo(duration: float = 20.0, json_path=None, plot_dir="demo_out", controller_params=(),
         controller_type: str | None = None, state_timeout: float = 0.05, emulate: str | None = None,
         feedback: str = "link", arm_params=(), rate_hz: float | None = None, record=None) -> dict:
    """Run controller + sim_plant, or with ``emulate`` (mit | cia402) controller +
    emulated_arm (bridge + drive_emulator on a virtual CAN bus), and measure them from the
    topics. ``feedback``: what the emulated drives' encoders see (link or motor); ``rate_hz``
    overrides the controller's and the bridge's rate; ``record``: a bag directory for the run's
    topics (the ``recorder`` node)."""
    ros_env()
    cfg = config_dir()
    if emulate:
        # the same allowance for a stalled process as the controller's state_timeout
        arm = [f"feedback:={feedback}", f"bridge:feedback_timeout:={state_timeout}",
               f"bridge:command_timeout:={state_timeout}", f"drive_timeout_ms:={drive_timeout_ms(state_timeout)}"]
        arm += [f"bridge:rate_hz:={float(rate_hz)}"] if rate_hz else []
        procs, names = [start_node("emulated_arm", [cfg / f"hardware_{emulate}.yaml", *arm_params], arm)], ["emulated_arm"]
    else:  # the same allowance for a stalled controller as for a stalled plant
        procs, names = [start_node("sim_plant", [cfg / "sim_plant.yaml"], [f"command_timeout:={state_timeout}"])], \
            ["sim_plant"]
    extra = [f"state_timeout:={state_timeout}"] + ([f"rate_hz:={float(rate_hz)}"] if rate_hz else [])
    if controller_type:
        extra.append(f"controller_type:={controller_type}")
    procs.insert(0, start_node("controller", [cfg / "controller.yaml", *controller_params], extra))
    names.insert(0, "controller")
    if record:  # stopped last, so it keeps the nodes' last messages
        topics = ["joint_states", "motor_torque_cmd", "controller/reference", "controller/state", "/diagnostics"]
        procs.append(start_node("recorder", extra=[f"path:={Path(record).resolve()}",
                                                   f"topics:=[{','.join(topics)}]"]))
        names.append("recorder")
    rec = None
    try:
        rec = Recorder()
        if not rec.spin_for(30.0, until=lambda: len(rec.raw["joint_states"]) > 50):
            _check_alive(names, procs)
            raise RuntimeError(f"no joint_states from {names[1]} within 30 s")
        enable_nodes(rec, ["bridge", "controller"] if emulate else ["controller"],
                     check=lambda: _check_alive(names, procs), heard_by=PLANT_STATUS["can" if emulate else "sim"])
        rec.decode()
        for v in rec.data.values():
            v.clear()
        print(f"running for {duration:g} s (domain {os.environ['ROS_DOMAIN_ID']}, loopback only)",
              file=sys.stderr)
        for k in range(int(duration)):
            rec.spin_for(1.0)
            print(f"  {k + 1} / {duration:g} s", file=sys.stderr, flush=True)
        rec.spin_for(duration - int(duration))
        rec.spin_for(1.5, until=lambda: "controller: loop" in rec.diagnostics)
        diag = dict(rec.diagnostics.get("controller: loop", {}))
        plant_diag = dict(rec.diagnostics.get(PLANT_STATUS["can" if emulate else "sim"], {}))
    finally:
        codes = {name: stop_node(p) for name, p in zip(names, procs)}
        if rec is not None:
            rec.close()
    failures = [f"controller ended in mode {diag.get('mode')}: {diag.get('cause')}"] if diag.get("mode") != "running" else []
    if emulate and plant_diag.get("mode") != "running":
        failures.append(f"bridge ended in mode {plant_diag.get('mode')}: {plant_diag.get('cause')}")
    failures += [f"{name} exited with {code}" for name, code in codes.items() if code != 0]
    for line in failures:
        print(f"FAILED: {line}", file=sys.stderr)
    summary = dict(ok=not failures, failures=failures, duration_s=duration, controller_diagnostics=diag,
                   exit_codes=codes, **{("bridge" if emulate else "sim_plant") + "_diagnostics": plant_diag})
    t_from = min(duration / 2, 5.0)
    try:
        res = analyse(rec.decode(), t_from)
    except RuntimeError as exc:
        if not failures:
            raise
        print(f"FAILED: nothing to measure: {exc}", file=sys.stderr)
        res = None
    if res is not None:
        summary.update({k: res[k] for k in ("rmse", "max_abs_error", "command_rate_hz", "joint_state_rate_hz",
                                            "samples")})
        window = f"after the first {t_from:g} s" + (f"; {res['samples']} samples, up to the failure" if failures else "")
        print(f"RMSE per joint: {[f'{1e3 * x:.3f} mrad' for x in res['rmse']]}; max |e| "
              f"{[f'{1e3 * x:.3f} mrad' for x in res['max_abs_error']]} ({window})")
        print(f"motor_torque_cmd {res['command_rate_hz']:.1f} Hz, joint_states {res['joint_state_rate_hz']:.1f} Hz")
    print(f"controller: {diag.get('rate_hz', '?')} Hz, period p99 {diag.get('period_p99_ms', '?')} ms,"
          f" compute p99 {diag.get('compute_p99_us', '?')} µs, overruns (ticks over a period) {diag.get('overruns', '?')},"
          f" mode {diag.get('mode', '?')}; exit codes {codes}")
    if plot_dir and res is not None:
        title = f"controller + bridge + {emulate} drive emulator" if emulate else "controller + sim_plant"
        summary["plots"] = [str(p) for p in plot_analysis(res, plot_dir, f"demo: {title} over ROS 2")]
        print(f"plots: {', '.join(summary['plots'])}")
    if json_path:
        Path(json_path).write_text(json.dumps(summary, indent=2))
    return summary
