"""Whether a computer holds a control loop at a rate: the verdict on measured figures.

The figures come from a short run of a stand-in for the stack (``cfontsm check``,
:mod:`cfontsm_ros.tools.check`): a steady timer at the rate running the control law each tick
and sending a JointState to a second process that sends it back. The rules:

- **rate**: the timer reaches at least :data:`MIN_RATE_SHARE` of the rate, its period's p99 is
  at most :data:`MAX_PERIOD_P99` periods (at most 1 % of ticks later than that), and the law's
  compute per tick is at most :data:`COMPUTE_SHARE` of the period at p99 (the rest is the
  messages' and the other nodes'), and at most :data:`MAX_LOST_SHARE` of the joint states
  fail to come back (superseded before the second process read them: it ran a period late);
  with a bridge cycling in the second process (``--can``), it too reaches
  :data:`MIN_RATE_SHARE` of the rate and ends running (no fault);
- **state timeout**: a joint state is at most ``rtt_max / 2 + period_max + period`` old when a
  tick takes it (one way to the controller, the plant's period, the timer's worst lateness);
  the timeout must be longer than that, and twice that (at least five periods, rounded up to
  5 ms) is recommended.

Rates are tried from the configured one down through :data:`RATES` (all exact CiA 402
interpolation periods).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

RATES = (1000.0, 500.0, 250.0)  # Hz: the rate bands that have gains (config.RATE_BANDS)
MIN_RATE_SHARE = 0.97
MAX_PERIOD_P99 = 2.0   # periods
COMPUTE_SHARE = 0.5
MAX_LOST_SHARE = 0.05  # joint states superseded before the second process read them (depth 1)


@dataclass
class Probe:
    """What one short run at ``rate_hz`` measured (Hz, ms, µs as named)."""

    rate_hz: float
    achieved_hz: float
    period_p99_ms: float
    period_max_ms: float
    compute_p50_us: float
    compute_p99_us: float
    rtt_p50_ms: float
    rtt_p99_ms: float
    rtt_max_ms: float
    lost: int = 0        # pings that came back no more
    sent: int = 0
    extra: dict = field(default_factory=dict)  # the bridge cycle's figures (--can): bridge_rate_hz, ...

    @property
    def period_s(self) -> float:
        return 1.0 / self.rate_hz


@dataclass
class Verdict:
    rate_fits: bool
    why: list[str]               # what did not fit, in words (empty when it fits)
    oldest_state_s: float        # how old a joint state can be when a tick takes it, here
    recommended_timeout_s: float


def judge(p: Probe) -> Verdict:
    """The verdict on one probe (see the module docstring for the rules)."""
    why = []
    share = p.achieved_hz / p.rate_hz
    if share < MIN_RATE_SHARE:
        why.append(f"the timer reached {p.achieved_hz:.0f} of {p.rate_hz:g} Hz ({share:.1%}, needs "
                   f"{MIN_RATE_SHARE:.0%})")
    if p.period_p99_ms > MAX_PERIOD_P99 * 1e3 * p.period_s:
        why.append(f"period p99 {p.period_p99_ms:.2f} ms, over {MAX_PERIOD_P99:g} periods")
    budget_us = COMPUTE_SHARE * p.period_s * 1e6
    if p.compute_p99_us > budget_us:
        why.append(f"the law took {p.compute_p99_us:.0f} µs at p99, over {budget_us:.0f} µs "
                   f"({COMPUTE_SHARE:.0%} of the period)")
    if p.sent and p.lost > MAX_LOST_SHARE * p.sent:
        why.append(f"{p.lost} of {p.sent} joint states did not come back")
    if "bridge_mode" in p.extra:  # a bridge cycled beside (--can)
        bridge = p.extra.get("bridge_rate_hz", 0.0)
        if bridge < MIN_RATE_SHARE * p.rate_hz:
            why.append(f"the bridge cycled at {bridge:.0f} of {p.rate_hz:g} Hz (needs {MIN_RATE_SHARE:.0%})")
        if p.extra.get("bridge_mode") != "running":
            why.append(f"the bridge ended {p.extra.get('bridge_mode')}, not running")
    oldest = 0.5 * p.rtt_max_ms * 1e-3 + p.period_max_ms * 1e-3 + p.period_s
    recommended = max(5.0 * p.period_s, 2.0 * oldest)
    return Verdict(not why, why, oldest, math.ceil(recommended / 0.005 - 1e-9) * 0.005)


def candidate_rates(configured: float) -> list[float]:
    """The configured rate, then each of :data:`RATES` below it."""
    return [configured] + [r for r in RATES if r < configured]
