"""The torque-speed envelope against the hand-computed motor line of NAO's merged leg joints."""

import math

import numpy as np

from standup.config.load import load_config
from standup.model.envelope import TorqueSpeedEnvelope
from standup.model.sagittal import SagittalModel


def test_envelope_is_two_re_max_24_motors_behind_gear_130_85():
    config = load_config()
    env = TorqueSpeedEnvelope.from_config(config, efficiency=1.0)
    assert math.isclose(env.stall_torque_nm, 2 * 130.85 * 0.0595, rel_tol=1e-12)  # 15.57 N m
    assert math.isclose(env.no_load_speed_rad_s, 8000 * 2 * math.pi / 60 / 130.85, rel_tol=1e-12)  # 6.402 rad/s
    # the infeasible optimum sample: knee 6.2 rad/s under 2.3 N m
    assert math.isclose(float(env.usage(2.3, 6.2)), 2.3 / (2 * 130.85 * 0.0595) + 6.2 * 130.85 / (8000 * math.pi / 30),
                        rel_tol=1e-12)
    assert env.usage(2.3, 6.2) > 1.1
    np.testing.assert_allclose(env.torque_limit([0.0, env.no_load_speed_rad_s, 10.0]), [env.stall_torque_nm, 0, 0])


def test_envelope_no_load_speed_is_the_urdf_velocity_limit_and_efficiency_scales_torque():
    config = load_config()
    model = SagittalModel()
    env = TorqueSpeedEnvelope.from_config(config)
    np.testing.assert_allclose(model.limits.velocity, env.no_load_speed_rad_s, rtol=1e-5)
    eta = config.electrical.gear_efficiency
    assert math.isclose(env.stall_torque_nm, eta * TorqueSpeedEnvelope.from_config(config, 1.0).stall_torque_nm)
