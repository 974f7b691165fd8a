"""The identified second-order joint motor model (Eq. 2) and its exact discrete step, for every command hold."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import expm

from standup.config.sections import Config
from standup.io.exceptions import InputError
from standup.model.joints import JOINTS

MIN_STEP_S, MAX_STEP_S = 1e-3, 50e-3


@dataclass(frozen=True)
class JointMotor:
    """G(s) = 1 / (w^2 s^2 + 2 w zeta s + 1) from commanded to actual joint angle.

    ``omega_s`` (w) acts as a time constant in seconds, ``zeta`` is the damping ratio.
    """

    omega_s: float
    zeta: float

    def state_matrices(self) -> tuple[np.ndarray, np.ndarray]:
        """Continuous state space for x = (angle, velocity): x' = A x + B u."""
        w, z = self.omega_s, self.zeta
        a = np.array([[0.0, 1.0], [-1.0 / w**2, -2.0 * z / w]])
        b = np.array([0.0, 1.0 / w**2])
        return a, b

    def poles(self) -> np.ndarray:
        """Poles of G(s) in rad/s."""
        return np.roots([self.omega_s**2, 2 * self.omega_s * self.zeta, 1.0])

    def hold_matrices(self, dt_s: float, degree: int = 0) -> tuple[np.ndarray, np.ndarray]:
        """(Phi (2, 2), Gamma (2, degree + 1)) of the exact step x(t + dt_s) = Phi x(t) + Gamma (u, u', ..., u^(degree))(t)
        for a command that is a polynomial of ``degree`` over the step (0: held, zero-order hold; 1: a ramp,
        first-order hold; 3: a cubic), x = (angle rad, velocity rad/s), from the matrix exponential of the
        system augmented with the command's derivatives."""
        a, b = self.state_matrices()
        n = 3 + degree
        m = np.zeros((n, n))
        m[:2, :2], m[:2, 2] = a, b
        for k in range(degree):
            m[2 + k, 3 + k] = 1.0
        e = expm(m * dt_s)
        return e[:2, :2], e[:2, 2:]

    def discretize(self, dt_s: float) -> tuple[np.ndarray, np.ndarray]:
        """Exact zero-order-hold discretization: x[k+1] = Ad x[k] + Bd u[k] for a control step ``dt_s`` (s)."""
        if not (MIN_STEP_S - 1e-15 <= dt_s <= MAX_STEP_S + 1e-15):
            raise InputError("motor", f"step {dt_s} s outside {MIN_STEP_S}..{MAX_STEP_S} s")
        ad, gamma = self.hold_matrices(dt_s)
        return ad, gamma[:, 0]

    def ramp_column(self, dt_s: float) -> np.ndarray:
        """B1 (2,) of x[k+1] = Ad x[k] + Bd u0 + B1 r for a command u0 + r t ramping over the step (r in rad/s)."""
        return self.hold_matrices(dt_s, 1)[1][:, 1]

    def acceleration(self, angle, velocity, command):
        """Eq. 2's angular acceleration (rad/s^2) at an angle (rad), velocity (rad/s) and command (rad)."""
        a, b = self.state_matrices()
        return a[1, 0] * angle + a[1, 1] * velocity + b[1] * command


def joint_motors(config: Config) -> dict[str, JointMotor]:
    """Each joint's Eq. 2 motor model from the ``[motor.<joint>]`` sections, in joint order (ankle, knee, hip)."""
    return {j: JointMotor(getattr(config.motor, j).omega_s, getattr(config.motor, j).zeta) for j in JOINTS}


class MotorModel:
    """The three joint motors (ankle, knee, hip) at one control step ``dt_s`` (s): the one discrete step of
    Eq. 2 (``step``, the command held or ramping over the step) that the simulator's compiled kernel, the
    contact simulation's servo and ``respond`` use.
    """

    def __init__(self, motors: dict[str, JointMotor], dt_s: float):
        self.motors = motors
        self.dt_s = float(dt_s)
        mats = [motors[j].discretize(self.dt_s) for j in JOINTS]
        self.ad = np.array([m[0] for m in mats])  # (3, 2, 2)
        self.bd = np.array([m[1] for m in mats])  # (3, 2)
        self.a_cont = np.array([motors[j].state_matrices()[0] for j in JOINTS])
        self.b_cont = np.array([motors[j].state_matrices()[1] for j in JOINTS])
        self.b1 = np.array([motors[j].ramp_column(self.dt_s) for j in JOINTS])  # (3, 2) ramp columns

    @classmethod
    def from_config(cls, config: Config, dt_s: float) -> "MotorModel":
        """Build from the ``[motor.<joint>]`` sections of a configuration."""
        return cls(joint_motors(config), dt_s)

    def step(self, angle, velocity, command, start=None):
        """One step for all joints: returns (angle, velocity, acceleration) after ``dt_s`` with ``command``
        (rad) held, or, with ``start`` (rad), ramping from ``start`` to ``command`` over the step.
        Acceleration is the model's at the new sample, at ``command``."""
        x = np.stack([np.asarray(angle, float), np.asarray(velocity, float)], axis=-1)  # (3, 2)
        u = np.asarray(command, float)
        held = u if start is None else np.asarray(start, float)
        x_new = np.einsum("jik,jk->ji", self.ad, x) + self.bd * held[:, None]
        if start is not None:
            x_new = x_new + self.b1 * ((u - held) / self.dt_s)[:, None]
        acc = np.einsum("jk,jk->j", self.a_cont[:, 1, :], x_new) + self.b_cont[:, 1] * u
        return x_new[:, 0], x_new[:, 1], acc

    def respond(self, commands, angle0=None, velocity0=None):
        """Response to a (N, 3) command sequence (command k held over step k).

        Returns (angles, velocities, accelerations), each (N + 1, 3): sample 0 is the initial state
        (at rest at ``angle0``, default the first command), sample k + 1 follows command k.
        """
        commands = np.atleast_2d(np.asarray(commands, float))
        n = len(commands)
        q = np.empty((n + 1, 3))
        v = np.empty((n + 1, 3))
        acc = np.empty((n + 1, 3))
        q[0] = commands[0] if angle0 is None else angle0
        v[0] = 0.0 if velocity0 is None else velocity0
        acc[0] = self.a_cont[:, 1, 0] * q[0] + self.a_cont[:, 1, 1] * v[0] + self.b_cont[:, 1] * commands[0]
        for k in range(n):
            q[k + 1], v[k + 1], acc[k + 1] = self.step(q[k], v[k], commands[k])
        return q, v, acc
