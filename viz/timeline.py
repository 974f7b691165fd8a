"""Routines put on the animation's common time base, with the CoM and the ZMP of every frame."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.signal import savgol_filter

from standup.route import Route


@dataclass
class Track:
    """One routine sampled at the animation's frames: ``t`` (F,) s, ``q`` (F, 3) rad,
    ``com`` (F, 2) whole-body CoM (x, z) m, ``zmp`` (F,) ZMP x on the sole plane m,
    ``duration_s`` the routine's own length (it holds its last posture after that)."""

    name: str
    t: np.ndarray
    q: np.ndarray
    com: np.ndarray
    zmp: np.ndarray
    duration_s: float


def frame_times(duration_s: float, rate_hz: float) -> np.ndarray:
    """Frame times (s) from 0 to ``duration_s`` inclusive at ``rate_hz`` (the last frame is the end)."""
    n = int(np.ceil(duration_s * rate_hz - 1e-9)) + 1
    return np.minimum(np.arange(n) / rate_hz, duration_s)


def smooth_derivatives(route: Route, window_s: float, polyorder: int):
    """Velocities (rad/s) and accelerations (rad/s^2) of a route, by a Savitzky-Golay filter.

    The route is first put on a uniform grid at its median sample step (linear interpolation);
    a local polynomial of order ``polyorder`` is fitted over ``window_s`` around every sample and
    differentiated, which is exact for polynomials up to that order and does not amplify sampling
    noise the way finite differences do. Returns (t_grid, q, v, a) on that grid.
    (Stand-in until ``standup.differentiate`` lands; same contract: smooth, SI units.)
    """
    dt = float(np.median(np.diff(route.t)))
    t = np.arange(int(round(route.duration_s / dt)) + 1) * dt
    t = np.minimum(t, route.t[-1])
    q = np.column_stack([np.interp(t, route.t, route.q[:, j]) for j in range(3)])
    window = int(round(window_s / dt)) | 1  # odd number of samples
    window = max(window, polyorder + 2 + (polyorder % 2 == 0))
    if window > len(t):
        window = len(t) if len(t) % 2 else len(t) - 1
    order = min(polyorder, window - 1)
    if window < 3:
        v = np.gradient(q, t, axis=0)
        return t, q, v, np.gradient(v, t, axis=0)
    v = savgol_filter(q, window, order, deriv=1, delta=dt, axis=0)
    a = savgol_filter(q, window, order, deriv=2, delta=dt, axis=0)
    return t, q, v, a


def make_track(name: str, route: Route, model, times: np.ndarray, viz_config: dict) -> Track:
    """Sample ``route`` at ``times`` (s): joint angles interpolated linearly (held at the last
    posture past the end), CoM from Pinocchio, ZMP from ``model.zmp`` with smooth derivatives."""
    tg, qg, vg, ag = smooth_derivatives(route, viz_config["derivative_window_s"], viz_config["derivative_polyorder"])
    zmp_grid = np.array([model.zmp(q, v, a) for q, v, a in zip(qg, vg, ag)])
    q = np.column_stack([np.interp(times, route.t, route.q[:, j]) for j in range(3)])
    com = np.array([model.com(qi) for qi in q])
    # past the routine's end the robot holds its last posture: the ZMP is the static one there
    zmp = np.where(times <= route.t[-1], np.interp(times, tg, zmp_grid), model.zmp(route.q[-1]))
    return Track(name, np.asarray(times, float), q, com, zmp, route.duration_s)
