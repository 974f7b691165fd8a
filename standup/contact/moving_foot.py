"""Our inverse dynamics of a motion whose foot moves: Pinocchio's free-flyer RNEA with the foot's own pose, speed and acceleration."""

from __future__ import annotations

import numpy as np
import pinocchio as pin


def _pitch_rotation(pitch: float) -> np.ndarray:
    """Rotation about +y by ``pitch`` (rad): the contact model's base hinge (+ = toe down)."""
    c, s = np.cos(pitch), np.sin(pitch)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def floating_base_state(base, base_vel, base_acc):
    """The free-flyer configuration (7,), velocity (6,) and acceleration (6,) of the foot in
    Pinocchio's convention (velocity and acceleration in the foot frame, the acceleration the time
    derivative of those components), from the contact model's planar base: pose (x m, z m, pitch
    rad), its time derivative (m/s, m/s, rad/s) and its second derivative (m/s^2, m/s^2, rad/s^2),
    all in the world."""
    x, z, pitch = (float(c) for c in base)
    xd, zd, pd = (float(c) for c in base_vel)
    xdd, zdd, pdd = (float(c) for c in base_acc)
    r = _pitch_rotation(pitch)
    config = np.concatenate([[x, 0.0, z], pin.Quaternion(r).coeffs()])
    omega = np.array([0.0, pd, 0.0])
    v_local = r.T @ np.array([xd, 0.0, zd])
    a_local = r.T @ np.array([xdd, 0.0, zdd]) - np.cross(omega, v_local)
    return config, np.concatenate([v_local, omega]), np.concatenate([a_local, [0.0, pdd, 0.0]])


def moving_foot_rnea(model, base, base_vel, base_acc, q, v, a) -> np.ndarray:
    """(9,): the wrench [fx, fy, fz, tx, ty, tz] (N, N m) the floor must apply to the foot, in the
    foot frame about its sole origin, then the joint torques (N m), for the robot ``model`` (a
    SagittalModel) whose foot has the planar motion ``base``/``base_vel``/``base_acc``
    (``floating_base_state``) and whose joints have angles ``q`` (rad), speeds ``v`` (rad/s) and
    accelerations ``a`` (rad/s^2). With the foot at rest: ``SagittalModel.ground_wrench`` and
    ``SagittalModel.rnea``."""
    config, vel, acc = floating_base_state(base, base_vel, base_acc)
    qf = np.concatenate([config, np.asarray(q, float)])
    vf = np.concatenate([vel, np.asarray(v, float)])
    af = np.concatenate([acc, np.asarray(a, float)])
    return np.array(pin.rnea(model.ff_model, model.ff_data, qf, vf, af))
