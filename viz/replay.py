"""A MuJoCo contact simulation replayed in meshcat: the simulated robot (its foot free to tip and
slide) beside the commanded route as a ghost, and the measured centre of pressure as the ZMP marker."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from standup.config.sections import Config
from standup.io.exceptions import InputError
from viz.preview import write_html
from viz.scene import (
    Placement,
    animate,
    draw_routine,
    marker_y,
    set_backdrop,
    set_side_camera,
    swept_box,
)
from viz.server import MeshcatSession
from viz.shapes import read_shapes
from viz.timeline import Track, frame_times, make_track


def base_transform(x: float, z: float, pitch: float) -> np.ndarray:
    """4x4 pose of the foot frame in the world: translation (x, 0, z), rotation ``pitch`` about +y."""
    c, s = np.cos(pitch), np.sin(pitch)
    m = np.eye(4)
    m[:3, :3] = [[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]]
    m[0, 3], m[2, 3] = x, z
    return m


def _interp(times, t, y):
    y = np.asarray(y, float)
    if y.ndim == 1:
        good = np.isfinite(y)
        return np.interp(times, t[good], y[good]) if good.any() else np.zeros_like(times)
    return np.column_stack([_interp(times, t, y[:, k]) for k in range(y.shape[1])])


def simulated_track(record, times) -> tuple[Track, np.ndarray]:
    """The simulated robot at the frame ``times``: joint angles, world CoM, and the centre of
    pressure (world x) as its ZMP marker; and the base poses (F, 3) = x, z, pitch."""
    q = _interp(times, record.t, record.q)
    base = _interp(times, record.t, record.base)
    cop_world = record.base[:, 0] + np.cos(record.base[:, 2]) * record.cop_x
    track = Track("simulated", np.asarray(times, float), q, _interp(times, record.t, record.com),
                  _interp(times, record.t, cop_world), float(record.t[-1]))
    return track, base


def write_replay_html(out: str | Path, model, route, record, config: Config) -> Path:
    """Write the replay as one self-contained page (atomically)."""
    cfg = config.viz
    shapes, _ = read_shapes(model)
    if not shapes:
        raise InputError(model.urdf_path, "has no box, cylinder or sphere visuals to draw")
    rate = float(cfg.frame_rate_hz)
    times = frame_times(float(record.t[-1]), rate)
    sim_track, base = simulated_track(record, times)
    cmd_track = make_track("commanded", route, model, times, config)
    tracks = [sim_track, cmd_track]
    with MeshcatSession() as session:
        vis = session.vis
        vis.delete()
        set_backdrop(vis, cfg)
        draw_routine(vis, "simulated", model, shapes, Placement(), cfg)
        draw_routine(vis, "commanded", model, shapes,
                     Placement(tint=tuple(cfg.ghost_rgb), opacity=cfg.ghost_opacity), cfg)
        anim = animate(vis, {"simulated": sim_track, "commanded": cmd_track}, model, shapes, rate,
                       marker_y(shapes, model, tracks, cfg.marker_gap_m))
        for k, (x, z, pitch) in enumerate(base):
            with anim.at_frame(vis, k) as frame:
                frame["simulated"]["links"].set_transform(base_transform(x, z, pitch))
        lo, hi = swept_box(model, shapes, tracks, [0.0, 0.0])
        set_side_camera(vis, lo, hi, cfg)
        vis.set_animation(anim, play=True, repetitions=int(cfg.repetitions))
        return write_html(vis, out)
