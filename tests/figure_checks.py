"""Looking at written figures: a PNG of the expected size that is drawn on, in the routines' colours."""

from __future__ import annotations

import numpy as np
from matplotlib.colors import to_rgb
from PIL import Image

from standup.evaluate import report


def png_pixels(path) -> np.ndarray:
    """(H, W, 3) int RGB of a PNG file."""
    with open(path, "rb") as f:
        assert f.read(8) == b"\x89PNG\r\n\x1a\n", f"{path} is not a PNG"
    return np.asarray(Image.open(path).convert("RGB")).astype(int)


def assert_drawn_figure(path, routines: int) -> None:
    """``path`` is the expected size (report.FIGURE_SIZES at report.DPI), not blank, and shows the
    first ``routines`` routine colours."""
    img = png_pixels(path)
    w_in, h_in = report.FIGURE_SIZES[path.name]
    assert img.shape[:2] == (round(h_in * report.DPI), round(w_in * report.DPI)), f"{path.name}: {img.shape}"
    ink = np.any(img < 235, axis=2)
    assert 0.02 < ink.mean() < 0.8, f"{path.name}: {ink.mean():.3f} of the pixels drawn"
    packed = (img[..., 0] << 16) | (img[..., 1] << 8) | img[..., 2]
    assert len(np.unique(packed)) > 50, f"{path.name}: too few colours"
    for i in range(routines):
        rgb = np.round(255 * np.array(to_rgb(report.colour_of(i)))).astype(int)
        hits = np.all(np.abs(img - rgb) <= 8, axis=2).sum()
        assert hits > 40, f"{path.name}: routine {i}'s colour {report.colour_of(i)} is missing ({hits} pixels)"
