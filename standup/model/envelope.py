"""The DC motors' torque-speed envelope of each merged joint: what a route may ask of NAO's motors."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from standup.config.sections import Config
from standup.io.exceptions import InputError


@dataclass(frozen=True)
class TorqueSpeedEnvelope:
    """The torque-speed line of a merged joint (same for ankle, knee and hip: the same motors and gear).

    A DC motor at its supply voltage delivers at most its stall torque at rest and nothing at its
    no-load speed, linearly in between: |tau_m| / tau_stall + |w_m| / w_0 <= 1. A merged sagittal joint
    is ``motors_per_joint`` such motors (left and right leg) behind a gear of ratio G and efficiency
    eta, so at the joint (torque tau, speed qd):

        usage = |tau| / (motors * G * eta * tau_stall) + |qd| * G / w_0 <= 1.

    Constants come from ``[electrical]`` (stall torque, no-load speed, gear ratio, efficiency, motors
    per joint), each documented with its source in ``standup/config/defaults.toml``.
    """

    stall_torque_nm: float      # joint torque (N m) at rest: motors * G * eta * motor stall torque
    no_load_speed_rad_s: float  # joint speed (rad/s) at zero torque: motor no-load speed / G

    @classmethod
    def from_config(cls, config: Config, efficiency: float | None = None) -> "TorqueSpeedEnvelope":
        """From ``[electrical]``; ``efficiency`` overrides ``gear_efficiency`` (e.g. 1 for the loosest line)."""
        e = config.electrical
        eta = e.gear_efficiency if efficiency is None else efficiency
        if efficiency is not None and not 0 < efficiency <= 1:
            raise InputError("efficiency", f"must be in (0, 1], not {efficiency}")
        stall = e.motors_per_joint * e.gear_ratio * eta * e.motor_stall_torque_nm
        no_load = e.motor_no_load_speed_rpm * 2.0 * math.pi / 60.0 / e.gear_ratio
        return cls(float(stall), float(no_load))

    def usage(self, tau_nm, qd_rad_s) -> np.ndarray:
        """|tau| / stall + |qd| / no-load (dimensionless, elementwise); <= 1 inside the envelope."""
        return (np.abs(np.asarray(tau_nm, float)) / self.stall_torque_nm
                + np.abs(np.asarray(qd_rad_s, float)) / self.no_load_speed_rad_s)

    def torque_limit(self, qd_rad_s) -> np.ndarray:
        """Largest |torque| (N m) available at joint speed ``qd_rad_s`` (0 at and beyond no-load speed)."""
        frac = 1.0 - np.abs(np.asarray(qd_rad_s, float)) / self.no_load_speed_rad_s
        return self.stall_torque_nm * np.clip(frac, 0.0, None)
