"""The controller's loop without ROS: parameter checks, enable and faults, reference and
trajectory intake, the tick. The ``controller`` node wraps it, translating messages and
parameters, as ``bridge`` wraps :class:`~cfontsm_ros.hardware.bridge.Bridge`.

Parameters are a flat mapping of the node's parameter names to values (``controller_type``,
``cfontsm.k1``, ``reference.amplitude``, ...): :meth:`ControllerLoop.check` validates a whole set,
:meth:`ControllerLoop.check_change` a change of some (with what is forbidden while running),
:meth:`ControllerLoop.apply` puts an accepted set in force.

Times: ``now`` is the ROS time (s, or ns where named so) that joint states are stamped in;
``steady`` is ``time.perf_counter()`` (s), which paces the reference and ages arrivals.
One :meth:`ControllerLoop.tick` is one control period: it runs the law once, whatever the
timer's lateness (a late tick is not caught up by running the law again: on a machine that
is behind, that would add compute where there is none to spare), and counts the periods the
loop missed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from ..control import CONTROLLERS, ControlError, ParameterError, make_controller
from ..control.gains import validate
from ..control.trajectory import BlendIn, Sinusoids, Spline, sampled_peaks
from .checks import JointMap, Mode, check_limit, check_state

SIGNALS = ("e", "s", "N_hat")  # the rows of the controller's ~/state
TDE_TORQUE = ("effort", "command")
EFFORT_MARGIN = 2.0  # an effort over this many times torque_limit is a fault: the drives cannot have applied it
REFERENCE_ARRAYS = ("reference.amplitude", "reference.frequency_hz", "reference.phase", "reference.offset")


@dataclass
class JointSample:
    """One joint state as it arrived: names, rad, rad/s, N m, the stamp as whole seconds and
    nanoseconds (ROS time), and ``received`` (steady s)."""

    names: list
    position: list
    velocity: list
    effort: list
    sec: int
    nanosec: int
    received: float

    @property
    def stamp(self) -> float:
        return self.sec + 1e-9 * self.nanosec


@dataclass
class Output:
    """What one tick produced: the command (N m, joint side, one per joint); while running also
    the reference (rad, rad/s, rad/s^2), the law's :data:`SIGNALS` flattened by signal, and
    the latency from the sample's stamp to the command (s)."""

    tau: list
    running: bool = False
    q_d: list = field(default_factory=list)
    dq_d: list = field(default_factory=list)
    ddq_d: list = field(default_factory=list)
    signals: list = field(default_factory=list)
    latency: float = math.nan


def gains_of(kind: str, values: dict) -> dict:
    """The gains of controller ``kind`` in a parameter mapping (``kind.name`` keys)."""
    prefix = kind + "."
    return {k[len(prefix):]: v for k, v in values.items() if k.startswith(prefix)}


class ControllerLoop:
    """One controller's loop over ``joints`` at ``rate_hz``, from the parameter mapping ``values``
    (every parameter, checked here: a bad set raises ValueError naming the parameter).
    ``log(level, text)`` receives what an operator should see (level: info, warning, error).
    ``reference``: a trajectory (the ``reference.file`` parameter's) that replaces the built-in
    sinusoid; its peaks are checked against the trajectory limits as the sinusoid's are."""

    def __init__(self, joints, rate_hz: float, values: dict, log: Callable[[str, str], None] = lambda lvl, msg: None,
                 reference=None):
        self.joints = list(joints)
        self.n = len(self.joints)
        self.rate_hz = float(rate_hz)
        self.period = 1.0 / self.rate_hz
        self.log = log
        self._file_reference = reference
        self._file_peaks = sampled_peaks(reference) if reference is not None else None
        self.check(values)
        self.kind = values["controller_type"]
        self.ctrl = self._make(self.kind, values)
        self._trial = None
        self.mode, self.cause = Mode.DISABLED, ""
        self._jmap = JointMap(self.joints)
        self._trajectory_joints = JointMap(self.joints, strict=True)  # a trajectory names no other joint
        self._latest: JointSample | None = None
        self._gap = 0.0  # s, the longest wait between two arrivals since the last check
        self._last_stamp: float | None = None
        self._sec0 = 0  # s, the law's time base (see _measure)
        self.reference = None
        self.t_enable = 0.0  # steady s at the last enable: the reference's time zero
        self._zero = [0.0] * self.n
        self.saturated_ticks = 0
        self.missed_periods = 0  # periods that passed without a tick while running
        self._periods = 0
        self.age = math.inf  # s, the newest joint state's age at the last tick
        self.apply(values)

    # Parameters ---------------------------------------------------------------------------
    def _make(self, kind: str, values: dict):
        return make_controller(kind, gains_of(kind, values), self.n, self.period)

    def check(self, values: dict, kinds=CONTROLLERS) -> None:
        """Raise ValueError naming the first bad parameter of the whole set (of the gains, those
        of ``kinds``: the others were checked when they were set)."""
        if values["controller_type"] not in CONTROLLERS:
            raise ValueError(f"controller_type '{values['controller_type']}': one of {list(CONTROLLERS)}")
        for kind in kinds:
            try:
                validate(CONTROLLERS[kind].GAINS, gains_of(kind, values), self.n)
            except ParameterError as exc:
                raise ValueError(f"parameter '{kind}.{exc.name}' = {exc.value!r}: {exc.allowed}") from None
        for key in REFERENCE_ARRAYS:
            v = np.asarray(values[key], float)
            if v.shape != (self.n,) or not np.isfinite(v).all():
                raise ValueError(f"parameter '{key}' = {list(values[key])}: needs {self.n} finite values")
        if not values["state_timeout"] > 0:
            raise ValueError(f"parameter 'state_timeout' = {values['state_timeout']}: must be > 0 s")
        if not values["trajectory.max_points"] >= 1:
            raise ValueError(f"parameter 'trajectory.max_points' = {values['trajectory.max_points']}: must be >= 1")
        self._check_reference(values)
        if values["tde_torque"] not in TDE_TORQUE:
            raise ValueError(f"parameter 'tde_torque' = {values['tde_torque']!r}: one of {list(TDE_TORQUE)}")

    def _check_reference(self, values: dict) -> None:
        """The reference within the trajectory limits: the file's by its sampled peaks, the
        built-in sinusoid by ``A w`` and ``A w^2``, the peaks of ``A sin(w t + phase)``'s
        velocity and acceleration (the blend-in onto it at enable is not checked)."""
        if self._file_peaks is not None:
            try:
                self._check_peaks(*self._file_peaks, values)
            except ValueError as exc:
                raise ValueError(f"parameter 'reference.file': the reference {exc}") from None
            return
        w = 2.0 * np.pi * np.abs(np.asarray(values["reference.frequency_hz"], float))
        a = np.abs(np.asarray(values["reference.amplitude"], float))
        try:
            self._check_peaks(a * w, a * w**2, values)
        except ValueError as exc:
            raise ValueError(f"parameters 'reference.amplitude' and 'reference.frequency_hz': the reference "
                             f"{exc}") from None

    def _check_peaks(self, velocity, acceleration, values: dict) -> None:
        """ValueError naming the joint if the peak ``|dq_d|`` (rad/s) or ``|ddq_d|`` (rad/s^2),
        one per joint, goes over ``trajectory.max_velocity`` or ``trajectory.max_acceleration``."""
        for what, peak, name, unit in (("velocity", velocity, "max_velocity", "rad/s"),
                                       ("acceleration", acceleration, "max_acceleration", "rad/s^2")):
            limit = values[f"trajectory.{name}"]
            j = int(np.argmax(peak / limit))
            if not peak[j] <= limit:
                raise ValueError(f"asks {what} {peak[j]:.3g} {unit} of {self.joints[j]}, over trajectory.{name} "
                                 f"{limit:g} {unit}")

    def check_change(self, changed: set, values: dict) -> None:
        """Raise ValueError if the set ``values`` (the whole mapping after a change of the
        parameters ``changed``) may not be applied now: a bad value, a law that cannot be built,
        a gain that is not live (GainSpec.live) changed while the law runs, or a change of
        ``controller_type`` while running."""
        touched = {name.partition(".")[0] for name in changed}
        self.check(values, [kind for kind in CONTROLLERS if kind in touched])
        kind = values["controller_type"]
        if "controller_type" in changed and kind != self.kind and self.mode == Mode.RUNNING:
            raise ValueError("controller_type: disable the controller before switching")
        if "controller_type" not in changed and not any(n.startswith(kind + ".") for n in changed):
            return
        try:
            trial = self._make(kind, values)
        except ValueError as exc:  # e.g. an operator that cannot be built for these orders
            raise ValueError(f"{kind} gains: {exc}") from None
        if self.mode == Mode.RUNNING and kind == self.kind:
            for spec in trial.GAINS:
                if not spec.live and not np.array_equal(trial.gains[spec.name], self.ctrl.gains[spec.name]):
                    raise ValueError(f"parameter '{kind}.{spec.name}': changing it while running steps the "
                                     "torque (the fractional memory holds sig(e)^b of the old value); "
                                     "disable, set, enable")
        self._trial = trial  # a switch of controller_type takes it as it is

    def apply(self, values: dict, changed=()) -> None:
        """Put an accepted set in force at once (between two ticks)."""
        if values["controller_type"] != self.kind:
            self.kind, self.ctrl = values["controller_type"], self._trial
        elif any(name.startswith(self.kind + ".") for name in changed):
            self.ctrl.set_gains(gains_of(self.kind, values))
        self._trial = None
        self._values = dict(values)
        self.timeout = values["state_timeout"]
        self._error_limits = [values["tracking_error_limit"]] * self.n
        self._velocity_limits = [values["velocity_limit"]] * self.n
        self._effort_limits = (EFFORT_MARGIN * self.ctrl.gains["torque_limit"]).tolist()
        self._use_effort = values["tde_torque"] == "effort"

    # Inputs -------------------------------------------------------------------------------
    def on_state(self, sample: JointSample) -> None:
        """Keep the newest joint state; it is checked when a tick uses it. So is the longest
        wait between two arrivals since the last tick: a tick held longer than state_timeout
        (inside a publish to a frozen peer, or not scheduled) must still fault on the states
        having stopped, though the first one it sees again is fresh."""
        if self._latest is not None:
            self._gap = max(self._gap, sample.received - self._latest.received)
        self._latest = sample

    def _measure(self, now: float, steady: float):
        """The newest joint state, checked, at ROS time ``now`` and steady time ``steady`` (s):
        ``(stamp, t, q, dq, effort)``. ``t`` is the stamp from the whole second of the one at
        the last enable, for the law's differences (as one float, a stamp near 1.8e9 s is only
        good to 238 ns: 0.02 % of a period). The effort is returned (and checked) only if the
        TDE takes it."""
        msg = self._latest
        if msg is None:
            raise ValueError("no joint_states received")
        stamp = msg.stamp
        self.age = now - stamp
        q, dq, effort = check_state(self._jmap, msg.names, msg.position, msg.velocity, stamp, now,
                                    self.timeout, self._last_stamp, msg.effort if self._use_effort else ())
        silent = steady - msg.received  # stamps alone miss a frozen ROS clock (use_sim_time)
        if silent > self.timeout:
            raise ValueError(f"no joint_states received for {silent * 1e3:.1f} ms (limit "
                             f"{self.timeout * 1e3:.0f} ms), though stamped {self.age * 1e3:.1f} ms ago")
        if self._gap > self.timeout:
            raise ValueError(f"joint state is stale: none arrived for {self._gap * 1e3:.1f} ms before this "
                             f"one (limit {self.timeout * 1e3:.0f} ms)")
        self._gap = 0.0
        if effort is not None:  # what the drives cannot have applied: a glitch or another convention
            check_limit(self.joints, effort, self._effort_limits, "effort", f"{EFFORT_MARGIN:g} x torque_limit", "N m")
        self._last_stamp = stamp
        return stamp, (msg.sec - self._sec0) + 1e-9 * msg.nanosec, q, dq, effort

    def enable(self, now: float, steady: float) -> tuple[bool, str]:
        """Start the law from the measured pose: the built-in reference blends in from it. While
        running: nothing changes (no reset of the law mid-motion)."""
        if self.mode == Mode.RUNNING:
            return True, "already running"
        self._last_stamp = None  # a restarted publisher's stamps may start earlier
        self._gap = 0.0  # the wait for states while disabled is no fault
        if self._latest is not None:
            self._sec0 = self._latest.sec  # the law restarts: its time base may too
        try:
            q = self._measure(now, steady)[2]
        except ValueError as exc:
            return False, f"not enabled: {exc}"
        v = self._values
        ref = self._file_reference or Sinusoids(
            [dict(amplitude=v["reference.amplitude"], frequency_hz=v["reference.frequency_hz"],
                  phase=v["reference.phase"])], v["reference.offset"], self.n)
        self.t_enable = steady
        self.reference = BlendIn(ref, q, 0.0, v["reference.ramp_s"])
        self.ctrl.reset()
        self._periods = 0
        self.mode, self.cause = Mode.RUNNING, ""
        self.log("info", f"enabled ({self.kind}) at q = {np.round(q, 4).tolist()}")
        return True, "running"

    def disable(self) -> None:
        self.mode, self.cause = Mode.DISABLED, ""
        self.log("info", "disabled")

    def set_trajectory(self, joint_names, time_from_start, positions, steady: float) -> None:
        """Replace the reference, while running, by a quintic spline from the reference now
        through ``positions`` (one row per point, joints as ``joint_names``) at
        ``time_from_start`` (s, > 0, increasing); ValueError with the reason if it is not
        taken (the reference goes on)."""
        if self.mode != Mode.RUNNING:
            raise ValueError("the controller is not running")
        idx = self._trajectory_joints.index(joint_names)
        most = self._values["trajectory.max_points"]
        if len(positions) > most:
            raise ValueError(f"{len(positions)} points, over trajectory.max_points {most}")
        rel = list(time_from_start)
        if not rel or rel[0] <= 0.0 or any(b <= a for a, b in zip(rel, rel[1:])):
            raise ValueError(f"time_from_start must be > 0 s and increasing, got {rel} (the "
                             "spline starts from the reference now)")
        if any(len(p) != len(joint_names) for p in positions):
            raise ValueError(f"every point needs {len(joint_names)} positions, one per joint name")
        pos = np.array([list(p) for p in positions], float)[:, idx]
        if not np.isfinite(pos).all():
            raise ValueError("needs finite positions")
        t_now = steady - self.t_enable
        q, dq, ddq = self.reference.sample(t_now)
        spline = Spline([t_now] + [t_now + r for r in rel], np.vstack([q, pos]), dq, ddq)
        try:
            self._check_peaks(*spline.peaks(), self._values)
        except ValueError as exc:
            raise ValueError(f"it {exc}") from None
        spline.at(t_now)  # builds at()'s tables here, not in the next tick
        self.reference = spline

    # The loop -----------------------------------------------------------------------------
    def fault(self, cause: str) -> None:
        self.mode, self.cause = Mode.FAULT, cause
        self.log("error", f"FAULT, zero torque until ~/enable: {cause}")

    def tick(self, now: float, steady: float) -> Output:
        """One period at ROS time ``now`` and steady time ``steady`` (s): the command, zero
        unless running and every check passed (a failed one is a fault with its cause)."""
        if self.mode != Mode.RUNNING:
            return Output(self._zero)
        ctrl = self.ctrl
        t = steady - self.t_enable
        due = int(t * self.rate_hz) + 1  # periods since enable, this one included
        held = max(due - self._periods - 1, 0)  # periods that passed without a tick, just before this one
        self.missed_periods += held
        self._periods = max(due, self._periods + 1)
        try:
            # applied: the torque the drives report for the sample, TDE's tau(t - L) (None: our own)
            stamp, t_sample, q, dq, applied = self._measure(now, steady)
            q_d, dq_d, ddq_d = self.reference.at(t)  # lists: no numpy in update
            tau = ctrl.update_list(t_sample, q, q_d, dq_d, ddq_d, dq=dq, tau_applied=applied)
            sig = ctrl.signals
            check_limit(self.joints, sig["e"], self._error_limits, "tracking error", "tracking_error_limit", "rad")
            if self._velocity_limits[0]:  # the law's dq: measured, else dq_d - de
                check_limit(self.joints, dq or [a - b for a, b in zip(dq_d, sig["de"])], self._velocity_limits,
                            "velocity", "velocity_limit", "rad/s")
        except (ValueError, ControlError) as exc:
            # a loop held for periods (not scheduled) lets the arm move with no torque of ours: say so
            self.fault(f"{exc}" + (f" ({held} periods passed without a tick before this one)" if held > 1 else ""))
            return Output(self._zero)
        except ArithmeticError as exc:  # not expected of checked inputs: a bug, ended safely
            self.fault(f"internal error, {type(exc).__name__}: {exc}")
            return Output(self._zero)
        self.saturated_ticks += any(ctrl.saturated)
        return Output(tau, True, q_d, dq_d, ddq_d, [x for k in SIGNALS for x in sig.get(k, self._zero)],
                      now - stamp)

    def after_output(self) -> None:
        """Once the command has left: the next period's history work (:meth:`Controller.advance`)."""
        if self.mode == Mode.RUNNING:
            self.ctrl.advance()

    def status(self, rate_hz: float) -> tuple[str, str, dict]:
        """``(level, message, values)`` for the loop's diagnostics, given the achieved rate (Hz)."""
        level = {Mode.RUNNING: "ok", Mode.DISABLED: "ok", Mode.FAULT: "error"}[self.mode]
        if self.mode == Mode.RUNNING and rate_hz < 0.9 * self.rate_hz:
            level = "warn"
        values = dict(mode=self.mode.value, cause=self.cause, controller_type=self.kind,
                      target_rate_hz=f"{self.rate_hz:g}", input_age_ms=f"{self.age * 1e3:.2f}",
                      saturated_ticks=self.saturated_ticks, missed_periods=self.missed_periods)
        return level, self.mode.value + (f": {self.cause}" if self.cause else ""), values
