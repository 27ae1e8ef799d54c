"""Fast terminal sliding mode reaching law ``ds = -K1 s - K2 sig(s)^gamma``, 0 < gamma < 1.

Continuous (no sign function), and by Lemma 2 of the paper ``|s|`` reaches zero from ``s_0``
within ``ln(1 + K1 |s_0|^(1 - gamma) / K2) / (K1 (1 - gamma))`` seconds. Sampled every dt the
law holds ``|s|`` in a band of about ``(K2 dt)^(1 / (1 - gamma))`` instead of exactly zero.
"""

from __future__ import annotations

import numpy as np

from .manifold import sig


def reaching_term(s: float, k1: float, k2: float, gamma: float) -> float:
    """``K1 s + K2 sig(s)^gamma`` of one joint: what the control adds so that ``ds``
    follows the law."""
    return k1 * s + k2 * sig(s, gamma)


def settling_time_bound(s0, k1, k2, gamma):
    """Lemma 2: upper bound (s) on the time for ``|s|`` to reach zero from ``s0``."""
    s0 = np.abs(np.asarray(s0, float))
    return np.log1p(k1 * s0 ** (1.0 - gamma) / k2) / (k1 * (1.0 - gamma))


def discrete_band(k2, gamma, dt):
    """Size of the band |s| settles in when the law is sampled every dt (order of magnitude)."""
    return (k2 * dt) ** (1.0 / (1.0 - gamma))
