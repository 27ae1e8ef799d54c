"""Gain specifications and their validation: one source for core, YAML and ROS parameters.

A gain set is a mapping from name to a per-joint array. Each controller declares its gains
as :class:`GainSpec` rows; :func:`validate` turns user input (scalars broadcast, lists of one
value per joint) into float arrays or raises :class:`ParameterError` naming the offender.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping

import numpy as np

from .errors import ParameterError


@dataclass(frozen=True)
class GainSpec:
    """One per-joint gain: ``low < value < high`` (open ends) or ``<=`` (closed ends).

    ``live`` False: a change steps the law's output however small the error (the state holds
    signals made with the old value), so it is applied only while the law is not running.
    """

    name: str
    low: float
    high: float
    unit: str
    doc: str
    low_closed: bool = False
    high_closed: bool = False
    live: bool = True

    def allowed(self) -> str:
        lo = f"[{self.low:g}" if self.low_closed else f"({self.low:g}"
        hi = f"{self.high:g}]" if self.high_closed else f"{self.high:g})"
        return f"allowed {lo}, {hi} {self.unit}".rstrip()

    def contains(self, v: np.ndarray) -> np.ndarray:
        lo = v >= self.low if self.low_closed else v > self.low
        hi = v <= self.high if self.high_closed else v < self.high
        return np.isfinite(v) & lo & hi


def positive(name, unit, doc):
    return GainSpec(name, 0.0, np.inf, unit, doc)


def non_negative(name, unit, doc):
    return GainSpec(name, 0.0, np.inf, unit, doc, low_closed=True)


def fraction(name, doc, unit=""):
    return GainSpec(name, 0.0, 1.0, unit, doc)


def order(name, doc):
    """A fractional order in [0.001, 0.999]: the operator's tail is checked to hold there."""
    return GainSpec(name, 1e-3, 1.0 - 1e-3, "", doc, low_closed=True, high_closed=True)


def exponent(name, doc):
    """The exponent b of ``sig(e)^b`` in a fractional memory: not live (see GainSpec)."""
    return GainSpec(name, 0.0, 1.0, "", doc, live=False)


def validate(specs: tuple[GainSpec, ...], values: Mapping, n_joints: int) -> dict[str, np.ndarray]:
    """Check a whole gain set; return ``{name: float array of shape (n_joints,)}``.

    Every spec must be given (scalar or one value per joint) and nothing else.
    """
    known = {s.name for s in specs}
    for name in values:
        if name not in known:
            raise ParameterError(name, values[name], f"unknown; expected one of {sorted(known)}")
    out = {}
    for spec in specs:
        if spec.name not in values:
            raise ParameterError(spec.name, None, f"missing; {spec.allowed()}, one per joint")
        raw = values[spec.name]
        try:
            v = np.array(raw, dtype=float)
        except (TypeError, ValueError):
            raise ParameterError(spec.name, raw, f"not a number; {spec.allowed()}") from None
        if v.ndim == 0 or v.shape == (1,):
            v = np.full(n_joints, float(v.item()))
        if v.shape != (n_joints,):
            raise ParameterError(spec.name, raw, f"needs 1 or {n_joints} values (one per joint)")
        bad = ~spec.contains(v)
        if bad.any():
            j = int(np.argmax(bad))
            raise ParameterError(f"{spec.name}[{j}]", float(v[j]), spec.allowed())
        v.setflags(write=False)
        out[spec.name] = v
    return out
