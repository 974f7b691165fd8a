"""The drives' rotor inertia of a reduced robot: its SRDF's <rotor_params> (Pinocchio), both legs' drives per joint."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin

from standup.humanoids.mapping import SIDES, LegMapping
from standup.io.exceptions import InputError
from standup.model.joints import JOINTS


def resolve_srdf(mapping: LegMapping) -> Path:
    """The mapping's ``[drives] srdf``: absolute, or relative to the mapping file's folder, or to
    example-robot-data's robots folder (``talos_data/srdf/talos.srdf``)."""
    given = Path(mapping.rotor_srdf)
    candidates = [given] if given.is_absolute() else [Path(mapping.source).parent / given]
    if not given.is_absolute():
        try:
            from example_robot_data.utils import getModelPath

            candidates.append(Path(getModelPath(str(given))) / given)
        except (ImportError, IOError, OSError):
            pass
    for path in candidates:
        if path.is_file():
            return path.resolve()
    raise InputError(mapping.source, f"'drives.srdf' {mapping.rotor_srdf} not found (beside the mapping file or in "
                                     "example-robot-data)")


def rotor_inertia(model: pin.Model, mapping: LegMapping) -> tuple[np.ndarray | None, str]:
    """(ankle, knee, hip) reflected rotor inertia (kg m^2) of the merged joints: Pinocchio's
    ``loadRotorParameters`` of the mapping's SRDF gives each full joint its armature, rotor
    inertia x gear ratio^2; a merged joint has both legs' drives, so their sum. (None, why) when
    the mapping names no SRDF or the SRDF gives the mapped joints none."""
    if mapping.rotor_srdf is None:
        return None, "no [drives] srdf in the mapping"
    path = resolve_srdf(mapping)
    full = pin.Model(model)
    try:
        pin.loadRotorParameters(full, str(path), False)
    except (RuntimeError, ValueError) as exc:
        raise InputError(path, f"cannot read its <rotor_params>: {exc}") from None
    value = np.zeros(3)
    for i, key in enumerate(JOINTS):
        for side in SIDES:
            jid = full.getJointId(mapping.legs[side][key].name)
            value[i] += full.armature[full.joints[jid].idx_v]
    if not np.all(value > 0):
        return None, f"{path.name} gives no rotor inertia for the mapped joints"
    return value, f"{path.name} <rotor_params> (Pinocchio loadRotorParameters: inertia x gear ratio^2), both legs"
