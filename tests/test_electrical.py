"""The DC motor model's current, P = V I, and the least-squares fit of the torque constant."""

import numpy as np
import pytest

from standup.config.load import load_config, overlay
from standup.io.exceptions import InputError
from standup.model.electrical import (
    DCMotorModel,
    electrical_power_w,
    fit_torque_constant,
)


@pytest.fixture
def motor():
    return DCMotorModel.from_config(load_config())


def test_current_is_torque_over_gear_efficiency_and_kt_plus_no_load_when_moving(motor):
    tau = np.array([[2.0, -1.0, 0.0]])
    omega = np.array([[1.0, 0.0, 0.01]])
    per_motor_nm = np.abs(tau) / 2
    expect = per_motor_nm / (130.85 * motor.gear_efficiency * motor.torque_constant_nm_a)
    expect += motor.no_load_current_a * np.array([[1.0, 0.0, 0.01 / motor.still_speed_rad_s]])
    np.testing.assert_allclose(motor.motor_current(tau, omega), expect, rtol=1e-12)
    np.testing.assert_allclose(motor.joint_current(tau, omega), 2 * expect, rtol=1e-12)


def test_electrical_power_is_voltage_times_current():
    assert electrical_power_w(0.193, 24.8) == pytest.approx(4.7864)  # Table 1, QL ankle


def test_terminal_voltage_adds_back_emf_at_motor_speed(motor):
    v = motor.terminal_voltage(np.zeros((1, 3)), np.array([[1.0, 0.0, 0.0]]))
    assert v[0, 0] == pytest.approx(motor.winding_resistance_ohm * motor.no_load_current_a
                                    + motor.torque_constant_nm_a * 130.85)


def test_fit_recovers_the_torque_constant_of_synthetic_noisy_currents(motor):
    rng = np.random.default_rng(3)
    n = 400
    tau = np.column_stack([np.linspace(-1.2, 0.2, n), 2.8 * np.cos(np.linspace(0, 2, n)), 0.1 * np.sin(np.linspace(0, 5, n))])
    omega = np.column_stack([np.sin(np.linspace(0, 3, n))] * 3)
    kt_true, i0_true = 0.02, 0.05
    c = 1.0 / (motor.gear_ratio * motor.gear_efficiency * kt_true)
    frac = np.minimum(1, np.abs(omega) / motor.still_speed_rad_s)
    current = np.abs(tau) * c + 2 * i0_true * frac + rng.normal(0, 0.005, size=tau.shape)
    fit = fit_torque_constant(motor, tau, omega, current)
    assert fit.torque_constant_nm_a["pooled"] == pytest.approx(kt_true, rel=0.02)
    assert fit.torque_constant_nm_a["knee"] == pytest.approx(kt_true, rel=0.02)
    assert fit.no_load_current_a["pooled"] == pytest.approx(i0_true, abs=0.005)
    assert fit.r2["knee"] > 0.99


def test_efficiency_above_one_is_bad_input():
    with pytest.raises(InputError, match="gear_efficiency"):
        DCMotorModel.from_config(overlay(load_config(), {"electrical": {"gear_efficiency": 1.5}}))


def test_motor_constants_are_consistent_with_the_torque_speed_line_at_the_supply():
    # the envelope's motor reaches its no-load speed and its stall torque at the supply voltage, so
    # back-EMF at no-load speed and R * stall current are both the supply voltage (Kt = Ke in SI)
    import math

    from standup.model.envelope import TorqueSpeedEnvelope

    config = load_config()
    e = config.electrical
    motor = DCMotorModel.from_config(config)
    env = TorqueSpeedEnvelope.from_config(config)
    w0_motor = e.motor_no_load_speed_rpm * 2 * math.pi / 60
    assert motor.torque_constant_nm_a * w0_motor == pytest.approx(e.voltage_v, rel=1e-4)
    stall_current = e.motor_stall_torque_nm / motor.torque_constant_nm_a
    assert motor.winding_resistance_ohm * stall_current == pytest.approx(e.voltage_v, rel=1e-4)
    # at the envelope's stall corner (joint at rest, full torque) each motor draws its stall current
    # and needs the whole supply across its winding
    at_stall = motor.motor_current(np.array([[env.stall_torque_nm, 0, 0]]), np.zeros((1, 3)))[0, 0]
    assert at_stall == pytest.approx(stall_current, rel=1e-9)
    assert motor.terminal_voltage(np.array([[env.stall_torque_nm, 0, 0]]), np.zeros((1, 3)))[0, 0] == \
        pytest.approx(e.voltage_v, rel=1e-4)
    # at the no-load corner the back-EMF alone is the supply
    v = motor.terminal_voltage(np.zeros((1, 3)), np.array([[env.no_load_speed_rad_s, 0, 0]]))[0, 0]
    assert v - motor.winding_resistance_ohm * motor.no_load_current_a == pytest.approx(e.voltage_v, rel=1e-4)
