"""The bridge's safety logic between joint torque commands and drives; no ROS here.

Joint side in, motor side out: :meth:`Bridge.cycle` takes every feedback frame that arrived,
checks the drives, the bus and the joint limits, and sends one cycle of motor torques, zero
unless the bridge is running and the command is fresh. Faults latch: zero torque, drives
disabled, until :meth:`reset_fault` and :meth:`enable`. Where the drives' encoders see the
motors (an ``estimator`` given), the link angle is estimated from the motor angle and torque
(:class:`~cfontsm_ros.control.link_estimate.LinkEstimator`), and the limits are checked on what
was measured, the motor side; where the drives read a link encoder too (``feedback: both``),
the link angle is that encoder's and the motor's is kept beside it. Times: ``now`` is
time.monotonic() (s), but command stamps are checked against the caller's system clock (the
ROS clock without use_sim_time) and how long ago the command arrived.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..runtime.checks import JointMap, Mode
from .drives import Drives
from .transmission import Transmission


@dataclass
class JointSample:
    """Newest feedback on the joint side: rad, rad/s, N m; ``stamp`` is the bus timestamp (s).
    ``th`` and ``dth``: the motor angle and velocity measured (over the ratio) where the link's
    ``q``, ``dq`` are estimated from them (``estimated``) or read from a link encoder, else None."""
    q: np.ndarray
    dq: np.ndarray
    tau: np.ndarray
    stamp: float
    th: np.ndarray | None = None
    dth: np.ndarray | None = None
    estimated: bool = False

    @property
    def measured(self) -> tuple[np.ndarray, np.ndarray]:
        """The angles and velocities the encoders measured (rad, rad/s, joint side): the link's
        unless it was estimated from the motor's."""
        return (self.th, self.dth) if self.estimated else (self.q, self.dq)


class Bridge:
    def __init__(self, drives: Drives, joints, transmission: Transmission, torque_limit,
                 velocity_limit, position_lower, position_upper, command_timeout: float = 0.02,
                 feedback_timeout: float = 0.02, enable_timeout: float = 1.0, drive_timeout: float = 0.0,
                 clock_skew: float = 0.005, estimator=None):
        """Limits are joint side, one per joint: N m, rad/s, rad. ``drive_timeout``: the drives'
        own timeout on commands (s, 0: none); a cycle later than it is a fault too.
        ``clock_skew``: how far (s) a command's stamp may lie in the future of this host's clock.
        ``estimator``: the drives measure the motor angles only; ``estimator.update(stamp, th, tau, dth)``
        gives the link's ``(q, dq)`` (lists, joint side) each cycle: ``stamp`` the newest
        feedback's bus time, ``tau`` the torque the drives reported the cycle before (what acted since)."""
        self.drives, self.tr = drives, transmission
        self.jmap = JointMap(joints)
        n = len(self.jmap.joints)
        self.torque_limit = np.asarray(torque_limit, float)
        self.velocity_limit = np.asarray(velocity_limit, float)
        self.lower, self.upper = np.asarray(position_lower, float), np.asarray(position_upper, float)
        for name, v in (("torque_limit", self.torque_limit), ("velocity_limit", self.velocity_limit),
                        ("position_lower", self.lower), ("position_upper", self.upper)):
            if v.shape != (n,) or not np.isfinite(v).all():
                raise ValueError(f"{name} = {v.tolist()}: needs {n} finite values")
        if (self.torque_limit <= 0).any() or (self.velocity_limit <= 0).any():
            raise ValueError("torque_limit and velocity_limit must be > 0")
        if (self.lower >= self.upper).any():
            raise ValueError(f"position limits: lower {self.lower.tolist()} must be below upper {self.upper.tolist()}")
        if len(drives.ids) != n or len(transmission.ratio) != n:
            raise ValueError(f"{n} joints need {n} drives and transmissions, got {len(drives.ids)}")
        drives.check_limits(transmission, self.torque_limit, self.velocity_limit, self.lower, self.upper)
        self.command_timeout, self.feedback_timeout, self.enable_timeout = command_timeout, feedback_timeout, enable_timeout
        self.clock_skew = clock_skew
        self.estimator = estimator
        self._tau_before = [0.0] * len(joints)  # N m, joint side: the drives' last report
        # the longest cycle gap while running, and what a longer one means
        self._late = (feedback_timeout, f"drives unwatched for over the feedback timeout ({feedback_timeout * 1e3:.0f} ms)")
        if 0 < drive_timeout < feedback_timeout:
            self._late = (drive_timeout, f"over the drives' own timeout ({drive_timeout * 1e3:.0f} ms), they removed torque")
        self.mode, self.cause = Mode.DISABLED, ""
        self.command_issue = "no command yet"   # why the last cycle sent zero (not a fault)
        self.zero_cycles = self.saturated_cycles = 0
        self.saturated = np.zeros(n, bool)
        self.last_torque = np.zeros(n)          # N m, motor side, as last sent
        self.missed = np.zeros(n, dtype=np.int64)  # cycles in which a drive sent no new feedback
        self._frames = np.zeros(n, dtype=np.int64)
        self._started: float | None = None   # first cycle: feedback ages count from there
        self._last_cycle: float | None = None
        self._gap = 0.0                          # s since the cycle before
        self._enabled_at = math.inf
        self.sample = JointSample(np.zeros(n), np.zeros(n), np.zeros(n), math.nan)
        self._deflection = (np.full(n, -math.inf), np.zeros(n))  # bus time (s), th - q (rad) of the sample before
        self._deflection_dot = np.zeros(n)

    def start(self) -> None:
        """Configure the drives (blocking); raises with the reason if they do not answer."""
        self.drives.start()

    # -- commands ---------------------------------------------------------------------------
    def check_command(self, names, effort, stamp: float, now: float, received_age: float):
        """Joint torques (N m) from a command message, or None with the reason in
        ``command_issue``: stale (stamped, or received, longer than command_timeout ago), from
        the future, inconsistent, unknown or missing joints, non-finite. ``stamp`` and ``now``
        are the commander's and the caller's (system) clock, s; ``received_age``: s since the
        message arrived, by a steady clock (a system clock stepped back cannot make it young)."""
        try:
            if len(effort) != len(names):
                raise ValueError(f"command has {len(names)} names but {len(effort)} efforts")
            unknown = [j for j in names if j not in self.jmap.joints]
            if unknown:
                raise ValueError(f"command names unknown joint(s) {unknown}")
            if not received_age <= self.command_timeout:
                raise ValueError(f"command is stale: received {received_age * 1e3:.1f} ms ago "
                                 f"(limit {self.command_timeout * 1e3:.0f} ms)")
            age = now - stamp
            if not math.isfinite(age) or age > self.command_timeout:
                raise ValueError(f"command is stale: {age * 1e3:.1f} ms old (limit {self.command_timeout * 1e3:.0f} ms)")
            if age < -self.clock_skew:
                raise ValueError(f"command stamp {-age * 1e3:.1f} ms in the future "
                                 f"(clock_skew {self.clock_skew * 1e3:g} ms)")
            tau = np.asarray(effort, float)[self.jmap.index(names)]
            if not np.isfinite(tau).all():
                raise ValueError(f"non-finite command {tau.tolist()}")
        except ValueError as exc:
            self.command_issue = str(exc)
            return None
        self.command_issue = ""
        return tau

    # -- the cycle --------------------------------------------------------------------------
    def cycle(self, now: float, tau_joint) -> JointSample:
        """One cycle: poll, check, send. ``tau_joint``: joint torques (N m) or None (zero).
        Torque goes out only while running with every drive enabled."""
        d = self.drives
        if self._started is None:
            self._started = now
        self._gap, self._last_cycle = now - (self._last_cycle or now), now
        d.poll(now)
        self.missed += d.frames_in == self._frames
        self._frames[:] = d.frames_in
        s = self.sample
        s.q = self.tr.position_to_joint(d.position)
        s.dq = self.tr.velocity_to_joint(d.velocity)
        s.tau = self.tr.torque_to_joint(d.torque)
        s.stamp = d.stamp
        if d.link_position is not None:  # a link encoder beside the motor's
            s.th, s.dth = s.q, s.dq
            s.q = d.link_position.copy()
            s.dq = s.dth - self._deflection_rate(s.th - s.q, d.link_stamp)
        elif self.estimator is not None and math.isfinite(s.stamp):  # the drives measured the motors: estimate the link
            s.th, s.dth, s.estimated = s.q, s.dq, True
            q, dq = self.estimator.update(s.stamp, s.th.tolist(), self._tau_before, s.dth.tolist())
            s.q, s.dq = np.array(q), np.array(dq)
            self._tau_before = s.tau.tolist()
        if self.mode is not Mode.FAULT:
            cause = self._check(now, s)
            if cause:
                self.fault(cause)
        off = self._not_enabled() if self.mode is Mode.RUNNING else ""
        if off and now - self._enabled_at > self.enable_timeout:
            self.fault(f"drives not enabled {self.enable_timeout:g} s after enable ({off})")
        torque = np.zeros(len(s.q))
        if self.mode is Mode.RUNNING and tau_joint is not None:
            if off:   # one joint alone under torque is no safe state either
                self.command_issue = f"zero torque until every drive is enabled ({off})"
            else:
                limited = np.clip(tau_joint, -self.torque_limit, self.torque_limit)
                self.saturated = limited != tau_joint
                self.saturated_cycles += bool(self.saturated.any())
                torque = self.tr.torque_to_motor(limited)
                if not np.isfinite(torque).all():  # cannot happen after check_command; never send it
                    self.fault(f"non-finite motor torque {torque.tolist()}")
                    torque = np.zeros(len(s.q))
        self.zero_cycles += not torque.any()
        self.last_torque = torque
        d.send(torque, enable=self.mode is Mode.RUNNING)
        return s

    def _deflection_rate(self, deflection: np.ndarray, stamps: np.ndarray) -> np.ndarray:
        """d/dt of the cable's deflection th - q (rad/s, joint side) between the drives' samples.
        The link's velocity is the motor's, which the drive measures at the sample, less this:
        the difference of bus times then weighs only on the small deflection, not on the link's
        whole motion (a frame sent late by a busy host would make that look faster)."""
        at, before = self._deflection
        new = stamps - at > 1e-4
        seen = new & np.isfinite(at)
        self._deflection_dot[seen] = (deflection[seen] - before[seen]) / (stamps[seen] - at[seen])
        at[new], before[new] = stamps[new], deflection[new]
        return self._deflection_dot

    def _check(self, now: float, s: JointSample) -> str:
        d = self.drives
        if d.bus_error:
            return d.bus_error
        for f in d.faults:
            if f:
                return f
        # the bridge itself stalled while the drives could make torque: nobody watched them, and
        # past their own timeout they removed it (MIT motors may need enabling again)
        # (disabled, a stall is harmless, and a host can stall hundreds of ms at start-up)
        if self.mode is Mode.RUNNING and self._gap > self._late[0]:
            return f"bridge cycle {self._gap * 1e3:.1f} ms after the last: {self._late[1]}"
        j = self.jmap.joints
        for i, t in enumerate(d.received_at):
            age = now - max(t, self._started)
            if age > self.feedback_timeout:
                return (f"no feedback from drive {d.ids[i]} ({j[i]}) for {age * 1e3:.1f} ms "
                        f"(limit {self.feedback_timeout * 1e3:.0f} ms)")
        if self.mode is Mode.RUNNING:
            q, dq = s.measured
            over = np.abs(dq) > self.velocity_limit
            if over.any():
                i = int(np.argmax(over))
                return f"{j[i]} velocity {dq[i]:.3f} rad/s over its limit {self.velocity_limit[i]:g}"
            if (outside := self._outside(q)):
                return outside
        return ""

    def _not_enabled(self) -> str:
        """The drives that do not apply torque now, with their states; empty if none."""
        d = self.drives
        enabled = d.enabled()
        if all(enabled):  # every cycle while running: the usual case costs one pass
            return ""
        return ", ".join(f"{d.ids[i]}: {d.state(i)}" for i, e in enumerate(enabled) if not e)

    def _outside(self, q: np.ndarray) -> str:
        for i, name in enumerate(self.jmap.joints):
            if not self.lower[i] <= q[i] <= self.upper[i]:
                return f"{name} at {q[i]:.3f} rad outside its soft limits [{self.lower[i]:g}, {self.upper[i]:g}]"
        return ""

    # -- modes --------------------------------------------------------------------------------
    def fault(self, cause: str) -> None:
        if self.mode is not Mode.FAULT:
            self.mode, self.cause = Mode.FAULT, cause

    def enable(self, on: bool, now: float) -> tuple[bool, str]:
        if not on:
            if self.mode is Mode.RUNNING:
                self.mode = Mode.DISABLED
            return True, f"disabled ({self.mode.value})"
        if self.mode is Mode.FAULT:
            return False, f"in fault ({self.cause}): call reset_fault first"
        if self.mode is Mode.RUNNING:
            return True, "already running"
        if not np.isfinite(self.sample.stamp):
            return False, "no feedback from the drives yet"
        if (outside := self._outside(self.sample.measured[0])):
            return False, f"{outside}: move it back inside while disabled"
        self.mode, self._enabled_at = Mode.RUNNING, now
        return True, "enabling the drives"

    def reset_fault(self) -> tuple[bool, str]:
        if self.mode is not Mode.FAULT:
            return True, f"no fault ({self.mode.value})"
        cause = self.cause
        self.drives.reset_faults()
        self.mode, self.cause = Mode.DISABLED, ""
        return True, f"cleared: {cause}; call enable to run"

    def set_zero(self) -> tuple[bool, str]:
        """MIT motors: make the present positions the motors' zero (theta = 0). That is the
        joints' zero only with every ``offset`` 0 (q = direction (theta - offset) / ratio), so
        it is refused otherwise, and while running."""
        if not self.drives.can_set_zero:
            return False, f"{self.drives.protocol} drives have no set_zero"
        if self.mode is Mode.RUNNING:
            return False, "disable before set_zero"
        if self.tr.offset.any():
            return False, (f"set_zero needs parameter 'offset' = 0 for every joint, got {self.tr.offset.tolist()} "
                           "(the joint angle is direction (theta - offset) / ratio)")
        why = self.drives.set_zero()
        return not why, why or "present positions are the motors' zero"

    def send_zero(self) -> None:
        """Zero torque and the drives towards disabled, without polling or checking: what the
        node sends when a cycle raised (a fault is latched by the caller)."""
        self.last_torque = np.zeros(len(self.jmap.joints))
        self.drives.send(self.last_torque, enable=False)

    def stop(self) -> str:
        """Zero torque and leave the enabled state (at shutdown); the caller closes the bus.
        Returns what the drives could not do, for the caller's log, or an empty string."""
        self.mode = Mode.DISABLED
        return self.drives.stop()
