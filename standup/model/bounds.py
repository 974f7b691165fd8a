"""The joint range a route may use (rad): the URDF limits with the checks' margins, holding the postures."""

from __future__ import annotations

import numpy as np

from standup.config.sections import Checks


def position_bounds(model, checks: Checks) -> tuple[np.ndarray, np.ndarray]:
    """Allowed joint range (rad).

    The URDF limits moved ``joint_limit_margin_rad`` inwards, widened where needed to hold the
    model's own postures (Crouch, Stand) plus ``posture_tolerance_rad``, but never more than
    ``limit_tolerance_rad`` beyond the URDF limits themselves. NAO's Stand knee sits 1.5e-8 rad
    below its lower limit and Crouch's knee 2.6 mrad from its upper: without the widening the
    robot's own postures would fail the check. ``checks`` is the [checks] section."""
    c = checks
    lim = model.limits
    postures = np.array(list(model.postures.values()))
    lower = np.minimum(lim.lower + c.joint_limit_margin_rad, postures.min(axis=0) - c.posture_tolerance_rad)
    upper = np.maximum(lim.upper - c.joint_limit_margin_rad, postures.max(axis=0) + c.posture_tolerance_rad)
    return (np.maximum(lower, lim.lower - c.limit_tolerance_rad),
            np.minimum(upper, lim.upper + c.limit_tolerance_rad))
