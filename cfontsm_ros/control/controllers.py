"""The five controllers behind one interface, after ros2_controllers' ``update()`` pattern.

All torques are joint-side motor torques ``tau_m`` (N m), positions rad, velocities rad/s.
Every controller is built from a gain set validated against its :attr:`Controller.GAINS`
(per-joint arrays), and per tick::

    tau = ctrl.update(t, q, q_d, dq_d, ddq_d, dq=None, tau_applied=None)
    ctrl.advance()  # optional, once the command has left: the next period's own history work

``t`` is the position sample's time stamp (s), used for the numerical derivatives; the tick
itself is taken as one control period ``dt``. ``dq`` is the measured velocity if the caller has
one (else differenced from ``q``); ``tau_applied`` is the torque really applied over the last
period if the caller knows it (else this controller's own saturated output). The output is
clamped to ``torque_limit`` per joint and always finite (``update_list`` returns it as a list
of floats, as a loop in plain Python uses it): a non-finite input raises
:class:`NonFiniteInputError` before any state changes; a non-finite result raises
:class:`NumericalFault`. Internal signals for logging are in :attr:`Controller.signals`.

1. ``cfontsm``: eq. 10 manifold, TDE, fast-TSM reaching law (the proposed scheme)
2. ``fontsm_integral``: the earlier FONTSM, ``s = de + a D^(l-1)[sig(e)^b]``, same TDE and law
3. ``fontsm_derivative``: ``s = de + a D^l[sig(e)^b]``, same TDE and law
4. ``tdc_pd``: classic time-delay control, ``tau = N_hat + Mbar (ddq_d + Kd de + Kp e)``
5. ``pid``: independent-joint PID with output clamp and anti-windup

Torque law of the sliding-mode ones (ds = dde + v from the manifold, plant Mbar ddq + N = tau)::

    tau = N_hat + Mbar (ddq_d + v + K1 s + K2 sig(s)^gamma)   so that  ds = -K1 s - K2 sig(s)^gamma

Inside, the laws loop over the joints in plain Python on lists of floats, with numpy only for
the fractional operators' sums: on a few joints a numpy call costs about a microsecond and a
float operation a few tens of nanoseconds, and the node runs this every millisecond
(``bench/controller_cost.py``, ``bench/tick_cost.py``). Inputs given as lists are checked
without numpy; other array-likes go through one numpy conversion.
"""

from __future__ import annotations

import math
from typing import ClassVar, Mapping

import numpy as np

from .differentiator import Differentiator
from .errors import NonFiniteInputError, NumericalFault
from .gains import GainSpec, exponent, fraction, non_negative, order, positive, validate
from .manifold import Manifold
from .reaching_law import reaching_term
from .tde import TimeDelayEstimator

_INPUTS = ("q", "q_d", "dq_d", "ddq_d")
_ALL_INPUTS = _INPUTS + ("dq", "tau_applied")
TORQUE_LIMIT = positive("torque_limit", "N m", "output clamp, joint side")
MBAR = positive("mbar", "kg m^2", "TDE inertia Mbar (diagonal), 0 < Mbar < 2 M")
TDE_CUTOFF = non_negative("tde_cutoff_hz", "Hz", "low-pass cutoff on N_hat, 0 = off")
REACHING = (
    positive("k1", "1/s", "reaching law K1 (linear)"),
    positive("k2", "(rad/s)^(1-gamma)/s", "reaching law K2 (power)"),
    fraction("gamma", "reaching law exponent"),
)


def _rows(names: tuple[str, ...], values: tuple, n: int) -> list[list[float]]:
    """The per-joint inputs as len(names) lists of n floats, all checked."""
    rows = None
    if all(type(x) is list and len(x) == n for x in values):  # the node's case: no numpy call
        try:
            rows = [list(map(float, x)) for x in values]
        except (TypeError, ValueError):
            pass
    if rows is None:
        try:
            v = np.array(values, dtype=float)
        except (TypeError, ValueError):
            v = None
        if v is None or v.shape != (len(names), n):
            for name, x in zip(names, values):
                shape = np.shape(x)
                if shape != (n,):
                    raise ValueError(f"input '{name}' must have shape ({n},), got {shape}")
            raise ValueError(f"inputs must be numbers, got {values!r}")
        rows = v.tolist()
    if not math.isfinite(sum(map(sum, rows))):  # one check for the usual case; overflow falls through
        for name, row in zip(names, rows):
            if not all(map(math.isfinite, row)):
                raise NonFiniteInputError(name, row)
    return rows


class Controller:
    """Base class: input checks, differentiation, clamping, gain updates, signals."""

    name: ClassVar[str]
    GAINS: ClassVar[tuple[GainSpec, ...]]
    SIGNALS: ClassVar[tuple[str, ...]] = ("e", "de")

    def __init__(self, gains: Mapping, n_joints: int, dt: float):
        if not (np.isfinite(dt) and dt > 0):
            raise ValueError(f"dt must be a positive number of seconds, got {dt!r}")
        self.n, self.dt = int(n_joints), float(dt)
        # Samples closer than half a period are not differenced; a 10-period gap restarts.
        self._diff = Differentiator(self.n, min_dt=0.5 * dt, max_gap=10.0 * dt)
        self.gains = validate(self.GAINS, gains, self.n)
        self._build()
        self._apply_gains()
        self._set_limits()
        self.reset()

    def set_gains(self, values: Mapping) -> None:
        """Change some or all gains; the merged set is validated whole, then applied at once.

        State is kept (see each controller); the torque changes only as the new gains imply,
        except for gains that are not ``live`` (:class:`GainSpec`): change those, then
        :meth:`reset`. A set that cannot be applied raises and leaves the old gains in force.
        """
        gains = validate(self.GAINS, {**self.gains, **values}, self.n)
        old, self.gains = self.gains, gains
        try:
            self._apply_gains()
        except ValueError:  # only the operator bank can fail, first, and it swaps in whole or not at all
            self.gains = old
            raise
        self._set_limits()

    def _set_limits(self) -> None:
        self._high = self.gains["torque_limit"].tolist()
        self._low = [-x for x in self._high]

    def reset(self) -> None:
        """Forget all history: derivatives, estimates, fractional memories, integrators."""
        self._diff.reset()
        self._tau = [0.0] * self.n
        self.saturated = [False] * self.n
        self.signals = {k: [0.0] * self.n for k in self.SIGNALS}
        self._reset()

    def update(self, t: float, q, q_d, dq_d, ddq_d, *, dq=None, tau_applied=None) -> np.ndarray:
        """One control period; returns the clamped joint torque command (N m, new array).

        Afterwards :attr:`saturated` (bools) and :attr:`signals` (lists of floats) describe it.
        """
        return np.array(self.update_list(t, q, q_d, dq_d, ddq_d, dq=dq, tau_applied=tau_applied))

    def advance(self) -> None:
        """Do now what the next :meth:`update` would do before it needs its sample (the
        fractional memories' sums, in the sliding-mode laws). Call it after the command has
        left to keep that work off the sample-to-command path; else update() does it."""

    def update_list(self, t: float, q, q_d, dq_d, ddq_d, *, dq=None, tau_applied=None) -> list:
        """As :meth:`update`, returning the command as a new list of floats (N m)."""
        if not math.isfinite(t):
            raise NonFiniteInputError("t", t)
        names, values = _INPUTS, (q, q_d, dq_d, ddq_d)
        if dq is not None or tau_applied is not None:
            names, values = _ALL_INPUTS, values + (
                q if dq is None else dq, self._tau if tau_applied is None else tau_applied)
        v = _rows(names, values, self.n)
        q, q_d, dq_d, ddq_d = v[0], v[1], v[2], v[3]
        if tau_applied is not None:
            self._tau = v[5]
        accepted = self._diff.update(float(t), q)
        e = [a - b for a, b in zip(q_d, q)]
        de = [a - b for a, b in zip(dq_d, self._diff.dq if dq is None else v[4])]
        raw = self._law(e, de, ddq_d, accepted)
        if not math.isfinite(sum(raw)):  # before the clamp, which would make +-inf finite
            raise NumericalFault(f"{self.name}: non-finite torque {raw}; reset() needed")
        tau = [lo if x < lo else hi if x > hi else x for x, lo, hi in zip(raw, self._low, self._high)]
        self.saturated = [x != y for x, y in zip(raw, tau)]
        self.signals["e"], self.signals["de"] = e, de
        self._tau = tau
        return tau[:]  # the TDE keeps tau as the applied torque

    # Subclass hooks: _build makes the parts once, _apply_gains configures them from gains.
    def _build(self) -> None:
        pass

    def _apply_gains(self) -> None:
        pass

    def _reset(self) -> None:
        pass

    def _law(self, e: list, de: list, ddq_d: list, accepted: bool) -> list:
        """The unclamped torque per joint (N m) from the errors (rad, rad/s) and ddq_d."""
        raise NotImplementedError


class _TDEController(Controller):
    """Controllers with the TDE element: ``N_hat`` from the applied torque and ``ddq``."""

    SIGNALS = ("e", "de", "N_hat")

    def _build(self) -> None:
        self._tde = TimeDelayEstimator(self.n)

    def _apply_gains(self) -> None:
        self._filter_rate = TimeDelayEstimator.filter_rate(self.gains["tde_cutoff_hz"])
        self._mbar = self.gains["mbar"].tolist()

    def _reset(self) -> None:
        self._tde.reset()
        self._estimated = False

    def _estimate(self, accepted: bool) -> list:
        d = self._diff
        if accepted and d.count == 3:
            self._tde.update(self._mbar, self._tau, d.ddq, d.spacing, self._filter_rate,
                             first=not self._estimated)
            self._estimated = True
        self.signals["N_hat"] = self._tde.n_hat
        return self._tde.n_hat


class _SlidingModeTDC(_TDEController):
    """TDE + a fractional NTSM manifold + the fast-TSM reaching law.

    Gain changes keep the fractional memories, the TDE estimate and the derivatives.
    """

    SIGNALS = ("e", "de", "s", "N_hat")

    def _terms(self) -> dict:
        raise NotImplementedError

    def _build(self) -> None:
        self._manifold = Manifold(self.n, self.dt, **self._terms())
        super()._build()

    def _apply_gains(self) -> None:
        self._manifold.set_gains(**self._terms())
        super()._apply_gains()
        g = self.gains
        self._reaching = list(zip(*(g[k].tolist() for k in ("mbar", "k1", "k2", "gamma"))))

    def _reset(self) -> None:
        self._manifold.reset()
        super()._reset()

    def advance(self) -> None:
        self._manifold.advance()

    def _law(self, e, de, ddq_d, accepted):
        n_hat = self._estimate(accepted)
        s, v = self._manifold.update(e, de)
        self.signals["s"] = s
        return [nh + mbar * (a + vj + reaching_term(sj, k1, k2, gamma))
                for nh, a, vj, sj, (mbar, k1, k2, gamma) in zip(n_hat, ddq_d, v, s, self._reaching)]


class CFONTSM(_SlidingModeTDC):
    """The proposed law: ``s = de + a1 D^l1[sig(e)^b1] + a2 D^(l2-1)[sig(e)^b2]`` (eq. 10)."""

    name = "cfontsm"
    GAINS = (
        MBAR,
        positive("a1", "rad^(1-b1) s^(l1-1)", "gain of the fractional-derivative term"),
        order("lambda1", "order l1 of the fractional derivative"),
        exponent("b1", "exponent of the derivative term"),
        positive("a2", "rad^(1-b2) s^(l2-2)", "gain of the fractional-integral term"),
        order("lambda2", "l2: the integral has order 1 - l2"),
        exponent("b2", "exponent of the integral term"),
        *REACHING, TDE_CUTOFF, TORQUE_LIMIT,
    )

    def _terms(self):
        g = self.gains
        return dict(a1=g["a1"], l1=g["lambda1"], b1=g["b1"],
                    a2=g["a2"], l2=g["lambda2"], b2=g["b2"])


_ONE_TERM = (
    MBAR,
    positive("a", "rad^(1-b) s^(l-1) (derivative), s^(l-2) (integral)", "gain of the fractional term"),
    order("lambda", "fractional order parameter l"),
    exponent("b", "exponent of the fractional term"),
    *REACHING, TDE_CUTOFF, TORQUE_LIMIT,
)


class FONTSMIntegral(_SlidingModeTDC):
    """The earlier FONTSM (the paper's ref. [48]): ``s = de + a D^(l-1)[sig(e)^b]``."""

    name = "fontsm_integral"
    GAINS = _ONE_TERM

    def _terms(self):
        g = self.gains
        return dict(a2=g["a"], l2=g["lambda"], b2=g["b"])


class FONTSMDerivative(_SlidingModeTDC):
    """FONTSM with only the fractional-derivative term: ``s = de + a D^l[sig(e)^b]``."""

    name = "fontsm_derivative"
    GAINS = _ONE_TERM

    def _terms(self):
        g = self.gains
        return dict(a1=g["a"], l1=g["lambda"], b1=g["b"])


class TDCPD(_TDEController):
    """Classic time-delay control: ``tau = N_hat + Mbar (ddq_d + Kd de + Kp e)``."""

    name = "tdc_pd"
    GAINS = (
        MBAR,
        positive("kp", "1/s^2", "proportional gain (acceleration per rad)"),
        positive("kd", "1/s", "derivative gain (acceleration per rad/s)"),
        TDE_CUTOFF, TORQUE_LIMIT,
    )

    def _apply_gains(self) -> None:
        super()._apply_gains()
        g = self.gains
        self._pd = list(zip(*(g[k].tolist() for k in ("mbar", "kp", "kd"))))

    def _law(self, e, de, ddq_d, accepted):
        return [nh + mbar * (a + kd * d + kp * x)
                for nh, a, d, x, (mbar, kp, kd) in zip(self._estimate(accepted), ddq_d, de, e, self._pd)]


class PID(Controller):
    """Independent-joint PID, ``tau = Kp e + i_term + Kd de``, as ros2_controllers' pid.

    The state is the integral term itself (N m), ``i_term += Ki e dt``, so changing Ki never
    makes the torque jump. Anti-windup: ``|i_term| <= i_clamp``, and no integration while the
    output is saturated in the direction the error pushes (conditional integration).
    """

    name = "pid"
    GAINS = (
        non_negative("kp", "N m/rad", "proportional gain"),
        non_negative("ki", "N m/(rad s)", "integral gain"),
        non_negative("kd", "N m s/rad", "derivative gain"),
        non_negative("i_clamp", "N m", "bound on the integral term"),
        TORQUE_LIMIT,
    )
    SIGNALS = ("e", "de", "i_term")

    def _apply_gains(self) -> None:
        g = self.gains
        self._pid = list(zip(*(g[k].tolist() for k in ("kp", "ki", "kd", "i_clamp"))))

    def _reset(self) -> None:
        self._i = [0.0] * self.n

    def _law(self, e, de, ddq_d, accepted):
        i_new, tau = [], []
        for x, d, i, saturated, last, (kp, ki, kd, i_clamp) in zip(
                e, de, self._i, self.saturated, self._tau, self._pid):
            if not (saturated and _sign(x) == _sign(last)):  # integrate unless winding up
                i += ki * x * self.dt
            i = min(max(i, -i_clamp), i_clamp)
            i_new.append(i)
            tau.append(kp * x + i + kd * d)
        self._i = self.signals["i_term"] = i_new
        return tau


def _sign(x: float) -> int:
    return (x > 0.0) - (x < 0.0)


CONTROLLERS: dict[str, type[Controller]] = {
    c.name: c for c in (CFONTSM, FONTSMIntegral, FONTSMDerivative, TDCPD, PID)
}


def make_controller(kind: str, gains: Mapping, n_joints: int, dt: float) -> Controller:
    """Build the controller named ``kind`` (one of :data:`CONTROLLERS`)."""
    try:
        cls = CONTROLLERS[kind]
    except KeyError:
        raise ValueError(f"unknown controller '{kind}'; expected one of {list(CONTROLLERS)}") from None
    return cls(gains, n_joints, dt)
