"""The Eq. 2 response to a ramped command against scipy's lsim, one joint and a whole basis at once."""

import numpy as np
import pytest
from scipy import signal

from standup.model.motor import JointMotor
from standup.model.servo_response import fine_step, ramped_response

MOTORS = [(0.0098, 1.4), (0.0097, 0.9), (0.0021, 4.95)]  # the paper's ankle, knee, hip


@pytest.mark.parametrize("w, zeta", MOTORS)
def test_ramped_response_equals_scipy_lsim_with_linear_input(w, zeta):
    t = np.arange(0, 0.8 + 1e-12, 1e-3)
    u = 0.4 + 0.3 * np.sin(9 * t) + 0.5 * t
    q, v, _ = ramped_response(JointMotor(w, zeta), 1e-3, u)
    den = [w**2, 2 * w * zeta, 1.0]
    _, y, _ = signal.lsim(signal.lti([1.0], den), u - u[0], t)
    _, speed, _ = signal.lsim(signal.lti([1.0, 0.0], den), u - u[0], t)  # s G(s)
    assert np.abs(q - (y + u[0])).max() < 1e-9
    assert np.abs(v - speed).max() < 1e-7


@pytest.mark.parametrize("w, zeta", MOTORS)
def test_ramped_response_from_rest_away_from_the_first_command_equals_scipy_lsim(w, zeta):
    """At rest at 0.2 rad while the command starts at 0.5 rad (a step at t = 0, then a ramp)."""
    t = np.arange(0, 0.5 + 1e-12, 1e-3)
    u = 0.5 + 0.4 * t
    q, _, _ = ramped_response(JointMotor(w, zeta), 1e-3, u, 0.2)
    _, y, _ = signal.lsim(signal.lti([1.0], [w**2, 2 * w * zeta, 1.0]), u - 0.2, t)  # from zero state
    assert np.abs(q - (y + 0.2)).max() < 1e-9


def test_a_basis_of_columns_responds_as_each_column_alone():
    motor = JointMotor(*MOTORS[1])
    rng = np.random.default_rng(0)
    cols = np.cumsum(rng.normal(size=(300, 4)) * 1e-3, axis=0)
    q, _, a = ramped_response(motor, 2e-3, cols)
    for k in range(4):
        qk, _, ak = ramped_response(motor, 2e-3, cols[:, k])
        assert np.allclose(q[:, k], qk, atol=1e-14) and np.allclose(a[:, k], ak, atol=1e-9)


def test_fine_step_divides_the_cycle():
    assert fine_step(0.01, 0.001) == pytest.approx((0.001, 10))
    step, n = fine_step(0.01, 0.003)
    assert n == 4 and step * n == pytest.approx(0.01)
