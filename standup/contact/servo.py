"""NAO's joint servo in the contact simulation: commanded angle -> Eq. 2 motor model -> stiff PD, torque-limited.

Each servo period (``[simulate] servo_period_s``, several physics steps ``timestep_s``):

1. the commanded angle (the route's not-a-knot cubic through its 10 ms samples,
   ``differentiate.commanded_angles``, held over a servo period, ``servo_period_s``) drives the joint's identified second-order motor model
   (``standup.model.motor``, the paper's Eq. 2 with ``[motor]`` constants), whose state is the
   reference angle q_ref and speed qd_ref: what the robot's joint would do if it tracked perfectly;
2. a PD servo tracks that reference, tau = kp (q_ref - q) + kd (qd_ref - qd), with kp = M_jj w^2
   and kd = 2 zeta M_jj w from the joint's own inertia M_jj (mass-matrix diagonal, foot fixed, at
   the start posture), the reference running linearly between the motor model's samples over
   the physics steps of the period, w = 2 pi ``servo_bandwidth_hz`` and zeta = ``servo_damping_ratio``: far
   stiffer than the motor model, so the joint follows Eq. 2's output;
3. |tau| is limited to the URDF effort limit and, where it applies, to the motors' torque-speed
   envelope at the joint's present speed (``standup.model.envelope``).

The damping term is MuJoCo's (an affine actuator bias), so the implicit integrator treats it
implicitly and stiff gains stay stable. That also means the torque a physics step applies is not
MuJoCo's ``actuator_force`` (the PD at the step's starting speed) but the PD at the step's end
speed, tau - kd (qd_next - qd), while the torque is not clamped (a clamped torque has no speed
derivative, MuJoCo applies it as it is): ``Servo.applied_torque``, what the record keeps.
"""

from __future__ import annotations

import numpy as np

from standup.config.sections import Config
from standup.model.envelope import TorqueSpeedEnvelope
from standup.model.motor import MotorModel


def envelope_for(model, config: Config) -> tuple[TorqueSpeedEnvelope | None, str]:
    """The torque-speed envelope the servos obey, and why. ``[simulate] torque_speed_envelope``:
    "on", "off", or "auto" = on when the URDF's velocity limits are the no-load speed of the
    ``[electrical]`` motors behind their gear (within ``envelope_match_fraction``), i.e. the URDF
    describes those motors (NAO); a reduced Talos or Romeo has other motors, so only its URDF
    effort limits apply."""
    mode = config.simulate.torque_speed_envelope
    if mode == "off":
        return None, "off ([simulate] torque_speed_envelope)"
    env = TorqueSpeedEnvelope.from_config(config)
    if mode == "on":
        return env, "on ([simulate] torque_speed_envelope)"
    tol = config.simulate.envelope_match_fraction
    match = np.all(np.abs(model.limits.velocity / env.no_load_speed_rad_s - 1.0) <= tol)
    if match:
        return env, (f"on: the URDF velocity limits are the [electrical] motors' no-load speed "
                     f"{env.no_load_speed_rad_s:.3f} rad/s")
    return None, ("off: the URDF velocity limits are not the [electrical] motors' no-load speed "
                  f"{env.no_load_speed_rad_s:.3f} rad/s (other motors); URDF effort limits only")


def implicit_step_torque(force, unclipped, kd, qd, qd_next, limit) -> np.ndarray:
    """The torque (N m) a PD actuator applied over one implicit-in-velocity MuJoCo step: its
    ``actuator_force`` ``force`` (at the step's starting speed ``qd``) moved to the end speed
    ``qd_next`` by its damping ``kd`` (N m s/rad), force - kd (qd_next - qd), where the PD's
    ``unclipped`` torque lies within ``limit``; a clipped torque has no speed derivative and is
    applied as it is."""
    clipped = np.abs(np.asarray(unclipped, float)) > np.asarray(limit, float)
    return np.asarray(force, float) - np.where(clipped, 0.0, np.asarray(kd) * (np.asarray(qd_next) - qd))


class Servo:
    """The three joint servos (ankle, knee, hip) of one simulation."""

    def __init__(self, model, config: Config, q0, timestep_s: float):
        sim = config.simulate
        self.motor = MotorModel.from_config(config, timestep_s)
        w = 2.0 * np.pi * sim.servo_bandwidth_hz
        inertia = np.diag(model.mass_matrix(np.asarray(q0, float)))
        self.kp = inertia * w**2                                  # N m / rad
        self.kd = 2.0 * sim.servo_damping_ratio * inertia * w  # N m s / rad
        self.effort = np.asarray(model.limits.effort, float)
        self.envelope, self.envelope_note = envelope_for(model, config)
        self.q_ref = np.asarray(q0, float).copy()
        self.qd_ref = np.zeros(3)

    def configure(self, mj_model) -> None:
        """Write the PD gains into the MuJoCo actuators (force = kp ctrl - kp q - kd qd)."""
        for k in range(3):
            mj_model.actuator_gainprm[k, :3] = (self.kp[k], 0.0, 0.0)
            mj_model.actuator_biasprm[k, :3] = (0.0, -self.kp[k], -self.kd[k])

    def torque_limit(self, qd) -> np.ndarray:
        """Largest |torque| (N m) per joint at joint speed ``qd`` (rad/s)."""
        limit = self.effort.copy()
        if self.envelope is not None:
            limit = np.minimum(limit, self.envelope.torque_limit(qd))
        return limit

    def set_limit(self, mj_model, qd) -> np.ndarray:
        """Set the actuators' torque range for the coming servo period from the speed ``qd`` (rad/s); returns it."""
        limit = self.torque_limit(qd)
        mj_model.actuator_forcerange[:3, 0] = -limit
        mj_model.actuator_forcerange[:3, 1] = limit
        return limit

    def applied_torque(self, force, setpoint, q, qd, qd_next, limit) -> np.ndarray:
        """The joint torques (N m) the physics step just taken applied (``implicit_step_torque``),
        from MuJoCo's ``actuator_force`` ``force`` at set point ``setpoint``, angle ``q`` and speed
        ``qd`` before the step, ``qd_next`` after it, torque limit ``limit``."""
        unclipped = self.kp * (np.asarray(setpoint) - q) - self.kd * np.asarray(qd)
        return implicit_step_torque(force, unclipped, self.kd, qd, qd_next, limit)

    def setpoint(self) -> np.ndarray:
        """The PD's set point (rad) for MuJoCo's actuator: q_ref + kd / kp qd_ref."""
        return self.q_ref + self.kd / self.kp * self.qd_ref

    def advance(self, command, substeps: int = 1) -> np.ndarray:
        """Hold ``command`` (rad) over one servo period of the motor model; returns the set points
        (substeps, 3) for the physics steps within the period, running linearly from the present
        reference to the next (the motor model's exact samples; no jump for the stiff PD to ring on)."""
        start = self.setpoint()
        self.q_ref, self.qd_ref, _ = self.motor.step(self.q_ref, self.qd_ref, command)
        frac = np.arange(substeps)[:, None] / substeps
        return start + frac * (self.setpoint() - start)
