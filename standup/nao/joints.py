"""NAO's leg joints, and the mapping between them and the planar model's joints (HipPitch <-> planar hip)."""

from __future__ import annotations

import numpy as np

from standup.io.exceptions import InputError
from standup.model.postures import postures_path

#: NAO pitch joints that carry the planar (ankle, knee, hip), in that order.
PITCH_JOINTS = ("AnklePitch", "KneePitch", "HipPitch")
SIDES = ("L", "R")
#: NAO's six leg joints per side, ALMemory order.
LEG_JOINTS = ("HipYawPitch", "HipRoll", "HipPitch", "KneePitch", "AnklePitch", "AnkleRoll")
#: NAO's twelve leg joints (ALMemory device names), the left leg's then the right's.
LEG_DEVICES = tuple(s + j for s in SIDES for j in LEG_JOINTS)


def _naoqi(model, name: str) -> dict:
    table = model.posture_extras.get("naoqi", {}).get(name)
    if not isinstance(table, dict) or "HipPitch" not in table:
        raise InputError(postures_path(model.urdf_path),
                         f"no [naoqi.{name}] HipPitch: cannot map NAO's HipPitch to the planar hip")
    return table


def progress(model, ankle, knee):
    """Progress s in [0, 1] from Crouch (0) to Stand (1): projection of (ankle, knee) on the segment."""
    c, s = model.posture("crouch")[:2], model.posture("stand")[:2]
    d = s - c
    p = ((np.asarray(ankle, float) - c[0]) * d[0] + (np.asarray(knee, float) - c[1]) * d[1]) / float(d @ d)
    return np.clip(p, 0.0, 1.0)


def _interp_extra(model, key: str, s):
    lo, hi = _naoqi(model, "crouch"), _naoqi(model, "stand")
    if key not in lo or key not in hi:
        raise InputError(postures_path(model.urdf_path), f"[naoqi.crouch] and [naoqi.stand] need '{key}'")
    return lo[key] + np.asarray(s, float) * (hi[key] - lo[key])


def hip_offset(model, s):
    """planar_hip - HipPitch (rad) at progress ``s``: linear between Crouch's and Stand's offsets."""
    c0 = model.posture("crouch")[2] - _naoqi(model, "crouch")["HipPitch"]
    c1 = model.posture("stand")[2] - _naoqi(model, "stand")["HipPitch"]
    return c0 + np.asarray(s, float) * (c1 - c0)


def planar_hip(model, ankle, knee, hip_pitch):
    """The planar hip angle (rad) for NAO's HipPitch at this ankle and knee."""
    return np.asarray(hip_pitch, float) + hip_offset(model, progress(model, ankle, knee))


def nao_hip_pitch(model, ankle, knee, planar_hip_rad):
    """NAO's HipPitch (rad) for a planar hip angle at this ankle and knee (inverse of ``planar_hip``)."""
    return np.asarray(planar_hip_rad, float) - hip_offset(model, progress(model, ankle, knee))


def planar_from_nao(model, q_nao) -> np.ndarray:
    """(..., 3) (AnklePitch, KneePitch, HipPitch) -> (..., 3) planar (ankle, knee, hip)."""
    q = np.array(q_nao, dtype=float)
    q[..., 2] = planar_hip(model, q[..., 0], q[..., 1], q[..., 2])
    return q


def nao_from_planar(model, q_planar) -> np.ndarray:
    """(..., 3) planar (ankle, knee, hip) -> (..., 3) NAO (AnklePitch, KneePitch, HipPitch), rad.

    NAO's Crouch and Stand also use HipYawPitch, whose 45-degree axis pitches the torso as well, so
    the planar hip is not NAO's HipPitch: at each posture the postures file gives both
    (``[crouch]``/``[stand]`` planar, ``[naoqi.crouch]``/``[naoqi.stand]`` NAO). The rule used here:

    * progress ``s`` in [0, 1] along Crouch -> Stand is the projection of (ankle, knee) onto the
      segment from Crouch's (ankle, knee) to Stand's, clipped to [0, 1]. Ankle and knee are the same
      in both worlds, so ``s`` is known in both directions and the mapping is exactly invertible;
    * the hip offset ``planar_hip - HipPitch`` interpolates linearly in ``s`` between its value at
      Crouch and at Stand (both from the postures file);
    * NAO's other leg joints (HipYawPitch, HipRoll, AnkleRoll, per side) interpolate linearly in ``s``
      between their Crouch and Stand values.
    """
    q = np.array(q_planar, dtype=float)
    q[..., 2] = nao_hip_pitch(model, q[..., 0], q[..., 1], q[..., 2])
    return q


def nao_leg_angles(model, q_planar) -> dict[str, np.ndarray]:
    """All 12 NAO leg joint angles (rad) for planar states ``q_planar`` (..., 3), keyed by ALMemory
    joint name (``LHipYawPitch`` ... ``RAnkleRoll``). Pitch joints are the same on both sides;
    HipYawPitch, HipRoll and AnkleRoll follow the progress rule (per side where the file has
    ``_L``/``_R`` values)."""
    q = np.asarray(q_planar, float)
    s = progress(model, q[..., 0], q[..., 1])
    nao = nao_from_planar(model, q)
    pitch = dict(zip(PITCH_JOINTS, (nao[..., 0], nao[..., 1], nao[..., 2])))
    out = {}
    for side in SIDES:
        for joint in LEG_JOINTS:
            if joint in pitch:
                out[side + joint] = pitch[joint].copy()
                continue
            lo = _naoqi(model, "crouch")
            key = joint if joint in lo else f"{joint}_{side}"
            out[side + joint] = _interp_extra(model, key, s)
    return out
