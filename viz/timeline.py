"""Routines put on the animation's common time base, with the CoM and the ZMP of every frame."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from standup.config.sections import Config
from standup.evaluate.energy import as_commanded, motion_from_route
from standup.model.route import Route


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


def make_track(name: str, route: Route, model, times: np.ndarray, config: Config) -> Track:
    """Sample ``route`` at ``times`` (s): joint angles interpolated linearly (held at the last
    posture past the end), CoM from Pinocchio, and the ZMP of the motion the route asks for (the postures
    drawn): ``model.zmp`` on the ``[evaluation]`` grid with the route's exact (spline) velocities and
    accelerations (``standup.evaluate.energy.motion_from_route`` with ``route_motion = "commanded"``), then
    interpolated to the frames."""
    motion = motion_from_route(route, as_commanded(config), label=name)
    zmp_grid = np.array([model.zmp(q, v, a) for q, v, a in zip(motion.q, motion.v, motion.a)])
    q = np.column_stack([np.interp(times, route.t, route.q[:, j]) for j in range(3)])
    com = np.array([model.com(qi) for qi in q])
    # past the routine's end the robot holds its last posture: the ZMP is the static one there
    zmp = np.where(times <= route.t[-1], np.interp(times, motion.t, zmp_grid), model.zmp(route.q[-1]))
    return Track(name, np.asarray(times, float), q, com, zmp, route.duration_s)
