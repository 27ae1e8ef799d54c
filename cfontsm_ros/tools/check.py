"""``cfontsm check``: whether this computer holds the configured control loop, in a few seconds.

A stand-in for the stack runs at the configured ``rate_hz``: this process runs a steady timer
(the nodes' executor) whose callback runs the configured control law, as the controller's
tick does, and publishes a JointState that a second process sends straight back. It measures
the timer's rate and period, the law's compute per tick and the round trip, then judges them
(:mod:`cfontsm_ros.runtime.capacity`): whether the rate and ``state_timeout`` fit, and if not,
the highest rate that does and the timeouts to give the nodes. With ``--can``, a third process
is the CAN stack's own: ``emulated_arm`` (bridge and drive emulator, as the demo starts it) at
that rate, enabled and commanded by the stand-in at zero torque, and the bridge's cycle rate is
judged too, from its diagnostics. Exits 0 when the configuration fits, 1 when it does not.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
import threading
import time

import numpy as np

from ..config import config_dir, controller_gains, load_parameters
from ..control import make_controller
from ..control.trajectory import Sinusoids
from ..runtime.capacity import Probe, candidate_rates, judge
from ..runtime.commanders import CALL_AGAIN
from .processes import check_alive, ros_env, stall_args, start_node, stop_node

PING, PONG = "cfontsm_check/ping", "cfontsm_check/pong"
NODE = "cfontsm_check"  # the stand-in's node: with --can, the bridge's commander and operator


def _echo() -> None:
    """The second process: every ping back as a pong, until stdin closes."""
    import rclpy
    from rclpy.node import Node
    from rclpy.signals import SignalHandlerOptions
    from sensor_msgs.msg import JointState

    from ..nodes.common import STREAM_PUB, STREAM_SUB, make_executor

    rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
    node = Node("cfontsm_check_echo")
    pub = node.create_publisher(JointState, PONG, STREAM_PUB)
    node.create_subscription(JointState, PING, pub.publish, STREAM_SUB)
    ex = make_executor("events")
    ex.add_node(node)
    done = threading.Event()
    threading.Thread(target=lambda: (sys.stdin.read(), done.set()), daemon=True).start()
    print("ready", flush=True)
    while not done.is_set():
        ex.spin_once(timeout_sec=0.1)
    node.destroy_node()
    rclpy.try_shutdown()


def probe(rate_hz: float, seconds: float, kind: str = "cfontsm", settle: float = 1.0, can: str = "") -> Probe:
    """Run the stand-in at ``rate_hz`` for ``seconds`` (after ``settle`` s of discovery); with
    ``can`` (mit, cia402), ``emulated_arm`` of that protocol at that rate beside it, enabled and
    commanded at zero torque by the stand-in's tick, as the controller commands it."""
    import rclpy
    from rclpy.context import Context
    from rclpy.node import Node
    from sensor_msgs.msg import JointState

    from ..nodes.common import STEADY, STREAM_PUB, STREAM_SUB, make_executor

    env = ros_env()
    echo = subprocess.Popen([sys.executable, "-m", "cfontsm_ros.tools.check", "--echo"], env=env,
                            stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    # stalls are not this check's subject (its rate and the round trip are): 1 s allowed
    arm = start_node("emulated_arm", [config_dir() / f"hardware_{can}.yaml"], [
        *stall_args(1.0), f"bridge:rate_hz:={float(rate_hz)}", f"bridge:commanders:=[/{NODE}]",
        f"bridge:operators:=[/{NODE}]"]) if can else None
    ctx = Context()
    try:
        rclpy.init(context=ctx)
        echo.stdout.readline()  # "ready": the child has its node
        node = Node(NODE, context=ctx)
        pub = node.create_publisher(JointState, PING, STREAM_PUB)
        bridge = _BridgeWatch(node, arm) if arm else None
        sent, back = {}, {}
        node.create_subscription(JointState, PONG, lambda m: back.setdefault(m.header.frame_id, time.perf_counter()),
                                 STREAM_SUB)
        ctrl = make_controller(kind, controller_gains(kind, rate_hz=rate_hz), 2, 1.0 / rate_hz)
        ref = Sinusoids([{"amplitude": [0.5, 0.4], "frequency_hz": [0.25, 0.4]}], [-1.0, 0.3])
        msg = JointState(name=["joint1", "joint2"])
        ticks, compute = [], []
        measuring = [False]
        pc = time.perf_counter

        def tick():
            a = pc()
            t = a - t0
            q_d, dq_d, ddq_d = ref.at(t)
            q = [x - 1e-3 * math.sin(7.0 * t) for x in q_d]  # near the reference, as while tracking
            ctrl.update_list(t, q, q_d, dq_d, ddq_d)
            b = pc()
            msg.position = q
            msg.header.frame_id = str(len(ticks))
            if measuring[0]:
                sent[msg.header.frame_id] = pc()
            pub.publish(msg)
            if bridge:
                bridge.command(node.get_clock().now().to_msg())
            ctrl.advance()
            if measuring[0]:
                ticks.append(a)
                compute.append(b - a)

        t0 = pc()
        node.create_timer(1.0 / rate_hz, tick, clock=STEADY)
        ex = make_executor("events", ctx)
        ex.add_node(node)
        end = pc() + settle
        while pc() < end or not pub.get_subscription_count():
            ex.spin_once(timeout_sec=0.05)
            if pc() > end + 10.0:
                raise RuntimeError("the echo process did not subscribe within 10 s")
        if bridge:
            bridge.enable(ex)
        measuring[0] = True
        if bridge:
            bridge.measuring = True
        end = pc() + seconds
        while pc() < end:
            ex.spin_once(timeout_sec=0.05)
        measuring[0] = False
        if bridge:  # until its first diagnostics after the window (once a second)
            bridge.close_window(ex)
        drain = pc() + 0.2
        while pc() < drain:
            ex.spin_once(timeout_sec=0.02)
        node.destroy_node()
    finally:
        rclpy.try_shutdown(context=ctx)
        if arm is not None:
            stop_node(arm)
        try:
            echo.communicate(timeout=15)  # closes its stdin: it stops
        except subprocess.TimeoutExpired:
            echo.kill()
            echo.communicate()
    period = np.diff(np.array(ticks))
    rtt = np.array([back[k] - s for k, s in sent.items() if k in back])
    if len(period) < 10 or len(rtt) < 10:
        raise RuntimeError(f"too few ticks ({len(period)}) or round trips ({len(rtt)}) measured")
    us, ms = 1e6, 1e3
    return Probe(rate_hz, float(1.0 / period.mean()), float(np.percentile(period, 99) * ms),
                 float(period.max() * ms), float(np.percentile(compute, 50) * us),
                 float(np.percentile(compute, 99) * us), float(np.percentile(rtt, 50) * ms),
                 float(np.percentile(rtt, 99) * ms), float(rtt.max() * ms), len(sent) - len(rtt), len(sent),
                 bridge.figures() if bridge else {})


class _BridgeWatch:
    """The stand-in's side of ``emulated_arm``: its bridge enabled, commanded at zero torque each
    tick, and its ``bridge: bus`` diagnostics kept (those of the measuring window)."""

    def __init__(self, node, arm):
        from diagnostic_msgs.msg import DiagnosticArray
        from sensor_msgs.msg import JointState
        from std_srvs.srv import SetBool

        from ..nodes.common import STREAM_PUB, STREAM_SUB

        self.node, self.arm, self.measuring = node, arm, False
        self.states = 0
        self.seen: list = []        # (stamp s, values) of the window's diagnostics
        self.last: dict = {}
        self.refused = ""
        self._cmd = JointState(name=["joint1", "joint2"], effort=[0.0, 0.0])
        self._pub = node.create_publisher(JointState, "motor_torque_cmd", STREAM_PUB)
        self._enable = node.create_client(SetBool, "bridge/enable")
        self._request = SetBool.Request(data=True)
        node.create_subscription(JointState, "joint_states", self._on_state, STREAM_SUB)
        node.create_subscription(DiagnosticArray, "/diagnostics", self._on_diag, 10)

    def _on_state(self, msg) -> None:
        self.states += 1

    def _on_diag(self, msg) -> None:
        for st in msg.status:
            if st.name == "bridge: bus":
                self.last = {kv.key: kv.value for kv in st.values}
                if self.measuring:
                    self.seen.append((msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec, self.last))

    def command(self, stamp) -> None:
        self._cmd.header.stamp = stamp
        self._pub.publish(self._cmd)

    def _spin(self, ex, seconds: float, until) -> bool:
        end = time.perf_counter() + seconds
        while time.perf_counter() < end:
            check_alive(["emulated_arm"], [self.arm])
            ex.spin_once(timeout_sec=0.05)
            if until():
                return True
        return False

    def enable(self, ex, timeout: float = 30.0) -> None:
        """Once its joint states come, ``bridge/enable``; a refusal is kept as its mode."""
        if not self._spin(ex, timeout, lambda: self.states > 10):
            raise RuntimeError(f"no joint_states from emulated_arm within {timeout:g} s")
        end = time.perf_counter() + timeout
        while True:
            fut = self._enable.call_async(self._request)
            self._spin(ex, 5.0, fut.done)
            res = fut.result()
            if res is None:
                self._enable.remove_pending_request(fut)
            self.refused = "no answer to bridge/enable" if res is None else "" if res.success else res.message
            if not self.refused.endswith(CALL_AGAIN) or time.perf_counter() > end:
                return
            self._spin(ex, 0.2, lambda: False)

    def close_window(self, ex) -> None:
        n = len(self.seen)
        self._spin(ex, 1.5, lambda: len(self.seen) > n)
        self.measuring = False

    def figures(self) -> dict:
        """Rate (Hz: its cycles over the window, between its first and last diagnostics there),
        cycle time p50 / p99 (µs) and longest gap (ms, its last 10000 cycles), and its mode."""
        d = self.last
        if not d:
            return {"bridge_mode": "no diagnostics from emulated_arm"}
        mode = d["mode"] + (f" ({d['cause']})" if d.get("cause") else "")
        mode = f"not enabled ({self.refused})" if self.refused else mode
        (t0, first), (t1, newest) = (self.seen[0], self.seen[-1]) if self.seen else ((0.0, d), (0.0, d))
        rate = (float(newest["ticks"]) - float(first["ticks"])) / (t1 - t0) if t1 - t0 > 0.5 else float(d["rate_hz"])
        return {"bridge_rate_hz": rate, "bridge_cycle_p50_us": float(d["compute_p50_us"]),
                "bridge_cycle_p99_us": float(d["compute_p99_us"]), "bridge_gap_max_ms": float(d["period_max_ms"]),
                "bridge_mode": mode}


def check(rate_hz: float, state_timeout: float, kind: str, seconds: float = 3.0, can: str = "") -> dict:
    """Probe the configured rate, then lower ones until one fits; the verdicts as a dict."""
    out = {"configured": {"rate_hz": rate_hz, "state_timeout": state_timeout, "controller_type": kind},
           "probes": []}
    recommended = None
    for rate in candidate_rates(rate_hz):
        p = probe(rate, seconds, kind, can=can)
        v = judge(p)
        out["probes"].append({"probe": p.__dict__, "fits": v.rate_fits, "why": v.why,
                              "oldest_state_s": v.oldest_state_s, "recommended_timeout_s": v.recommended_timeout_s})
        if v.rate_fits:
            recommended = (rate, v)
            break
    first = out["probes"][0]
    out["fits"] = bool(first["fits"] and state_timeout > first["oldest_state_s"])
    if recommended:
        rate, v = recommended
        out["recommended"] = {"rate_hz": rate, "state_timeout": v.recommended_timeout_s}
    else:
        out["recommended"] = None
    return out


def report(result: dict) -> str:
    c = result["configured"]
    lines = [f"cfontsm check: controller {c['controller_type']} at {c['rate_hz']:g} Hz, state_timeout "
             f"{c['state_timeout']:g} s"]
    for entry in result["probes"]:
        p = entry["probe"]
        lines += [f"  {p['rate_hz']:g} Hz, timer + law + JointState round trip to a second process:",
                  f"    timer {p['achieved_hz']:.1f} Hz ({p['achieved_hz'] / p['rate_hz']:.1%}), period p99 "
                  f"{p['period_p99_ms']:.2f} ms, max {p['period_max_ms']:.1f} ms",
                  f"    law compute per tick p50 / p99 {p['compute_p50_us']:.0f} / {p['compute_p99_us']:.0f} µs",
                  f"    round trip p50 / p99 / max {p['rtt_p50_ms']:.2f} / {p['rtt_p99_ms']:.2f} / "
                  f"{p['rtt_max_ms']:.1f} ms, {p['lost']} of {p['sent']} not back"]
        if p["extra"]:
            e = p["extra"]
            lines.append(f"    bridge (second process) {e.get('bridge_rate_hz', 0):.1f} Hz, cycle p50 / p99 "
                         f"{e.get('bridge_cycle_p50_us', 0):.0f} / {e.get('bridge_cycle_p99_us', 0):.0f} µs, longest gap "
                         f"{e.get('bridge_gap_max_ms', 0):.1f} ms, at zero torque: ended {e['bridge_mode']}")
        lines.append(f"    {'fits' if entry['fits'] else 'does not fit: ' + '; '.join(entry['why'])}; a joint state "
                     f"is up to {entry['oldest_state_s'] * 1e3:.1f} ms old at a tick here")
    first = result["probes"][0]
    timeout_ok = c["state_timeout"] > first["oldest_state_s"]
    lines.append(f"  state_timeout {c['state_timeout']:g} s: {'fits' if timeout_ok else 'too short'} at "
                 f"{c['rate_hz']:g} Hz (a state up to {first['oldest_state_s'] * 1e3:.1f} ms old)")
    r = result["recommended"]
    if r is None:
        lines.append(f"  no rate down to {result['probes'][-1]['probe']['rate_hz']:g} Hz fits this computer now")
    else:
        lines.append(f"  recommended: rate_hz {r['rate_hz']:g}, state_timeout {r['state_timeout']:g} (and the plant's "
                     f"or bridge's command_timeout and feedback_timeout the same)")
    lines.append("  verdict: " + ("the configuration fits" if result["fits"] else "the configuration does NOT fit"))
    return "\n".join(lines)


def configured(params=()) -> tuple[float, float, str]:
    """``(rate_hz, state_timeout, controller_type)`` of config/controller.yaml with ``params``
    files on top."""
    values = load_parameters(config_dir() / "controller.yaml", "controller")
    for f in params:
        values.update(load_parameters(f, "controller"))
    return float(values.get("rate_hz", 1000.0)), float(values.get("state_timeout", 0.02)), \
        values.get("controller_type", "cfontsm")


def auto_rate(controller_params, controller_type, state_timeout: float, emulate) -> tuple[float, float]:
    """The rate ``--rate auto`` runs the demo or the experiment at: the highest that
    :func:`check` finds this computer holds now (2 s per rate tried), and a state timeout no
    shorter than it recommends there."""
    rate, _, kind = configured(controller_params)
    result = check(rate, state_timeout, controller_type or kind, seconds=2.0, can=emulate or "")
    r = result["recommended"]
    if r is None:
        rate = result["probes"][-1]["probe"]["rate_hz"]
        print(f"cfontsm check: no rate holds on this computer now; running at {rate:g} Hz all the same",
              file=sys.stderr)
        return rate, state_timeout
    tried = ", ".join(f"{e['probe']['rate_hz']:g} Hz {'fits' if e['fits'] else 'does not fit'}" for e in result["probes"])
    print(f"cfontsm check: {tried}; running at {r['rate_hz']:g} Hz", file=sys.stderr)
    return r["rate_hz"], max(state_timeout, r["state_timeout"])


def run(args) -> int:
    rate, timeout, kind = configured(args.params)
    rate = args.rate or rate
    timeout = args.state_timeout or timeout
    result = check(rate, timeout, args.controller or kind, args.seconds, args.can or "")
    print(report(result))
    if args.json:
        with open(args.json, "w") as f:
            json.dump(result, f, indent=2)
    return 0 if result["fits"] else 1


if __name__ == "__main__":
    if sys.argv[1:2] == ["--echo"]:
        _echo()
