"""What NAO's joints do with a commanded angle: the Eq. 2 motor model driven by a command ramping between samples."""

from __future__ import annotations

import numpy as np

from standup.model.motor import JointMotor


def ramped_response(motor: JointMotor, step_s: float, commands, angle0=None):
    """The exact response of ``motor`` to ``commands`` (F,) or (F, m) rad on a uniform grid of ``step_s`` (s),
    the command ramping linearly from each sample to the next (first-order hold: no jump for the joint to
    ring on), from rest at ``angle0`` (default the first command). Returns (angle rad, velocity rad/s,
    acceleration rad/s^2), each shaped like ``commands``: the state at every grid time, the acceleration
    Eq. 2's at that time's command. Linear in the commands, so it maps a whole basis at once (m columns)."""
    u = np.asarray(commands, float)
    flat = u.reshape(len(u), -1)
    phi, gamma = motor.hold_matrices(step_s, degree=1)  # x' = Phi x + Gamma (u, u')
    a, b = motor.state_matrices()
    x = np.zeros((2, flat.shape[1]))
    x[0] = flat[0] if angle0 is None else np.broadcast_to(np.asarray(angle0, float), flat.shape[1])
    q, v = np.empty_like(flat), np.empty_like(flat)
    for k in range(len(flat)):
        q[k], v[k] = x
        if k + 1 < len(flat):
            x = phi @ x + np.outer(gamma[:, 0], flat[k]) + np.outer(gamma[:, 1], (flat[k + 1] - flat[k]) / step_s)
    acc = a[1, 0] * q + a[1, 1] * v + b[1] * flat
    return q.reshape(u.shape), v.reshape(u.shape), acc.reshape(u.shape)


def fine_step(cycle_s: float, servo_step_s: float) -> tuple[float, int]:
    """(step s, steps per cycle): the servo step shortened so that a whole number of them make one cycle."""
    per_cycle = max(1, int(np.ceil(cycle_s / servo_step_s - 1e-9)))
    return cycle_s / per_cycle, per_cycle
