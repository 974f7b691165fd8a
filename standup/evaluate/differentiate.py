"""Differentiation of sampled joint angles: exact through a route's samples, smooth (Savitzky-Golay) for logs."""

from __future__ import annotations

import numpy as np
from scipy.interpolate import CubicSpline
from scipy.signal import savgol_filter

from standup.io.exceptions import InputError


def window_samples(window_s: float, dt_s: float, order: int, n: int) -> int:
    """The odd window length in samples for ``window_s`` at step ``dt_s``, capped at ``n``."""
    w = int(round(window_s / dt_s))
    w += 1 - w % 2  # odd
    w = max(w, order + 2 if (order + 2) % 2 else order + 3)
    if w > n:
        w = n if n % 2 else n - 1
    if w <= order:
        raise InputError("smoothing", f"{n} samples are too few for a Savitzky-Golay fit of order {order}")
    return w


def smooth_derivatives(q, dt_s: float, window_s: float, order: int):
    """(q_smooth, velocity, acceleration), each shaped like ``q`` (N, ...), sample step ``dt_s``
    (s); units rad, rad/s, rad/s^2 for angles in rad.

    Each sample's value, velocity and acceleration come from a least-squares polynomial of order
    ``[evaluation] smoothing_order`` fitted to the samples in a window of ``smoothing_window_s``
    around it (``scipy.signal.savgol_filter``, ``mode='interp'``: at the two ends the polynomial
    fitted to the first / last full window is evaluated). A polynomial of that order or lower is
    reproduced exactly; noise is averaged over the window. Samples must be uniform in time.
    """
    q = np.asarray(q, dtype=float)
    w = window_samples(window_s, dt_s, order, len(q))
    kw = dict(window_length=w, polyorder=order, delta=dt_s, axis=0, mode="interp")
    return savgol_filter(q, deriv=0, **kw), savgol_filter(q, deriv=1, **kw), savgol_filter(q, deriv=2, **kw)


def uniform_grid(duration_s: float, dt_s: float) -> np.ndarray:
    """Times 0..duration_s with the step nearest ``dt_s`` that divides the duration evenly."""
    n = max(1, int(round(duration_s / dt_s)))
    return np.linspace(0.0, duration_s, n + 1)


def spline_derivatives(t, q, t_eval=None):
    """(q, velocity, acceleration) at ``t_eval`` (default: the sample times ``t``) of the not-a-knot
    cubic spline through the samples (``t`` (N,) s strictly increasing, ``q`` (N, ...) rad); units
    rad, rad/s, rad/s^2. Two samples give a straight line (zero acceleration).

    The spline passes through every sample (``scipy.interpolate.
    CubicSpline``, not-a-knot ends: no assumption about the motion at either end) and returns its
    value, velocity and acceleration at the requested times. Nothing is averaged away: a vibration in
    the samples shows at its full amplitude in the derivatives. This is the motion the robot is asked
    to execute, and what checks and the evaluation of route files judge.
    """
    t = np.asarray(t, dtype=float)
    q = np.asarray(q, dtype=float)
    if len(t) < 2:
        raise InputError("route", f"{len(t)} sample(s) are too few to differentiate")
    t_eval = t if t_eval is None else np.asarray(t_eval, dtype=float)
    spline = CubicSpline(t, q, axis=0, bc_type="not-a-knot")
    return spline(t_eval), spline(t_eval, 1), spline(t_eval, 2)


def commanded_angles(t, q, t_eval) -> np.ndarray:
    """The angles (rad) a route of samples ``(t, q)`` commands at times ``t_eval`` (s): its not-a-knot cubic
    (``spline_derivatives``, the project's definition of the motion a route asks for; NAO's
    ALMotion.angleInterpolation, which plays our routes, interpolates its keys smoothly too) inside the
    route, the first and last sample held outside it (the robot stays where the route starts and ends). Linear in ``q``: with ``q`` an identity it gives each sample's weight."""
    t_eval = np.asarray(t_eval, float)
    return spline_derivatives(t, q, np.clip(t_eval, t[0], t[-1]))[0]


def find_gaps(t, factor: float) -> list[tuple[int, float]]:
    """Steps longer than ``factor`` x the median step: (data row after the gap, step in s)."""
    t = np.asarray(t, float)
    steps = np.diff(t)
    if steps.size == 0:
        return []
    limit = factor * float(np.median(steps))
    return [(int(i) + 2, float(steps[i])) for i in np.flatnonzero(steps > limit)]
