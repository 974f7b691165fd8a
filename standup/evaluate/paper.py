"""The seed paper's published results (``standup/paper_results.toml``: Tables 1 and 2, CoM)."""

from __future__ import annotations

from importlib import resources

import tomllib


def paper_results() -> dict:
    """The paper's Tables 1 and 2 and CoM figures, as written in ``standup/paper_results.toml``."""
    return tomllib.loads(resources.files("standup.evaluate").joinpath("paper_results.toml").read_text())
