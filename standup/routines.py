"""Reference routines: NAO's stock Crouch-to-Stand interpolation (a reconstruction)."""

from __future__ import annotations

import numpy as np

from standup.route import Route


def minimum_jerk(s: np.ndarray) -> np.ndarray:
    """The quintic 10 s^3 - 15 s^4 + 6 s^5 on s in [0, 1]: zero velocity and acceleration at both ends."""
    s = np.clip(s, 0.0, 1.0)
    return s**3 * (10 - 15 * s + 6 * s**2)


def stock_routine(model, duration_s: float = 4.0, dt_s: float = 0.01) -> Route:
    """NAO's stock Crouch-to-Stand routine, reconstructed: every joint interpolates from the model's
    Crouch to its Stand posture over ``duration_s`` with a smooth (minimum-jerk) profile, at rest
    at both ends. Aldebaran's recorded trajectory is not available; load a sensor log instead
    (``--baseline LOG.csv``) to compare against the real one."""
    start, goal = model.posture("crouch"), model.posture("stand")
    t = np.round(np.arange(0.0, duration_s + 0.5 * dt_s, dt_s), 12)
    s = minimum_jerk(t / duration_s)
    return Route(t, start + s[:, None] * (goal - start))
