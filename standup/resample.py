"""Resample a learned route to a fixed-length routine (the paper's 4 s at 10 ms), Crouch to Stand.

Method: (1) stretch time so the route lasts ``duration_s``; (2) interpolate every joint with a
cubic spline through the control-rate samples, clamped to zero velocity at both ends (the route
starts at rest and ends "not moving"); (3) add the end error (Stand minus the route's last sample,
within the stand tolerance when the route stood) faded in with the minimum-jerk weight
10 s^3 - 15 s^4 + 6 s^5 over the whole routine, so the start stays exactly at the route's first
sample (Crouch), the end lands exactly on Stand, and velocity and acceleration stay continuous.
"""

from __future__ import annotations

import numpy as np
from scipy.interpolate import CubicSpline

from standup.exceptions import InputError
from standup.route import Route
from standup.routines import minimum_jerk


def resample_route(route: Route, start: np.ndarray, goal: np.ndarray, duration_s: float, dt_s: float) -> Route:
    """``route`` stretched to ``duration_s`` and sampled every ``dt_s`` (s), beginning exactly at
    ``start`` and ending exactly at ``goal`` (rad, (3,) each)."""
    if len(route) < 2:
        raise InputError("route", "needs at least 2 samples to resample")
    if not duration_s > 0 or not dt_s > 0:
        raise InputError("resample", f"duration {duration_s} s and step {dt_s} s must be positive")
    t_src = (route.t - route.t[0]) * (duration_s / route.duration_s)
    spline = CubicSpline(t_src, route.q, axis=0, bc_type="clamped")
    n = int(round(duration_s / dt_s))
    t = np.round(np.arange(n + 1) * dt_s, 12)
    t[-1] = duration_s
    q = spline(t)
    start_error = np.asarray(start, float) - route.q[0]
    end_error = np.asarray(goal, float) - route.q[-1]
    w = minimum_jerk(t / duration_s)[:, None]
    q = q + (1.0 - w) * start_error + w * end_error
    q[0] = start
    q[-1] = goal
    return Route(t, q)


def route_4s(route: Route, model, config: dict) -> Route:
    """The greedy route as the routine sent to the robot: ``[resample]`` duration and step
    (4 s at 10 ms by default), from the model's Crouch to its Stand."""
    section = config["resample"]
    return resample_route(route, model.posture("crouch"), model.posture("stand"),
                          section["duration_s"], section["dt_s"])
