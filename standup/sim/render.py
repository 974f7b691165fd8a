"""Rendering of the Gymnasium environment: an offscreen matplotlib frame, or the live meshcat viewer."""

from __future__ import annotations

import sys
from types import SimpleNamespace

import numpy as np

from standup.config.sections import Config, Env
from standup.model.stick_figure import StickFigure, draw_stick


class FrameRenderer:
    """Draws postures of ``model`` into an (H, W, 3) uint8 image with matplotlib's Agg canvas (no
    pyplot, no window). ``cfg`` is the ``[env]`` section; ``window`` (x0, x1, z0, z1) in m is the
    part of the sagittal plane shown, fixed for the model so frames line up."""

    def __init__(self, model, cfg: Env):
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        self.width, self.height = int(cfg.render_width_px), int(cfg.render_height_px)  # ranges: config.RANGES
        self.cfg = cfg
        self.stick = StickFigure(model)
        self.window = self.stick.window(self.width / self.height)
        dpi = 100.0
        self.figure = Figure(figsize=(self.width / dpi, self.height / dpi), dpi=dpi,
                             facecolor=tuple(cfg.render_background_rgb))
        self.canvas = FigureCanvasAgg(self.figure)
        self.axes = self.figure.add_axes((0.0, 0.0, 1.0, 1.0))
        self.line_width_pt = max(1.0, self.width / 120.0) * 72.0 / dpi * 1.5

    def draw(self, q) -> np.ndarray:
        """The image of posture ``q`` (rad): sole, links, knee/hip/head markers, CoM."""
        ax = self.axes
        ax.clear()
        ax.set_axis_off()
        ax.set_facecolor(tuple(self.cfg.render_background_rgb))
        x0, x1, z0, z1 = self.window
        ax.plot([x0, x1], [0.0, 0.0], "-", color=tuple(self.cfg.render_ground_rgb), lw=1.0)
        draw_stick(ax, self.stick, q, tuple(self.cfg.render_robot_rgb), com_colour=tuple(self.cfg.render_com_rgb),
                   sole_colour=tuple(self.cfg.render_sole_rgb), lw=self.line_width_pt)
        ax.set_xlim(x0, x1)
        ax.set_ylim(z0, z1)
        self.canvas.draw()
        rgba = np.asarray(self.canvas.buffer_rgba())
        return np.ascontiguousarray(rgba[..., :3])


class MeshcatViewer:
    """The viz package's meshcat scene of one robot, moved to each posture shown; the server
    process is stopped by ``close``. viz is imported here, never when standup is imported."""

    def __init__(self, model, config: Config, frame_s: float = 0.0):
        import weakref

        import viz
        from viz.scene import (
            Placement,
            draw_routine,
            marker_y,
            set_backdrop,
            set_side_camera,
            swept_box,
        )
        from viz.shapes import read_shapes

        self.model = model
        self.session = viz.MeshcatSession().__enter__()
        # stopped by close(), or when the viewer is garbage-collected (a long session making many envs)
        self._stop = weakref.finalize(self, self.session.stop)
        self.vis = self.session.vis
        cfg = config.viz
        self.shapes, _ = read_shapes(model)
        self.joints = sorted({s.joint for s in self.shapes if s.joint != 0})
        span = SimpleNamespace(q=np.array([model.posture("crouch"), model.posture("stand")]), t=np.zeros(2))
        set_backdrop(self.vis, cfg)
        draw_routine(self.vis, "robot", model, self.shapes, Placement(), cfg)
        lo, hi = swept_box(model, self.shapes, [span], [0.0])
        set_side_camera(self.vis, lo, hi, cfg)
        self.y_mark = marker_y(self.shapes, model, [span], cfg.marker_gap_m)
        print(f"standup env: meshcat viewer at {self.session.url}", file=sys.stderr)
        self.frame_s = float(frame_s)
        self._shown_at = None

    @property
    def url(self) -> str:
        return self.session.url

    def show(self, q, com, zmp_x: float) -> None:
        """Move the robot to ``q`` (rad) and the CoM (x, z) and ZMP x (m) markers, at most one
        frame per ``frame_s`` (s): the motion plays at its own pace, as human rendering does."""
        import time

        from viz.scene import _Y_TO_Z, translation
        from viz.shapes import joint_placements

        if self._shown_at is not None:
            wait = self.frame_s - (time.monotonic() - self._shown_at)
            if wait > 0:
                time.sleep(wait)
        self._shown_at = time.monotonic()

        root = self.vis["robot"]
        poses = joint_placements(self.model, q)
        for j in self.joints:
            root["links"][f"j{j}"].set_transform(poses[j])
        cx, cz = float(com[0]), float(com[1])
        root["com"].set_transform(translation(cx, self.y_mark, cz))
        root["com_ground"].set_transform(translation(cx, self.y_mark, 0.0))
        root["com_line"].set_transform(translation(cx, self.y_mark, 0.5 * cz) @ _Y_TO_Z)
        root["com_line"].set_property("scale", [1.0, max(cz, 1e-6), 1.0])
        root["zmp"].set_transform(translation(float(zmp_x), self.y_mark, 0.0))

    def close(self) -> None:
        self._stop()
