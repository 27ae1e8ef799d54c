"""Streaming Grünwald–Letnikov fractional derivatives and integrals with bounded cost.

One sample in, one value out, vectorised over n signals sampled every ``dt`` seconds::

    D^a x(t_k) ~ dt^-a * sum_{j=0..k} w_j x_{k-j},  w_0 = 1,  w_j = w_{j-1} (1 - (a + 1) / j)

(``a > 0`` a derivative, ``a < 0`` the integral of order ``-a``; applied to raw samples from
``t_0`` this is the Riemann–Liouville form, first-order accurate in ``dt``).

The full sum costs O(k) per step. Here the newest ``window`` weights are applied exactly and
the tail ``j >= window`` uses a sum of exponentials, ``w_j ~ sum_i c_i exp(-s_i j)``, so each
step costs O(window + m) whatever the run time. The expansion comes from the exact identity
(j >= 1, Beta integral, t = exp(-s))::

    w_j = -(sin(pi a) / pi) * Int_0^inf exp(-s (j - a)) (1 - exp(-s))^a ds

discretised with the trapezoidal rule in ``u = ln s`` (step h, error ~ exp(-pi^2 / h), as in
McLean, "Exponential sum approximations for t^-beta", 2018). Nodes slower than
``s_c = tol / horizon`` are lumped into one mode; that costs at most ``j s_c <= tol`` for
``j <= horizon``. Every ``w_j`` with ``window <= j <= horizon`` is within relative ``tol`` of the
exact weight (checked when the coefficients are built), so the output deviates from the exact
full-history GL value by at most ``tol * dt^-a * sum_j |w_j| |x_{k-j}|``. With the defaults
(tol 1e-6, horizon 2^34 samples) that holds for 198 days at 1 kHz, with m = 79 modes.
The check uses the rates as rounded to float64 (``exp(-s)`` is 1.0 for s < 1.1e-16), which
is what limits the horizon.

Unlike short-memory truncation, which loses an unbounded part of an integral
(``(t^b - L^b) / Gamma(1 + b)`` for a constant input), nothing is forgotten here.

The exponential grid does not depend on the order, so :meth:`GrunwaldLetnikov.set_orders`
changes the orders and keeps the history exactly.

Only ``w_0 x_k`` needs the new sample. :meth:`GrunwaldLetnikov.advance` does the rest of the
next step beforehand (the history's sum, the tail's decay), so that a control loop can run it
after its output has left and keep the sample-to-output path free of it; a step does it first
if it was not called.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
from scipy.special import gamma, poch

DEFAULT_WINDOW = 32
DEFAULT_TOL = 1e-6
DEFAULT_HORIZON = 2**34


def gl_weights(order: float, count: int) -> np.ndarray:
    """The first ``count`` Grünwald–Letnikov weights ``w_j`` of ``order`` (exact recursion)."""
    w = np.empty(count)
    w[0] = 1.0
    j = np.arange(1, count)
    w[1:] = np.cumprod(1.0 - (order + 1.0) / j)
    return w


def gl_weight_exact(order: float, j: np.ndarray) -> np.ndarray:
    """``w_j = Gamma(j - a) / (Gamma(-a) Gamma(j + 1))`` for j >= 1, accurate for huge j."""
    j = np.asarray(j, dtype=float)
    return 1.0 / (poch(j - order, 1.0 + order) * gamma(-order))


@lru_cache(maxsize=8)
def _grid(window: int, tol: float, horizon: int) -> tuple[np.ndarray, float]:
    """Nodes ``s_i`` (ascending; index 0 is the lumped slow mode) and the step h in ln s."""
    h = 9.2 / (np.log(1.0 / tol) + 5.5)  # err ~ exp(4.1 - 9.2 / h), measured over |a| <= 0.999
    u_min = np.log(tol / horizon)
    u_max = np.log((np.log(1.0 / tol) + 10.0) / window)  # exp(-s window) negligible beyond
    u = u_min + h * np.arange(int(np.ceil((u_max - u_min) / h)) + 1)
    # Index 0: one slow mode standing for every node below u_min (order-independent rate).
    return np.exp(np.concatenate(([u_min - h], u))), h


def mode_rates(window: int = DEFAULT_WINDOW, tol: float = DEFAULT_TOL, horizon: int = DEFAULT_HORIZON) -> np.ndarray:
    """The tail modes' decay per sample, ``r_i = exp(-s_i)``: the same for every order."""
    return np.exp(-_grid(window, tol, horizon)[0])


@lru_cache(maxsize=64)
def _tail(order: float, window: int, tol: float, horizon: int) -> tuple[np.ndarray, np.ndarray]:
    """Rates ``r_i = exp(-s_i)`` and coefficients ``c_i`` with ``w_j ~ sum_i c_i r_i^j``."""
    s, h = _grid(window, tol, horizon)
    pref = -np.sin(np.pi * order) / np.pi
    c = pref * h * s * np.exp(order * s) * (-np.expm1(-s)) ** order
    # Lumped mode: the trapezoid nodes u_min - h, u_min - 2h, ... summed in closed form
    # (there s << 1, so the integrand is s^(1 + a) to rounding).
    q = np.exp(-h * (1.0 + order))
    c[0] = pref * h * s[0] ** (1.0 + order) / (1.0 - q)
    _check_tail(order, c, window, tol, horizon)
    return np.exp(-s), c


@lru_cache(maxsize=8)
def _check_points(window: int, tol: float, horizon: int) -> tuple[np.ndarray, np.ndarray]:
    """Where the tail is checked, ``j``, and ``r_i^j`` there, with the rates as rounded to
    float64 (what the recursion really uses). Order-independent: built once per grid, so a
    new order's check costs a matrix-vector product."""
    j = np.unique(np.concatenate((
        np.arange(window, 8 * window),
        np.round(np.geomspace(window, horizon, 2000)),
    )))
    log_r = np.log(np.exp(-_grid(window, tol, horizon)[0]))
    powers = np.exp(np.outer(j, log_r))
    j.flags.writeable = powers.flags.writeable = False  # cached: shared by every check
    return j, powers


def _check_tail(order, c, window, tol, horizon):
    j, powers = _check_points(window, tol, horizon)
    err = np.max(np.abs(powers @ c / gl_weight_exact(order, j) - 1.0))
    if not err <= tol:
        raise ValueError(f"exponential tail of order {order} misses tol {tol}: {err:.3g}")


def coefficients(order: float, scale: float, dt: float, window: int = DEFAULT_WINDOW,
                 tol: float = DEFAULT_TOL, horizon: int = DEFAULT_HORIZON) -> np.ndarray:
    """One signal's weights, shape (2, 1 + window + m): row 0 gives the output, row 1 the rate,
    each as a dot product with the signal's state ``[x_out, window oldest..newest, z_1..z_m]``
    (x_out the sample that left the window last step, z_i the tail modes, see
    :class:`GrunwaldLetnikov`); ``scale`` multiplies both."""
    r, c = _tail(order, window, tol, horizon)
    cw = c * r**window  # tail starts at j = window: z_i = sum_m r_i^m x_{k-window-m}
    w = gl_weights(order, window)
    coef = np.zeros((2, 1 + window + r.size))
    # y = sum_j w_j x_{k-j} + sum_i cw_i (r_i z_i + x_out)
    coef[0, 1:window + 1] = w[::-1]
    coef[0, 0] = cw.sum()
    coef[0, window + 1:] = cw * r
    # y_k - y_{k-1} with the same coefficients: window weights differenced, x_out leaves
    dw = np.diff(w, prepend=0.0)
    coef[1, 1:window + 1] = dw[::-1]
    coef[1, 0] = cw.sum() - w[-1]
    coef[1, window + 1:] = cw * (r - 1.0)
    coef[0] *= scale * dt ** -order
    coef[1] *= scale * dt ** (-order - 1.0)
    return coef


class GrunwaldLetnikov:
    """Streaming GL operator on n signals, each with its own order in (-1, 1), order != 0.

    Positive orders are derivatives, negative ones integrals. ``step(x)`` returns
    ``D^a x`` at the newest sample; :attr:`rate` then holds ``D^(a+1) x``, which is exactly the
    first difference of the output divided by dt (so a sliding manifold built from this
    operator and its rate are consistent to rounding). Units: output is input units times
    s^-a; rate is input units times s^-(a+1). The signals share one dense sum, so a non-finite
    sample makes every output non-finite from the next step until :meth:`reset`.
    """

    def __init__(self, orders, dt: float, *, scale=1.0, window: int = DEFAULT_WINDOW,
                 tol: float = DEFAULT_TOL, horizon: int = DEFAULT_HORIZON):
        if not (np.isfinite(dt) and dt > 0):
            raise ValueError(f"dt must be a positive number of seconds, got {dt!r}")
        if int(window) < 2:
            raise ValueError(f"window must be at least 2 samples, got {window!r}")
        if not 0 < tol < 1e-2:
            raise ValueError(f"tol must be in (0, 1e-2), got {tol!r}")
        self.dt = float(dt)
        self.window = int(window)
        self.tol = float(tol)
        self.horizon = int(horizon)
        orders = np.atleast_1d(np.asarray(orders, dtype=float))
        self.n = orders.size
        self._r = mode_rates(self.window, self.tol, self.horizon)
        n, nw, m = self.n, self.window, self._r.size
        # One flat state, laid out so that advance() is five numpy calls on contiguous memory
        # (on a few signals each costs about a microsecond, strided or broadcast ones twice
        # that): [x leaving the window (n) | the window, oldest..newest, n per sample |
        # the tail modes z_i, m per signal]. The newest sample's slot stays zero: its term
        # w_0 x_k is added in plain Python by the step that brings it.
        self._state = st = np.zeros(n + nw * n + n * m)
        self._shift_to, self._shift_from = st[:nw * n - n], st[n:nw * n]
        self._previous, self._leaving = st[nw * n - n:nw * n], st[:n, None]
        self._modes = st[n + nw * n:].reshape(n, m)
        self._rates = np.tile(self._r, (n, 1))
        self._out = np.zeros(2 * n)
        self.orders = self._scale = None
        self.reset()
        self.set_orders(orders, scale)

    def set_orders(self, orders, scale=1.0) -> None:
        """Change the orders (and an output gain per signal, default 1); the history is kept,
        so the next output uses the whole past. Setting what is set already costs nothing."""
        orders = np.broadcast_to(np.asarray(orders, dtype=float), (self.n,)).copy()
        scale = np.broadcast_to(np.asarray(scale, dtype=float), (self.n,)).copy()
        if np.array_equal(orders, self.orders) and np.array_equal(scale, self._scale):
            return
        for a in orders:
            if not (np.isfinite(a) and -1.0 < a < 1.0 and a != 0.0):
                raise ValueError(f"order must be in (-1, 0) or (0, 1), got {a!r}")
        n, nw, m = self.n, self.window, self._r.size
        coef = [coefficients(float(a), float(c), self.dt, nw, self.tol, self.horizon) for a, c in zip(orders, scale)]
        # Rows: outputs, then rates. Signal i's columns in the flat state: its x_out, its
        # entry of each window sample, its modes (dense: the cost grows as n^2, fine for a few).
        matrix = np.zeros((2 * n, self._state.size))
        for i in range(n):
            cols = np.concatenate(([i], n + i + n * np.arange(nw), n + nw * n + i * m + np.arange(m)))
            matrix[i, cols], matrix[n + i, cols] = coef[i]
        self.orders, self._scale, self._coef = orders, scale, matrix  # only once every tail is built
        newest = [nw * n + i for i in range(n)]  # the newest sample's columns: w_0 per signal
        self._w0, self._w0_rate = matrix[:n, newest].diagonal().tolist(), matrix[n:, newest].diagonal().tolist()
        if self._ready:  # advanced already: the history's sum again, with the new weights
            self._sum_history()

    def reset(self) -> None:
        """Forget the history (the signal is taken as zero before the next sample)."""
        self._state[:] = 0.0
        self._last = [0.0] * self.n  # the newest sample, not yet in the state
        self._ready = False
        self.rate = np.zeros(self.n)

    def advance(self) -> None:
        """Prepare the next step: everything but the next sample's own term (the tail's decay,
        the window's shift, the history's sum). Idempotent until that step."""
        if self._ready:
            return
        self._modes *= self._rates  # z_i = r_i z_i + x_out, for the step just taken
        self._modes += self._leaving
        self._shift_to[:] = self._shift_from  # the oldest sample moves to the x_out slot
        self._previous[:] = self._last
        self._sum_history()
        self._ready = True

    def _sum_history(self) -> None:
        """Outputs and rates of the next step but its ``w_0 x_k`` terms: the dense sum over the
        state, whose newest-sample slot is zero."""
        self._history = np.dot(self._coef, self._state, out=self._out).tolist()

    def step(self, x) -> np.ndarray:
        """Take one sample per signal (shape (n,)); return the operator's output (new array)."""
        y, rate = self.step_with_rate(np.broadcast_to(np.asarray(x, dtype=float), (self.n,)).tolist())
        self.rate = np.array(rate)
        return np.array(y)

    def step_with_rate(self, x: list) -> list:
        """As :meth:`step`, for a list of n floats (kept, not copied), returning ``[outputs,
        rates]``, two lists of n floats (what a per-joint loop in plain Python reads fastest).
        No numpy once :meth:`advance` has run (else it runs it first)."""
        if not self._ready:
            self.advance()
        n, h = self.n, self._history
        self._last, self._ready = x, False
        return [[a + w * v for a, w, v in zip(h, self._w0, x)],
                [a + w * v for a, w, v in zip(h[n:], self._w0_rate, x)]]


def _check_order(order):
    order = np.asarray(order, dtype=float)
    if not np.all(np.isfinite(order) & (order > 0.0) & (order < 1.0)):
        raise ValueError(f"order must be in (0, 1), got {order!r}")
    return order


class Derivative(GrunwaldLetnikov):
    """Fractional derivative ``D^order`` (0 < order < 1) of n signals sampled every dt s."""

    def __init__(self, order, dt: float, n: int = 1, **kwargs):
        super().__init__(np.broadcast_to(_check_order(order), (n,)), dt, **kwargs)


class Integral(GrunwaldLetnikov):
    """Fractional integral ``I^order = D^-order`` (0 < order < 1) of n signals every dt s.

    The manifold term ``D^(l - 1)`` is ``Integral(1 - l, ...)``.
    """

    def __init__(self, order, dt: float, n: int = 1, **kwargs):
        super().__init__(-np.broadcast_to(_check_order(order), (n,)), dt, **kwargs)
