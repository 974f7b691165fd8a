"""The minimum-jerk time profile s = 10 u^3 - 15 u^4 + 6 u^5 on u in [0, 1], and its time derivatives."""

from __future__ import annotations

import numpy as np


def minimum_jerk(s: np.ndarray) -> np.ndarray:
    """The quintic 10 s^3 - 15 s^4 + 6 s^5 on s in [0, 1] (clipped): zero velocity and acceleration at both ends."""
    s = np.clip(s, 0.0, 1.0)
    return s**3 * (10 - 15 * s + 6 * s**2)


def minimum_jerk_profile(t, duration_s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """s(t) = minimum_jerk(t / T) and its first and second time derivatives (1/s, 1/s^2)."""
    u = np.clip(np.asarray(t, dtype=float) / duration_s, 0.0, 1.0)
    ds = (30 * u**2 - 60 * u**3 + 30 * u**4) / duration_s
    dds = (60 * u - 180 * u**2 + 120 * u**3) / duration_s**2
    return minimum_jerk(u), ds, dds
