"""Crouch and Stand of a reduced robot: torso upright, CoM over the sole, inside the joint limits."""

from __future__ import annotations

from typing import Callable

import numpy as np
from scipy.optimize import brentq

from standup.config.sections import Reduce
from standup.io.exceptions import InputError
from standup.model.joints import JOINTS

ANKLE, KNEE, HIP = 0, 1, 2


def upright(ankle: float, knee: float) -> np.ndarray:
    """(ankle, knee, hip) with the hip chosen so that the trunk is vertical: hip = -(ankle + knee)."""
    return np.array([ankle, knee, -(ankle + knee)])


def solve_ankle(com_x: Callable[[np.ndarray], float], knee: float, target_x: float, lower, upper,
                margin: float, scan_points: int) -> float | None:
    """Ankle angle (rad) that puts the CoM at ``target_x`` with the trunk upright at this knee angle,
    ankle and hip at least ``margin`` inside their limits; the root nearest ankle = 0, or None."""
    lo = max(lower[ANKLE] + margin, -(upper[HIP] - margin) - knee)
    hi = min(upper[ANKLE] - margin, -(lower[HIP] + margin) - knee)
    if not lo < hi:
        return None
    grid = np.linspace(lo, hi, scan_points)
    f = np.array([com_x(upright(a, knee)) - target_x for a in grid])
    roots = []
    for i in range(len(grid) - 1):
        if f[i] == 0:
            roots.append(grid[i])
        elif f[i] * f[i + 1] < 0:
            roots.append(brentq(lambda a: com_x(upright(a, knee)) - target_x, grid[i], grid[i + 1], xtol=1e-12))
    if f[-1] == 0:
        roots.append(grid[-1])
    return min(roots, key=abs) if roots else None


def derive_postures(com_x: Callable[[np.ndarray], float], lower, upper, heel_x: float, toe_x: float,
                    overrides: dict[str, dict[str, float]], cfg: Reduce, source=None) -> tuple[dict, dict]:
    """Stand and Crouch (rad, NAO signs) and a note on how each was found.

    Stand: knee at ``stand_knee_rad`` (clipped ``limit_margin_rad`` inside its limits), trunk upright,
    ankle solved so the CoM lies over the sole point ``com_sole_fraction`` of the way from heel to toe.
    Crouch: the deepest knee (from its upper limit down, in ``crouch_knee_step_rad`` steps) for which
    such an ankle exists with ankle and hip inside their limits. A posture file may give ``knee``
    (then ankle and hip are solved), ``knee`` and ``ankle`` (hip upright), or all three (taken as is).
    """
    lower, upper = np.asarray(lower, float), np.asarray(upper, float)
    margin = cfg.limit_margin_rad
    target = heel_x + cfg.com_sole_fraction * (toe_x - heel_x)
    scan = cfg.posture_scan_points
    postures, notes = {}, {}
    for name in ("stand", "crouch"):
        given = overrides.get(name, {})
        if {"ankle", "knee", "hip"} <= set(given):
            q = np.array([given["ankle"], given["knee"], given["hip"]])
            notes[name] = "given in the posture file"
        elif {"ankle", "knee"} <= set(given):
            q = upright(given["ankle"], given["knee"])
            notes[name] = "ankle and knee from the posture file, hip for an upright trunk"
        elif "knee" in given or name == "stand":
            knee = given.get("knee", float(np.clip(cfg.stand_knee_rad, lower[KNEE] + margin, upper[KNEE] - margin)))
            ankle = solve_ankle(com_x, knee, target, lower, upper, margin, scan)
            if ankle is None:
                raise InputError(source, f"no {name} with knee {knee:.4f} rad puts the CoM over the sole within the "
                                         f"ankle and hip limits; give [{name}] ankle, knee, hip in the posture file")
            q = upright(ankle, knee)
            notes[name] = (f"knee {'from the posture file' if 'knee' in given else 'straight-ish'}, trunk upright, "
                           f"ankle puts the CoM at x = {target:.4f} m over the sole")
        else:
            q = None
            stop = postures["stand"][KNEE]
            for knee in np.arange(upper[KNEE] - margin, stop, -cfg.crouch_knee_step_rad):
                ankle = solve_ankle(com_x, float(knee), target, lower, upper, margin, scan)
                if ankle is not None:
                    q = upright(ankle, float(knee))
                    break
            if q is None:
                raise InputError(source, "no crouch deeper than stand puts the CoM over the sole within the limits; "
                                         "give [crouch] ankle, knee, hip in the posture file")
            notes[name] = (f"deepest knee (step {cfg.crouch_knee_step_rad} rad from the upper limit) with the trunk "
                           f"upright and the CoM at x = {target:.4f} m over the sole")
        bad = [j for j, (v, lo, hi) in enumerate(zip(q, lower, upper)) if not lo <= v <= hi]
        if bad:
            joint = JOINTS[bad[0]]
            raise InputError(source, f"{name} {joint} = {q[bad[0]]:.4f} rad is outside [{lower[bad[0]]:.4f}, {upper[bad[0]]:.4f}]")
        postures[name] = q
    return postures, notes
