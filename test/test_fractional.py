"""Streaming GL operators against closed forms and against the exact full-history sum."""

import numpy as np
import pytest
from scipy.special import gamma

from cfontsm_ros.control.fractional import Derivative, GrunwaldLetnikov, Integral, gl_weight_exact, gl_weights


def stream(op, x):
    x = np.asarray(x, float)
    x = x[:, None] if x.ndim == 1 else x
    return np.array([op.step(xi) for xi in x])


def exact_gl(x, order, dt):
    """Full-history GL of a 1-D signal, O(N^2) by convolution (small N only)."""
    return np.convolve(gl_weights(order, len(x)), x)[: len(x)] * dt**-order


def power_law_error(kind, a, k, dt):
    t = np.arange(int(round(1.0 / dt)) + 1) * dt
    op = Derivative(a, dt) if kind == "D" else Integral(a, dt)
    order = a if kind == "D" else -a
    y = stream(op, t**k)[-1, 0]
    exact = gamma(k + 1) / gamma(k + 1 - order)  # D^order t^k at t = 1
    return abs(y - exact) / exact


@pytest.mark.parametrize("kind,a", [("D", 0.3), ("D", 0.7), ("I", 0.4), ("I", 0.9)])
@pytest.mark.parametrize("k", [1.0, 2.0])
def test_power_law_first_order(kind, a, k):
    e1, e2 = power_law_error(kind, a, k, 1e-3), power_law_error(kind, a, k, 5e-4)
    assert e1 < 2e-3
    assert 1.9 < e1 / e2 < 2.1  # first order: halving dt halves the error


def test_integral_of_constant_600_s():
    dt, steps = 1e-3, 600_000
    b = np.array([0.4, 0.9])
    op = Integral(b, dt, 2)
    one = np.ones(2)
    checkpoints = {60_000, 300_000, steps}
    for k in range(1, steps + 1):
        y = op.step(one)
        if k in checkpoints:
            t = (k - 1) * dt  # first sample at t = 0
            exact = t**b / gamma(1 + b)
            # GL of a constant: h^b Gamma(k+b) / (Gamma(b+1) Gamma(k)), relative O(1/k)
            np.testing.assert_allclose(y, exact, rtol=2e-5)


def test_steady_state_sine():
    w, t_end = 2 * np.pi, 31.0
    for dt in (1e-3, 5e-4):
        t = np.arange(int(round(t_end / dt))) * dt
        sel = t >= 30.0
        d = stream(Derivative(0.5, dt), np.sin(w * t))[sel, 0]
        i = stream(Integral(0.6, dt), np.cos(w * t))[sel, 0]
        d_ss = w**0.5 * np.sin(w * t[sel] + 0.5 * np.pi / 2)
        i_ss = w**-0.6 * np.cos(w * t[sel] - 0.6 * np.pi / 2)
        err_d = np.max(np.abs(d - d_ss)) / w**0.5
        err_i = np.max(np.abs(i - i_ss)) / w**-0.6
        assert err_d < 2.5e-3 * dt / 1e-3 + 3e-4 and err_i < 2.5e-3 * dt / 1e-3 + 3e-4, (dt, err_d, err_i)


@pytest.mark.parametrize("order", [-0.95, -0.5, -0.05, 0.05, 0.5, 0.95])
def test_matches_full_history_gl(order):
    rng = np.random.default_rng(1)
    dt, n = 1e-3, 6000
    x = np.cumsum(rng.normal(size=n)) * 0.05 + rng.normal(size=n) * 0.1
    op = GrunwaldLetnikov([order], dt, window=4)  # short window: the tail does the work
    y = stream(op, x)[:, 0]
    ref = exact_gl(x, order, dt)
    scale = np.convolve(np.abs(gl_weights(order, n)), np.abs(x))[:n] * dt**-order
    assert np.max(np.abs(y - ref) / scale) < op.tol


def test_rate_is_first_difference_and_next_order():
    rng = np.random.default_rng(2)
    dt, n = 1e-3, 3000
    x = np.sin(np.linspace(0, 20, n)) + 0.01 * rng.normal(size=n)
    op = GrunwaldLetnikov([0.4, -0.3], dt, window=8)
    ys, rates = [], []
    for xi in x:
        ys.append(op.step([xi, xi]))
        rates.append(op.rate)
    ys, rates = np.array(ys), np.array(rates)
    np.testing.assert_allclose(rates[1:], np.diff(ys, axis=0) / dt, rtol=1e-9, atol=1e-6)
    ref = exact_gl(x, 1.4, dt)
    assert np.max(np.abs(rates[:, 0] - ref)) < 1e-5 * np.max(np.abs(ref))


def test_set_orders_keeps_history():
    rng = np.random.default_rng(3)
    dt, x = 1e-3, rng.normal(size=2000)
    op = GrunwaldLetnikov([0.3], dt, window=8)
    stream(op, x[:-1])
    op.set_orders([0.8])
    y = op.step([x[-1]])[0]
    assert y == pytest.approx(exact_gl(x, 0.8, dt)[-1], rel=1e-5)


def test_advance_ahead_changes_nothing():
    """advance() after a step (once or twice, and before a change of orders) gives the same
    outputs and rates, to the bit, as the step doing it itself."""
    rng = np.random.default_rng(5)
    x = rng.normal(size=(300, 2)).tolist()
    ahead, lazy = GrunwaldLetnikov([-0.4, 0.7], 1e-3, window=8), GrunwaldLetnikov([-0.4, 0.7], 1e-3, window=8)
    for k, xk in enumerate(x):
        if k == 150:
            ahead.set_orders([-0.6, 0.2], scale=[2.0, 0.5])
            lazy.set_orders([-0.6, 0.2], scale=[2.0, 0.5])
        assert ahead.step_with_rate(xk) == lazy.step_with_rate(xk)
        ahead.advance()
        if k % 7 == 0:
            ahead.advance()
    ahead.reset()
    lazy.reset()
    assert ahead.step_with_rate(x[0]) == lazy.step_with_rate(x[0])


def test_reset_and_independent_signals():
    op = Derivative([0.2, 0.6], 1e-3, 2)
    a = stream(op, np.column_stack([np.ones(50), np.arange(50.0)]))
    op.reset()
    b = stream(op, np.column_stack([np.ones(50), np.arange(50.0)]))
    np.testing.assert_array_equal(a, b)
    single = stream(Derivative(0.6, 1e-3), np.arange(50.0))[:, 0]
    np.testing.assert_allclose(a[:, 1], single, rtol=1e-12)


def test_returned_arrays_are_not_reused():
    op = Integral(0.5, 1e-3, 1)
    first = op.step([1.0])
    op.step([1.0])
    assert first[0] == pytest.approx(1e-3**0.5)


def test_tail_weights_accurate_to_horizon():
    from cfontsm_ros.control.fractional import _tail
    j = np.geomspace(32, 2**34, 500)
    for order in (-0.9, 0.9):
        r, c = _tail(order, 32, 1e-6, 2**34)
        approx = np.exp(np.outer(j, np.log(r))) @ c
        assert np.max(np.abs(approx / gl_weight_exact(order, j) - 1)) <= 1e-6


def test_tail_check_rejects_a_tail_off_by_more_than_tol():
    """The check every new order passes: the tail as built passes; one off by 3 tol fails, and
    so does an integral's with its slow lumped mode off by 0.2 %, which shows only beyond
    j = 10^8 (a day at 1 kHz)."""
    from cfontsm_ros.control.fractional import _check_tail, _tail
    for order in (-0.6, 0.4):
        _, c = _tail(order, 32, 1e-6, 2**34)
        _check_tail(order, c, 32, 1e-6, 2**34)
        slow = c.copy()
        slow[0] *= 1.002
        for bad in (c * (1 + 3e-6), slow) if order < 0 else (c * (1 + 3e-6),):
            with pytest.raises(ValueError, match="misses tol"):
                _check_tail(order, bad, 32, 1e-6, 2**34)


def test_setting_what_is_set_builds_nothing():
    op = GrunwaldLetnikov([0.3, -0.4], 1e-3, scale=[2.0, 1.0])
    coef = op._coef
    op.set_orders([0.3, -0.4], scale=[2.0, 1.0])
    assert op._coef is coef
    op.set_orders([0.3, -0.4], scale=[2.0, 1.5])
    assert op._coef is not coef


@pytest.mark.parametrize("bad", [0.0, 1.0, -0.1, 1.5, np.nan])
def test_order_out_of_range_rejected(bad):
    with pytest.raises(ValueError, match="order"):
        Derivative(bad, 1e-3)
    with pytest.raises(ValueError, match="order"):
        Integral(bad, 1e-3)
