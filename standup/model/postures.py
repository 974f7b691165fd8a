"""Named postures of a sagittal model, from the TOML file that comes with its URDF."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from standup.io.exceptions import InputError
from standup.io.toml_input import read_toml
from standup.model.joints import JOINTS

REQUIRED = ("crouch", "stand")


def postures_path(urdf_path: str | Path) -> Path:
    """The postures file of a URDF: ``robot.urdf`` -> ``robot.postures.toml`` beside it."""
    urdf_path = Path(urdf_path)
    return urdf_path.with_name(urdf_path.stem + ".postures.toml")


def load_postures(urdf_path: str | Path) -> tuple[dict[str, np.ndarray], dict]:
    """Return (sagittal postures name -> (ankle, knee, hip) rad, the file's other sections)."""
    path = postures_path(urdf_path)
    data = read_toml(path, "postures file missing (every URDF needs <name>.postures.toml beside it)")
    postures = {}
    for name in REQUIRED:
        if name not in data:
            raise InputError(path, f"posture [{name}] is missing")
    for name, table in data.items():
        if not isinstance(table, dict) or not set(JOINTS) & set(table):
            continue
        missing = [j for j in JOINTS if j not in table]
        if missing:
            raise InputError(path, f"posture [{name}] lacks '{missing[0]}'")
        values = [table[j] for j in JOINTS]
        if not all(isinstance(v, (int, float)) and not isinstance(v, bool) and np.isfinite(v) for v in values):
            raise InputError(path, f"posture [{name}] must give finite numbers (rad)")
        postures[name] = np.array(values, dtype=float)
    extra = {k: v for k, v in data.items() if k not in postures}
    return postures, extra
