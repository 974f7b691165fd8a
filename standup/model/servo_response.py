"""What NAO's joints do with a commanded angle: the Eq. 2 motor model driven by a command ramping between samples."""

from __future__ import annotations

import numpy as np
from scipy.signal import lfilter

from standup.model.motor import JointMotor


def ramp_filter(motor: JointMotor, step_s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(b_angle, b_velocity, a): the exact step x[k+1] = Phi x[k] + G0 u[k] + G1 (u[k+1] - u[k]) / step_s of
    Eq. 2 for a command ramping between grid times (``JointMotor.hold_matrices`` of degree 1) as two
    second-order IIR filters in z^-1 from the command to the angle and to the velocity, sharing a."""
    phi, gamma = motor.hold_matrices(step_s, degree=1)
    late = gamma[:, 1] / step_s            # input vector of u[k + 1]
    early = gamma[:, 0] - late             # and of u[k]
    # (zI - Phi)^-1 = (z I + M) / det(zI - Phi), M = adj(-Phi) part; numerator z^2 late + z (early + M late) + M early
    m = np.array([[-phi[1, 1], phi[0, 1]], [phi[1, 0], -phi[0, 0]]])
    coeffs = np.array([late, early + m @ late, m @ early])  # (3, 2): z^2, z, 1 for (angle, velocity)
    a = np.array([1.0, -np.trace(phi), np.linalg.det(phi)])
    return coeffs[:, 0], coeffs[:, 1], a


def ramped_response(motor: JointMotor, step_s: float, commands):
    """The exact response of ``motor`` to ``commands`` (F,) or (F, m) rad on a uniform grid of ``step_s`` (s),
    the command ramping linearly from each grid time to the next (first-order hold: no jump for the joint
    to ring on), from rest at the first command. Returns (angle rad, velocity rad/s, acceleration rad/s^2),
    each shaped like ``commands``: the state at every grid time and Eq. 2's acceleration at that time's
    command. Linear in the commands, so it maps a whole basis at once (m columns)."""
    u = np.asarray(commands, float)
    first = u[:1]
    b_q, b_v, a = ramp_filter(motor, step_s)
    q = first + lfilter(b_q, a, u - first, axis=0)
    v = lfilter(b_v, a, u - first, axis=0)
    a_cont, b_cont = motor.state_matrices()
    acc = a_cont[1, 0] * q + a_cont[1, 1] * v + b_cont[1] * u
    return q, v, acc


def fine_step(cycle_s: float, servo_step_s: float) -> tuple[float, int]:
    """(step s, steps per cycle): the servo step shortened so that a whole number of them make one cycle."""
    per_cycle = max(1, int(np.ceil(cycle_s / servo_step_s - 1e-9)))
    return cycle_s / per_cycle, per_cycle


def settle_s(motors, time_constants: float) -> float:
    """How long (s) the joints take to settle after their command stops: ``time_constants`` times the
    slowest time constant 1 / min |Re(pole)| of ``motors`` (``JointMotor``s)."""
    slowest = min(float(np.min(np.abs(np.real(m.poles())))) for m in motors)
    return time_constants / slowest


def servo_grid(duration_s: float, cycle_s: float, servo_step_s: float, settle: float) -> tuple[np.ndarray, int]:
    """(t (F,) s, steps per cycle): the servo grid from 0 over a route of ``duration_s`` and the ``settle`` s
    after it (its last sample held), in whole cycles of ``cycle_s``, ``fine_step`` apart."""
    step, per_cycle = fine_step(cycle_s, servo_step_s)
    cycles = int(np.ceil((duration_s + settle) / cycle_s - 1e-9))
    return np.arange(cycles * per_cycle + 1) * step, per_cycle
