"""Fractional-order nonsingular terminal sliding manifolds (eq. 10 and its one-term forms).

Per joint, with ``e = q_d - q`` (rad), ``de`` (rad/s) and ``sig(x)^b = |x|^b sign(x)``::

    s = de + a1 D^l1[sig(e)^b1 - sig(e_0)^b1] + a2 D^(l2 - 1)[sig(e)^b2]       (rad/s)

``D^(l2 - 1)`` is the fractional integral of order ``1 - l2``. The derivative term subtracts
its value at the first sample after :meth:`reset` (the Caputo form): a Riemann–Liouville
derivative of a nonzero initial error starts with ``e_0^b1 dt^-l1`` and its rate with
``dt^-(l1+1)``, a torque spike at enable. Either term may be absent (``a = None``), giving the
earlier FONTSM with only the integral term or the one with only the derivative term.

:meth:`update` also returns ``v = a1 D^(l1+1)[.] + a2 D^l2[.]`` so that ``ds = dde + v``. Both
come from the same :class:`GrunwaldLetnikov` state, so ``v`` is exactly the first difference of
the fractional part of ``s`` over dt.

Changing gains keeps the fractional memory: new orders re-weigh the same history; new
exponents b apply to samples from then on (the stored history of ``sig(e)^b`` is kept).
"""

from __future__ import annotations

import math

import numpy as np

from .fractional import GrunwaldLetnikov


def sig(x: float, b: float) -> float:
    """``|x|^b sign(x)`` of one number."""
    return math.copysign(abs(x) ** b, x)


class Manifold:
    """One bank of fractional operators for both terms of all n joints.

    Per-joint sequences of floats in, lists of floats out (a loop over a few joints in plain
    Python; the bank's sums are numpy).
    """

    def __init__(self, n: int, dt: float, *, a1=None, l1=None, b1=None,
                 a2=None, l2=None, b2=None):
        self.n = n
        self._derivative = a1 is not None
        self._integral = a2 is not None
        if not (self._derivative or self._integral):
            raise ValueError("a manifold needs a derivative term, an integral term or both")
        self._bank = GrunwaldLetnikov(self._orders(l1, l2), dt, scale=self._per_input(a1, a2))
        self._joint = [k % n for k in range(self._bank.n)]  # joint of each operator input
        self._e0 = None
        self.set_gains(a1=a1, l1=l1, b1=b1, a2=a2, l2=l2, b2=b2)

    def _per_input(self, derivative, integral):
        """One value per operator input: the derivative term's joints, then the integral's."""
        return np.concatenate([np.asarray(derivative, float)] * self._derivative +
                              [np.asarray(integral, float)] * self._integral)

    def _orders(self, l1, l2):
        return self._per_input(l1, np.asarray(l2, float) - 1.0)  # D^(l2-1): an integral

    def set_gains(self, *, a1=None, l1=None, b1=None, a2=None, l2=None, b2=None) -> None:
        """Set all gains of the terms this manifold has (arrays of n); the memory is kept."""
        self._bank.set_orders(self._orders(l1, l2), scale=self._per_input(a1, a2))
        self._b = self._per_input(b1, b2).tolist()
        self._set_offset()

    def _set_offset(self) -> None:
        """Caputo offset ``sig(e_0)^b1`` on the derivative inputs, zero on the integral ones."""
        self._offset = [0.0] * self._bank.n
        if self._derivative and self._e0 is not None:
            self._offset[:self.n] = [sig(e, b) for e, b in zip(self._e0, self._b)]
        self._inputs = list(zip(self._joint, self._b, self._offset))

    def reset(self) -> None:
        self._bank.reset()
        self._e0 = None

    def advance(self) -> None:
        """The next update's work that needs no new error (:meth:`GrunwaldLetnikov.advance`)."""
        self._bank.advance()

    def update(self, e, de) -> tuple[list, list]:
        """Advance one period; return ``(s, v)`` with ``ds = dde + v`` (rad/s, rad/s^2)."""
        if self._e0 is None:
            self._e0 = list(e)
            self._set_offset()
        y, rate = self._bank.step_with_rate([sig(e[j], b) - off for j, b, off in self._inputs])
        if self._derivative and self._integral:
            n = self.n
            y = [a + b for a, b in zip(y[:n], y[n:])]
            rate = [a + b for a, b in zip(rate[:n], rate[n:])]
        return [d + x for d, x in zip(de, y)], rate
