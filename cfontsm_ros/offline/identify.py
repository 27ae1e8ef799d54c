"""Identification of the arm's model from a recorded run, no ROS.

The link side is linear in the five base parameters of :mod:`cfontsm_ros.plant.arm` and in
Coulomb and viscous friction per joint (``Fc tanh(dq / v_eps) + Fv dq``): :func:`regressor`.
The drive and cable side, ``J ddth + Dm dth + tau_s = tau_m`` with
``tau_s = Ks (th - q) + Ds (dth - dq)``, is linear in ``J, Dm, Ks, Ds`` per joint.

A :class:`Record` (stamps, link angles ``q``, the torque applied ``tau``, and where the drives
measure it the motor angle ``th`` at the joint) becomes the fit's equations in
:class:`Experiment`: resampled to an even grid, differentiated, the regressor's columns and
the torque low-passed alike by a zero-phase Butterworth filter (``filtfilt``: nothing lags
anything), trimmed, decimated, gaps in the recording left out. The run's first
``fit_fraction`` is fitted, the rest held out:

- with motor angles, each joint's drive equation gives ``J, Dm, Ks, Ds``; then the cable torque
  ``tau_s = tau_m - J ddth - Dm dth`` gives the link parameters;
- with link angles only, the motors' inertia moves with the link (a stiff cable): the fit is of
  ``tau_m = (M(q) + J) ddq + C dq + G + (Fv + Dm) dq + Fc tanh(dq / v_eps)``, in which ``J2``
  has a column of its own but ``J1`` adds to ``p1`` and ``Dm`` to ``Fv``; ``J1``, ``Dm``,
  ``Ks`` and ``Ds`` are then taken from an assumed model (default: our reference arm's) and
  ``p1 = (p1 + J1) - J1``, ``Fv = (Fv + Dm) - Dm``.

Both are weighted least squares (scipy): each joint's equations weighted by the inverse of its
residual's standard deviation in an unweighted first pass. Standard errors are the square
roots of the diagonal of ``sigma^2 (A^T A)^-1`` of the weighted problem, which takes the
residuals as white: they are lower bounds (the decimation after the filter keeps neighbouring
residuals apart). The torque's timing relative to the positions differs by source (a plant
publishes the torque of the period that ended at the sample, a drive the one it starts), so
the fit tries shifts of the torque by up to ``max_shift`` s and keeps the one with the
smallest residual.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np
from scipy import linalg, signal

from ..plant import BaseArm, CableParameters
from ..plant.arm import BASE
from .arm_model import ArmModel

FRICTION = ("Fc1", "Fc2", "Fv1", "Fv2")
RIGID = (*BASE, *FRICTION)
LUMPED = ("p1+J1", "p2", "p3", "J2", "p4", "p5", "Fc1", "Fc2", "Fv1+Dm1", "Fv2+Dm2")
DRIVE = ("J", "Dm", "Ks", "Ds")


@dataclass
class Record:
    """A run: ``t`` (s, increasing), ``q`` (rad, (K, 2), link angles), ``tau`` (N m, (K, 2),
    the torque applied, joint side) and ``th`` (rad, (K, 2), the motor angles over the ratio;
    None where the drives do not report them). Each signal may have its own stamps
    (``t_tau``, ``t_th``; default ``t``): they are interpolated onto ``t``."""

    t: np.ndarray
    q: np.ndarray
    tau: np.ndarray
    th: np.ndarray | None = None
    t_tau: np.ndarray | None = None
    t_th: np.ndarray | None = None


@dataclass
class Equations:
    """The fit's equations on the decimated grid, every column filtered as the torque is: ``t``
    (s, (K,)), ``tau`` (N m, (K, 2)), ``link`` (the :data:`LUMPED` regressor per joint,
    (2, K, 10)), ``drive`` (per joint the columns ``ddth, dth, th - q, dth - dq``, (2, K, 4);
    None without motor angles)."""

    t: np.ndarray
    tau: np.ndarray
    link: np.ndarray
    drive: np.ndarray | None = None

    def part(self, sel) -> "Equations":
        return Equations(self.t[sel], self.tau[sel], self.link[:, sel],
                         None if self.drive is None else self.drive[:, sel])

    def regressor(self, lumped: bool) -> np.ndarray:
        """The link regressor stacked as :func:`regressor` gives it (without ``J2``'s column
        unless ``lumped``)."""
        a = self.link if lumped else np.delete(self.link, 3, axis=2)
        return a.reshape(-1, a.shape[2])


@dataclass
class Estimate:
    """Named values with standard errors (same units)."""

    names: tuple
    values: np.ndarray
    errors: np.ndarray

    def __getitem__(self, name: str) -> float:
        return float(self.values[self.names.index(name)])


@dataclass
class Identification:
    """What :func:`identify` found: ``model`` (:class:`ArmModel`), the ``link`` estimate (RIGID
    with motor angles, LUMPED without), the ``drive`` estimates per joint (``J, Dm, Ks, Ds``,
    None without motor angles), ``assumed`` (the parameters not identified, taken from the
    assumed model), the regressor's condition number (columns scaled to unit norm), the held-out
    torque RMSE per joint (N m) and its share of the held-out torque's RMS, the torque shift
    (s) used, the held-out torque measured and predicted (for the plot), the samples fitted, and
    the gaps in the recording with the seconds left out around them."""

    model: ArmModel
    link: Estimate
    drive: list | None
    assumed: dict
    condition: float
    validation_rmse: list
    validation_share: list
    shift: float
    held_out: dict = field(default_factory=dict)
    samples: int = 0
    gaps: int = 0
    left_out: float = 0.0


def regressor(q: np.ndarray, dq: np.ndarray, ddq: np.ndarray, v_eps: float = CableParameters.v_eps,
              lumped: bool = False) -> np.ndarray:
    """The rigid-body and friction regressor ``Y`` with ``tau = Y theta``: rows joint 1 of every
    sample, then joint 2 of every sample ((2K, 9) for :data:`RIGID`; with ``lumped``, (2K, 10)
    for :data:`LUMPED`, the motors' inertia ``J2`` as a column of its own)."""
    q1, q2 = q[:, 0], q[:, 1]
    dq1, dq2, a1, a2 = dq[:, 0], dq[:, 1], ddq[:, 0], ddq[:, 1]
    c2, s2, c1, c12 = np.cos(q2), np.sin(q2), np.cos(q1), np.cos(q1 + q2)
    zero = np.zeros_like(q1)
    f1, f2 = np.tanh(dq1 / v_eps), np.tanh(dq2 / v_eps)
    top = [a1, c2 * (2 * a1 + a2) - s2 * (2 * dq1 * dq2 + dq2 * dq2), a2, c1, c12, f1, zero, dq1, zero]
    bottom = [zero, c2 * a1 + s2 * dq1 * dq1, a1 + a2, zero, c12, zero, f2, zero, dq2]
    if lumped:
        top.insert(3, zero)
        bottom.insert(3, a2)
    return np.vstack([np.column_stack(top), np.column_stack(bottom)])


def _interp(t_out, t_in, x):
    return np.column_stack([np.interp(t_out, t_in, x[:, j]) for j in range(x.shape[1])])


class Experiment:
    """A :class:`Record` made into :class:`Equations` (see the module): on an even ``rate_hz``
    grid, positions smoothed by a zero-phase low-pass at ``prefilter_hz`` and differentiated
    twice by central differences, the regressor built from them; then every regressor column
    and the torque filtered forwards and backwards by a 4th order Butterworth low-pass at
    ``cutoff_hz`` (filtering the columns, not the signals, keeps a nonlinear term such as
    ``Fc tanh(dq / v_eps)`` consistent with the filtered torque), ``trim_s`` cut from both
    ends and decimated to ``decimate_to_hz``. Where a signal has no sample for over ``max_gap``
    s (a recorder that fell behind drops messages) the run is left out for ``margin_s`` s on
    either side, where the filters smear what interpolating across the gap made up
    (:attr:`left_out`, s, and :attr:`gaps`). :meth:`equations` takes the torque ``shift`` s
    later than its stamps say."""

    def __init__(self, record: Record, v_eps: float, cutoff_hz: float = 5.0, prefilter_hz: float = 40.0,
                 rate_hz: float = 1000.0, decimate_to_hz: float = 50.0, trim_s: float = 1.0, max_gap: float = 0.02,
                 margin_s: float = 0.3):
        t0, t1 = float(record.t[0]), float(record.t[-1])
        if t1 - t0 < 4 * trim_s + 2.0:
            raise ValueError(f"the run is {t1 - t0:.2f} s long: too short to identify from")
        if not 0 < cutoff_hz < min(prefilter_hz, 0.4 * decimate_to_hz):
            raise ValueError(f"cutoff {cutoff_hz:g} Hz: must be under the prefilter's {prefilter_hz:g} Hz and "
                             f"0.4 x the decimated rate {decimate_to_hz:g} Hz")
        self.record, self.h = record, 1.0 / rate_hz
        self.t = np.arange(t0, t1, self.h)
        self._pre = signal.butter(4, prefilter_hz, fs=rate_hz, output="sos")
        self._sos = signal.butter(4, cutoff_hz, fs=rate_hz, output="sos")
        n = len(self.t)
        self._keep = slice(int(trim_s * rate_hz), n - int(trim_s * rate_hz), max(1, int(round(rate_hz / decimate_to_hz))))
        bad = np.zeros(n, bool)
        self.gaps = 0
        for stamps in (record.t, record.t_tau, record.t_th):
            if stamps is not None:
                i = np.clip(np.searchsorted(stamps, self.t), 1, len(stamps) - 1)
                wide = stamps[i] - stamps[i - 1] > max_gap
                bad |= wide
                self.gaps += int(np.count_nonzero(np.diff(stamps) > max_gap))
        bad = np.convolve(bad, np.ones(2 * int(margin_s * rate_hz) + 1), mode="same") > 0
        self.left_out = float(np.count_nonzero(bad[self._keep]) * self._keep.step * self.h)
        self._valid = ~bad[self._keep]
        q, dq, ddq = self._kinematics(record.t, record.q)
        self.link = self._filter(regressor(q, dq, ddq, v_eps, lumped=True).reshape(2, n, -1), axis=1)
        self.drive = None
        if record.th is not None:
            th, dth, ddth = self._kinematics(record.t if record.t_th is None else record.t_th, record.th)
            self.drive = self._filter(np.stack([np.column_stack([ddth[:, j], dth[:, j], th[:, j] - q[:, j],
                                                                 dth[:, j] - dq[:, j]]) for j in range(2)]), axis=1)

    def _kinematics(self, stamps, x):
        x = signal.sosfiltfilt(self._pre, _interp(self.t, stamps, np.asarray(x, float)), axis=0)
        dx = np.gradient(x, self.h, axis=0)
        return x, dx, np.gradient(dx, self.h, axis=0)

    def _filter(self, x, axis=0):
        """The main low-pass, trimmed and decimated along ``axis``."""
        y = signal.sosfiltfilt(self._sos, x, axis=axis)
        return y[:, self._keep] if axis == 1 else y[self._keep]

    def equations(self, shift: float = 0.0) -> Equations:
        r = self.record
        tau = self._filter(_interp(self.t + shift, r.t if r.t_tau is None else r.t_tau, np.asarray(r.tau, float)))
        return Equations(self.t[self._keep], tau, self.link, self.drive).part(self._valid)


def _wls(a: np.ndarray, y: np.ndarray, joints: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Weighted least squares of ``a x = y`` whose rows are ``joints`` blocks of equal length:
    each block weighted by 1 / its residual's std in an unweighted pass. Returns ``x``, its
    standard errors and the weights per row."""
    x0 = linalg.lstsq(a, y)[0]
    blocks = np.split(y - a @ x0, joints)
    w = np.concatenate([np.full(len(b), 1.0 / max(np.std(b), 1e-12)) for b in blocks])
    aw, yw = a * w[:, None], y * w
    x, _, rank, _ = linalg.lstsq(aw, yw)
    if rank < a.shape[1]:
        raise ValueError(f"the regressor has rank {rank} of {a.shape[1]}: the run does not excite every "
                         "parameter (a richer excitation is needed)")
    dof = max(len(y) - a.shape[1], 1)
    sigma2 = float(np.sum((yw - aw @ x) ** 2)) / dof
    cov = sigma2 * linalg.inv(aw.T @ aw)
    return x, np.sqrt(np.diag(cov)), w


def condition(a: np.ndarray) -> float:
    """The condition number of ``a`` with its columns scaled to unit norm (units aside)."""
    norms = np.linalg.norm(a, axis=0)
    return float(np.linalg.cond(a / np.where(norms > 0, norms, 1.0)))


def _fit(e: Equations) -> tuple:
    """``(link x, link errors, drive list or None, predict)`` on ``e``; ``predict(equations)`` is
    the model's motor torque (K, 2)."""
    lumped = e.drive is None
    if lumped:
        drive = None
        tau_link = e.tau
    else:
        drive = [Estimate(DRIVE, *_wls(e.drive[j], e.tau[:, j], 1)[:2]) for j in range(2)]
        tau_link = e.tau - _motor(e, drive)
    x, err, _ = _wls(e.regressor(lumped), tau_link.T.ravel(), 2)

    def predict(p: Equations) -> np.ndarray:
        link = (p.regressor(lumped) @ x).reshape(2, -1).T
        return link if lumped else link + _motor(p, drive)
    return x, err, drive, predict


def _motor(e: Equations, drive) -> np.ndarray:
    """``J ddth + Dm dth`` per joint (N m, (K, 2)): the motor's own share of its torque."""
    return np.column_stack([d["J"] * e.drive[j][:, 0] + d["Dm"] * e.drive[j][:, 1] for j, d in enumerate(drive)])


def identify(record: Record, assumed: ArmModel | None = None, cutoff_hz: float = 5.0, fit_fraction: float = 0.75,
             max_shift: float = 0.002, rate_hz: float = 1000.0) -> Identification:
    """Fit the model (see the module). ``assumed`` supplies what a run cannot tell (default our
    reference arm): without motor angles ``J1``, ``Dm``, ``Ks``, ``Ds``; always ``v_eps`` and
    the link lengths (for payloads). ValueError when the run cannot be identified from."""
    assumed = assumed or ArmModel.reference()
    experiment = Experiment(record, assumed.cable.v_eps, cutoff_hz, rate_hz=rate_hz)
    best = None
    for shift in np.arange(-max_shift, max_shift + 1e-12, 0.25e-3):
        e = experiment.equations(float(shift))
        n_fit = int(fit_fraction * len(e.t))
        if len(e.t) - n_fit < 50 or n_fit < 200:
            raise ValueError(f"{len(e.t)} samples after filtering: too few to fit and hold some out")
        fit, held = e.part(slice(0, n_fit)), e.part(slice(n_fit, None))
        x, err, drive, predict = _fit(fit)
        residual = float(np.sum(((predict(fit) - fit.tau) / np.std(fit.tau, axis=0)) ** 2))
        if best is None or residual < best[0]:
            best = (residual, float(shift), fit, held, x, err, drive, predict)
    _, shift, fit, held, x, err, drive, predict = best
    predicted = predict(held)
    rmse = np.sqrt(np.mean((predicted - held.tau) ** 2, axis=0))
    share = rmse / np.sqrt(np.mean(held.tau**2, axis=0))
    lumped = drive is None
    link = Estimate(LUMPED if lumped else RIGID, x, err)
    model, taken = _model(link, drive, assumed)
    return Identification(model, link, drive, taken, condition(fit.regressor(lumped)), rmse.tolist(), share.tolist(),
                          shift, {"t": held.t - held.t[0], "measured": held.tau, "predicted": predicted}, len(fit.t),
                          experiment.gaps, experiment.left_out)


def _model(link: Estimate, drive, assumed: ArmModel) -> tuple[ArmModel, dict]:
    """The identified :class:`ArmModel` and the parameters taken from ``assumed``."""
    c = assumed.cable
    if drive is None:
        j1, dm = c.J[0], c.Dm
        base = dict(p1=link["p1+J1"] - j1, **{k: link[k] for k in BASE[1:]})
        cable = replace(c, J=(j1, link["J2"]), Fc=(link["Fc1"], link["Fc2"]),
                        Fv=tuple(max(link[f"Fv{i + 1}+Dm{i + 1}"] - dm[i], 0.0) for i in range(2)))
        taken = {"J1": j1, "Dm": list(dm), "Ks": list(c.Ks), "Ds": list(c.Ds)}
    else:
        base = {k: link[k] for k in BASE}
        cable = replace(c, **{k: tuple(d[k] for d in drive) for k in DRIVE}, Fc=(link["Fc1"], link["Fc2"]),
                        Fv=(link["Fv1"], link["Fv2"]))
        taken = {}
    try:
        arm = BaseArm(**base, lengths=assumed.arm.lengths)
    except ValueError as exc:
        raise ValueError(f"the identified link inertia is not physical: {exc}") from None
    for k in DRIVE:
        low = min(getattr(cable, k))
        if low < 0 or (low == 0 and k in ("J", "Ks")):
            raise ValueError(f"the identified {k} = {list(getattr(cable, k))} is not physical")
    return ArmModel(arm, cable), taken


def report(r: Identification) -> str:
    """The parameters with their standard errors, the fit's figures, what was assumed."""
    lines = [f"{'parameter':<10} {'value':>11} {'std error':>11} {'':>7}"]

    def row(name, v, e):
        rel = f"{100 * e / abs(v):6.2f} %" if v else "     - "
        lines.append(f"{name:<10} {v:>11.5g} {e:>11.3g} {rel}")

    for name, v, e in zip(r.link.names, r.link.values, r.link.errors):
        row(name, v, e)
    for j, d in enumerate(r.drive or ()):
        for name, v, e in zip(d.names, d.values, d.errors):
            row(f"{name}{j + 1}", v, e)
    lines.append(f"condition number of the link regressor (columns scaled): {r.condition:.3g}")
    held = ", ".join(f"{x:.4g} N m ({100 * f:.1f} %)" for x, f in zip(r.validation_rmse, r.validation_share))
    lines.append(f"held-out torque RMSE: {held} (joint 1, 2; share of the held-out torque's RMS)")
    lines.append(f"torque taken {1e3 * r.shift:+.2f} ms from its stamps; {r.samples} samples fitted")
    if r.gaps:
        lines.append(f"{r.gaps} gaps of over 20 ms in the recording: {r.left_out:.1f} s of the run left out around them")
    if r.assumed:
        lines.append("no motor angles recorded: taken from the assumed model, not identified: "
                     + ", ".join(f"{k} = {v}" for k, v in r.assumed.items()))
    return "\n".join(lines)


def plot(r: Identification, path) -> "object":
    """Measured and predicted torque over the held-out part, one panel per joint (PNG)."""
    from pathlib import Path

    from matplotlib.figure import Figure

    h = r.held_out
    fig = Figure(figsize=(10, 5.8))
    axes = fig.subplots(2, 1, sharex=True)
    for j, ax in enumerate(axes):
        ax.plot(h["t"], h["measured"][:, j], "k", lw=1.0, label="measured (filtered)")
        ax.plot(h["t"], h["predicted"][:, j], "C1--", lw=1.0,
                label=f"model: RMSE {r.validation_rmse[j]:.3g} N m ({100 * r.validation_share[j]:.1f} %)")
        ax.set_ylabel(f"tau{j + 1} (N m)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="upper right")
    axes[-1].set_xlabel("t (s) from the start of the held-out part")
    fig.suptitle("identification: motor torque measured and predicted, held-out part of the run")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    return path

