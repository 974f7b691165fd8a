"""Savitzky-Golay differentiation against analytic derivatives."""

import numpy as np
import pytest

from standup.evaluate.differentiate import (
    smooth_derivatives,
    uniform_grid,
    window_samples,
)
from standup.io.exceptions import InputError


def test_cubic_motion_is_differentiated_exactly_including_the_ends():
    t = np.arange(0, 1.0 + 1e-12, 0.01)
    q = 0.3 - 0.5 * t + 2.0 * t**2 - 1.5 * t**3
    qs, v, a = smooth_derivatives(q, 0.01, 0.09, 3)
    np.testing.assert_allclose(qs, q, atol=1e-12)
    np.testing.assert_allclose(v, -0.5 + 4.0 * t - 4.5 * t**2, atol=1e-10)
    np.testing.assert_allclose(a, 4.0 - 9.0 * t, atol=1e-8)


def test_sinusoid_derivatives_match_the_analytic_ones():
    t = np.arange(0, 4.0 + 1e-12, 0.01)
    w = 2 * np.pi * 0.5
    q = np.column_stack([0.3 * np.sin(w * t), 0.1 * np.cos(2 * w * t)])
    _, v, a = smooth_derivatives(q, 0.01, 0.09, 3)
    np.testing.assert_allclose(v[:, 0], 0.3 * w * np.cos(w * t), atol=2e-4)
    np.testing.assert_allclose(a[:, 0], -0.3 * w**2 * np.sin(w * t), atol=5e-3)
    np.testing.assert_allclose(v[:, 1], -0.2 * w * np.sin(2 * w * t), atol=2e-3)


def test_noise_on_positions_is_averaged_down_in_the_velocity():
    rng = np.random.default_rng(0)
    t = np.arange(0, 4.0, 0.01)
    noise = rng.normal(0, 1e-3, size=t.size)
    _, v, _ = smooth_derivatives(0.2 * t + noise, 0.01, 0.09, 3)
    naive = np.gradient(0.2 * t + noise, 0.01)
    assert np.std(v - 0.2) < 0.5 * np.std(naive - 0.2)


def test_window_is_odd_and_capped_by_the_samples():
    assert window_samples(0.09, 0.01, 3, 100) == 9
    assert window_samples(0.10, 0.01, 3, 100) % 2 == 1
    assert window_samples(0.5, 0.01, 3, 7) == 7
    with pytest.raises(InputError):
        window_samples(0.09, 0.01, 3, 3)


def test_uniform_grid_spans_the_duration():
    t = uniform_grid(4.0, 0.01)
    assert len(t) == 401 and t[-1] == 4.0 and t[1] == pytest.approx(0.01)


def test_spline_derivatives_are_exact_for_a_cubic_and_keep_a_vibration():
    """Exact derivatives: a cubic is reproduced to rounding, and a 20 Hz vibration sampled at 10 ms
    keeps its analytic acceleration amplitude (no smoothing window averages it away)."""
    from standup.evaluate.differentiate import spline_derivatives

    t = np.linspace(0.0, 2.0, 201)
    q = (0.3 * t**3 - t**2 + 0.5 * t + 0.1)[:, None] * np.ones((1, 3))
    _, v, a = spline_derivatives(t, q)
    np.testing.assert_allclose(v[:, 0], 0.9 * t**2 - 2 * t + 0.5, atol=1e-9)
    np.testing.assert_allclose(a[:, 0], 1.8 * t - 2, atol=1e-8)
    f, amp = 20.0, 0.04
    qv = amp * np.sin(2 * np.pi * f * t)
    _, _, av = spline_derivatives(t, qv[:, None])
    peak = amp * (2 * np.pi * f) ** 2  # 632 rad/s^2
    inner = (t > 0.2) & (t < 1.8)
    assert np.max(np.abs(av[inner, 0])) > 0.8 * peak
