"""The meshcat scene: robot shapes, CoM, its ground projection, ZMP and sole, animated frame by frame."""

from __future__ import annotations

from dataclasses import dataclass

import meshcat.geometry as mg
import numpy as np
from meshcat.animation import Animation

from viz.shapes import Shape, corners, joint_placements
from viz.timeline import Track

from standup.config.sections import Viz

#: Three.js cylinders run along their local y axis, URDF cylinders along z: turn y onto z.
_Y_TO_Z = np.array([[1, 0, 0, 0], [0, 0, -1, 0], [0, 1, 0, 0], [0, 0, 0, 1]], dtype=float)


@dataclass(frozen=True)
class Placement:
    """Where and how one routine's robot is drawn: ``offset_x`` (m) along the ground, and a
    ``tint`` (rgb) with ``opacity`` for a ghost (None: the URDF's own colours, opaque)."""

    offset_x: float = 0.0
    tint: tuple | None = None
    opacity: float = 1.0


def rgb_hex(rgb) -> int:
    """0xRRGGBB of an (r, g, b) triple in [0, 1]."""
    r, g, b = (int(round(255 * min(max(float(c), 0.0), 1.0))) for c in rgb[:3])
    return (r << 16) | (g << 8) | b


def translation(x=0.0, y=0.0, z=0.0) -> np.ndarray:
    """A 4x4 pure translation (m)."""
    m = np.eye(4)
    m[:3, 3] = (x, y, z)
    return m


def shape_geometry(shape: Shape):
    """The meshcat geometry of a shape, and the fixed transform from the URDF shape frame to it."""
    if shape.kind == "box":
        return mg.Box(list(shape.size)), np.eye(4)
    if shape.kind == "cylinder":
        radius, length = shape.size
        return mg.Cylinder(length, radius), _Y_TO_Z
    return mg.Sphere(shape.size[0]), np.eye(4)


def shape_colour(shape: Shape, cfg: Viz) -> tuple[tuple, float]:
    """(rgb, opacity) of a shape: its URDF colour, or ``robot_rgb`` when the URDF gives none
    (Pinocchio then reports opaque black, which would also vanish against the dark background)."""
    if tuple(shape.rgba) == (0.0, 0.0, 0.0, 1.0):
        return tuple(cfg.robot_rgb), 1.0
    return tuple(shape.rgba[:3]), float(shape.rgba[3])


def world_corners(model, shapes, track: Track, stride: int = 1) -> np.ndarray:
    """(K, 3) corners of every shape's box over the frames of ``track`` (foot frame, m)."""
    local = {s.name: corners(s) for s in shapes}
    pts = []
    for q in track.q[::stride]:
        poses = joint_placements(model, q)
        for s in shapes:
            c = local[s.name]
            pose = poses[s.joint]
            pts.append(c @ pose[:3, :3].T + pose[:3, 3])
    return np.vstack(pts)


def side_by_side_offsets(model, shapes, tracks, gap_m: float) -> list[float]:
    """x offsets (m) that put each robot's swept box ``gap_m`` after the previous one's."""
    offsets, right = [], None
    for track in tracks:
        pts = world_corners(model, shapes, track)
        lo, hi = min(pts[:, 0].min(), model.heel_x), max(pts[:, 0].max(), model.toe_x)
        off = 0.0 if right is None else right + gap_m - lo
        offsets.append(off)
        right = hi + off
    return offsets


def marker_y(shapes, model, tracks, gap_m: float) -> float:
    """y (m) of the markers: just in front of the robot's nearest face to the camera (which looks
    along +y), so that the CoM, inside the trunk, is not hidden by it."""
    y_min = min(world_corners(model, shapes, t, stride=max(1, len(t.t) // 10))[:, 1].min() for t in tracks)
    return float(y_min - gap_m)


def draw_routine(vis, name: str, model, shapes, place: Placement, cfg: Viz) -> None:
    """Set the static objects of one routine under ``/meshcat/<name>``: shapes in their joint
    frames, the sole plate, and the CoM / CoM-projection / ZMP markers."""
    root = vis[name]
    root.set_transform(translation(place.offset_x))
    for s in shapes:
        geometry, fix = shape_geometry(s)
        rgb, opacity = shape_colour(s, cfg)
        if place.tint is not None:
            rgb, opacity = place.tint, place.opacity
        node = root["links"][f"j{s.joint}"][s.name]
        node.set_object(geometry, mg.MeshPhongMaterial(color=rgb_hex(rgb), opacity=opacity))
        node.set_transform(s.placement @ fix)
    y_lo, y_hi = _foot_y_extent(shapes)
    thick = cfg.sole_thickness_m
    sole = root["sole"]
    sole.set_object(mg.Box([model.toe_x - model.heel_x, y_hi - y_lo, thick]),
                    mg.MeshLambertMaterial(color=rgb_hex(cfg.sole_rgb), opacity=place.opacity))
    sole.set_transform(translation(0.5 * (model.heel_x + model.toe_x), 0.5 * (y_lo + y_hi), -0.5 * thick))
    r = cfg.marker_radius_m
    com_mat = mg.MeshLambertMaterial(color=rgb_hex(cfg.com_rgb), opacity=place.opacity)
    root["com"].set_object(mg.Sphere(r), com_mat)
    root["com_ground"].set_object(mg.Sphere(cfg.com_ground_radius_m), com_mat)
    # a unit-length rod, scaled to the CoM height frame by frame
    root["com_line"].set_object(mg.Cylinder(1.0, cfg.line_radius_m), com_mat)
    # the ZMP: a cone standing on the sole plane, tip up, drawn just in front of the CoM markers
    h = cfg.zmp_cone_height_m
    root["zmp"]["cone"].set_object(mg.Cylinder(h, radiusTop=0.0, radiusBottom=r),
                                   mg.MeshLambertMaterial(color=rgb_hex(cfg.zmp_rgb), opacity=place.opacity))
    root["zmp"]["cone"].set_transform(translation(0.0, -h, 0.5 * h) @ _Y_TO_Z)
    # No static transform on animated nodes: meshcat replays the animation before the scene's
    # transforms (root first), and three.js only rewrites a value when its track changes, so a
    # static transform would override a constant track (e.g. the rod's rotation) for good.


def _foot_y_extent(shapes) -> tuple[float, float]:
    """(y_min, y_max) in m of the foot's shapes (joint 0): the width of the sole plate."""
    pts = np.vstack([corners(s) for s in shapes if s.joint == 0] or [np.zeros((1, 3))])
    return float(pts[:, 1].min()), float(pts[:, 1].max())


def animate(vis, tracks_by_name: dict[str, Track], model, shapes, rate_hz: float, y_mark: float) -> Animation:
    """One meshcat Animation (frame k at time k / rate_hz) moving every link frame and marker."""
    anim = Animation(default_framerate=rate_hz)
    joints = sorted({s.joint for s in shapes if s.joint != 0})
    for name, track in tracks_by_name.items():
        for k, q in enumerate(track.q):
            poses = joint_placements(model, q)
            with anim.at_frame(vis, k) as frame:
                root = frame[name]
                for j in joints:
                    root["links"][f"j{j}"].set_transform(poses[j])
                cx, cz = track.com[k]
                root["com"].set_transform(translation(cx, y_mark, cz))
                root["com_ground"].set_transform(translation(cx, y_mark, 0.0))
                line = root["com_line"]
                line.set_transform(translation(cx, y_mark, 0.5 * cz) @ _Y_TO_Z)
                line.set_property("scale", "vector3", [1.0, max(float(cz), 1e-6), 1.0])
                root["zmp"].set_transform(translation(float(track.zmp[k]), y_mark, 0.0))
    return anim


def swept_box(model, shapes, tracks, offsets) -> tuple[np.ndarray, np.ndarray]:
    """(lo, hi) corners (x, z) in m of everything drawn, over all frames and robots."""
    los, his = [], []
    for track, off in zip(tracks, offsets):
        pts = world_corners(model, shapes, track, stride=max(1, len(track.t) // 20))
        los.append([min(pts[:, 0].min(), model.heel_x) + off, min(pts[:, 2].min(), 0.0)])
        his.append([max(pts[:, 0].max(), model.toe_x) + off, pts[:, 2].max()])
    return np.min(los, axis=0), np.max(his, axis=0)


def set_side_camera(vis, lo, hi, cfg: Viz) -> dict:
    """Look at the sagittal plane from the side (from -y, along +y): x runs left to right on
    screen, z up, framing the box (lo, hi) (x, z) enlarged by ``camera_margin``.

    meshcat 0.3.2's orbit controls always aim at the world origin (the viewer has no camera
    target command), so the drawing (``/meshcat``) and the ground grid are shifted to put the
    box's centre at the origin, and the camera sits straight in front of it. Returns the shift
    and the camera position (world, m).
    """
    fov = float(cfg.camera_fov_deg)
    centre = 0.5 * (np.asarray(lo, float) + np.asarray(hi, float))
    half = 0.5 * float(max(hi[0] - lo[0], hi[1] - lo[1])) * cfg.camera_margin
    distance = half / np.tan(np.radians(fov) / 2.0)
    shift = translation(-centre[0], 0.0, -centre[1])
    vis.set_transform(shift)
    vis["/Cameras/default"].set_transform(np.eye(4))
    # The camera lives in "rotated", which meshcat turns +90 deg about x (three.js is y-up):
    # a local position (0, 0, d) is the world position (0, -d, 0).
    cam = vis["/Cameras/default/rotated/<object>"]
    cam.set_property("position", [0.0, 0.0, float(distance)])
    cam.set_property("fov", fov)
    return {"shift": [-float(centre[0]), 0.0, -float(centre[1])], "position": [0.0, -float(distance), 0.0],
            "fov_deg": fov}


def set_backdrop(vis, cfg: Viz) -> None:
    """Plain background colours and a floor under the sole plate; hide meshcat's grid (seen from
    the side its lines converge on a horizon through the robot) and axes (they would sit on the
    foot and read as markers)."""
    vis["/Background"].set_property("top_color", [float(c) for c in cfg.background_top_rgb])
    vis["/Background"].set_property("bottom_color", [float(c) for c in cfg.background_bottom_rgb])
    vis["/Axes"].set_property("visible", False)
    vis["/Grid"].set_property("visible", False)
    size, thick = cfg.floor_size_m, cfg.sole_thickness_m
    vis["floor"].set_object(mg.Box([size, size, thick]), mg.MeshLambertMaterial(color=rgb_hex(cfg.floor_rgb)))
    vis["floor"].set_transform(translation(0.0, 0.0, -1.5 * thick))
