"""Browser preview of stand-up routines with meshcat (depends on standup; standup never imports viz)."""

from viz.preview import LAYOUTS, Preview, build_preview, write_html
from viz.server import MeshcatSession

__all__ = ["LAYOUTS", "Preview", "build_preview", "write_html", "MeshcatSession"]
