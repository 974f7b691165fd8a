"""Build the preview of one or two routines in a meshcat visualizer, and its offline HTML page."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from standup.config.load import declared_setting
from standup.config.sections import Config, Viz
from standup.io.exceptions import InputError
from standup.io.files import atomic_write_text
from standup.model.route import Route
from viz.overlay import overlay_html, with_overlay
from viz.scene import (
    Placement,
    animate,
    draw_routine,
    marker_y,
    set_backdrop,
    set_side_camera,
    side_by_side_offsets,
    swept_box,
)
from viz.shapes import read_shapes
from viz.timeline import Track, frame_times, make_track

LAYOUTS = declared_setting("viz.compare_layout").choices  # declared in standup/config/sections.py


@dataclass
class Preview:
    """What was drawn: the tracks (common frame times), their x offsets, the camera, skipped visuals."""

    tracks: list[Track]
    offsets: list[float]
    camera: dict
    skipped_visuals: list[str]
    rate_hz: float
    labels: list[str] = field(default_factory=list)  # the legend's name of each routine
    layout: str = "ghost"
    viz_config: Viz | None = None  # the [viz] section it was drawn with


def build_preview(vis, model, routes: list[tuple[str, Route]], config: Config, layout: str = "ghost",
                  labels: list[str] | None = None) -> Preview:
    """Draw ``routes`` (one, or two to compare) with ``model``'s shapes into ``vis`` and set the
    animation playing. All routines share one time base: frames at ``cfg.frame_rate_hz`` up to
    the longest routine, the shorter one holding its last posture. ``config`` is the whole
    configuration (``[viz]`` for the drawing, ``[evaluation]`` for the ZMP's derivatives). With two routines, ``layout``
    'ghost' overlays the second, translucent, on the first; 'side' puts it beside the first
    along x (the camera looks along y, so a y offset would hide one robot behind the other).
    ``labels`` name the routines in the page's legend (default: their names)."""
    cfg = config.viz  # its colours, opacity and layout were checked against their declared ranges at load
    if layout not in LAYOUTS:
        raise InputError("--layout", f"must be one of {', '.join(LAYOUTS)}")
    shapes, skipped = read_shapes(model)
    if not shapes:
        raise InputError(model.urdf_path, "has no box, cylinder or sphere visuals to draw")
    rate = float(cfg.frame_rate_hz)
    times = frame_times(max(r.duration_s for _, r in routes), rate)
    tracks = [make_track(name, r, model, times, config) for name, r in routes]
    places = [Placement()]
    offsets = [0.0]
    if len(tracks) > 1:
        if layout == "side":
            offsets = side_by_side_offsets(model, shapes, tracks, cfg.side_gap_m)
            tint = tuple(cfg.ghost_rgb)
            places = [Placement(offset_x=offsets[0])] + [Placement(offset_x=o, tint=tint) for o in offsets[1:]]
        else:
            offsets = [0.0] * len(tracks)
            ghost = Placement(tint=tuple(cfg.ghost_rgb), opacity=cfg.ghost_opacity)
            places = [Placement()] + [ghost] * (len(tracks) - 1)
    y_mark = marker_y(shapes, model, tracks, cfg.marker_gap_m)
    vis.delete()
    set_backdrop(vis, cfg)
    for track, place in zip(tracks, places):
        draw_routine(vis, _node(track), model, shapes, place, cfg)
    anim = animate(vis, {_node(t): t for t in tracks}, model, shapes, rate, y_mark)
    lo, hi = swept_box(model, shapes, tracks, offsets)
    camera = set_side_camera(vis, lo, hi, cfg)
    vis.set_animation(anim, play=True, repetitions=int(cfg.repetitions))
    labels = list(labels) if labels is not None else [name for name, _ in routes]
    if len(labels) != len(routes):
        raise ValueError(f"{len(routes)} routes but {len(labels)} labels")
    return Preview(tracks, offsets, camera, skipped, rate, labels, layout if len(tracks) > 1 else "ghost", cfg)


def _node(track: Track) -> str:
    """The scene path segment of a track (meshcat paths split on '/')."""
    return track.name.replace("/", "_")


def write_html(vis, out: str | Path, preview: Preview | None = None) -> Path:
    """Write the scene, with its animation, as one self-contained HTML page (atomically); with the
    ``preview`` that drew it, the page gets a legend naming each robot's routine and the markers,
    and a time readout of the animation."""
    html = vis.static_html()
    if "MeshCat.Viewer" not in html:
        raise RuntimeError("meshcat returned no viewer page")
    if preview is not None:
        duration = float(preview.tracks[0].t[-1])
        html = with_overlay(html, overlay_html(preview.labels, preview.layout, duration, preview.viz_config))
    return atomic_write_text(out, html)
