"""The simulated NAO: joints follow the motor model, limp joints stay, currents come from RNEA."""

import numpy as np
import pytest
from scipy import signal
from scipy.interpolate import PchipInterpolator

from standup.config import load_config
from standup.electrical import DCMotorModel
from standup.model import SagittalModel
from standup.sim_robot import JOINTS, ALMemory, ALMotion, SimulatedNao, nao_posture


class Clock:
    def __init__(self):
        self.t = 50.0

    def __call__(self):
        return self.t


@pytest.fixture
def sim():
    config = load_config()
    clock = Clock()
    model = SagittalModel()
    return SimulatedNao(model, config, DCMotorModel.from_config(config), clock=clock), clock, config


def test_joint_follows_the_second_order_model_like_scipy(sim):
    robot, clock, config = sim
    robot.stiffness[:] = 1.0
    start = robot.q[JOINTS.index("LKneePitch")]
    keys_t = np.array([0.2, 0.4, 0.6])
    keys = start + np.array([0.3, 0.1, 0.2])
    robot.start_motion(["LKneePitch"], [keys], [keys_t])
    t = np.arange(0.0, 0.8, 0.001)
    measured = []
    for tk in t:
        clock.t = 50.0 + tk
        measured.append(robot.read(["LKneePitch"], "position")[0])
    u = PchipInterpolator(np.r_[0.0, keys_t], np.r_[start, keys])(np.minimum(t, 0.6))
    m = config["motor"]["knee"]
    w, z = m["omega_s"], m["zeta"]
    ref = signal.lsim(signal.lti([1.0], [w * w, 2 * w * z, 1.0]), u - start, t, interp=True)[1] + start
    assert np.abs(np.array(measured) - ref).max() < 2e-4  # 1 ms steps, midpoint-held command


def test_limp_joints_ignore_commands(sim):
    robot, clock, _ = sim
    before = robot.q.copy()
    ALMotion(robot)  # the service exists without stiffness
    robot.start_motion(["LHipPitch"], [np.array([before[JOINTS.index("LHipPitch")] + 0.5])], [np.array([0.1])])
    clock.t += 0.5
    assert robot.read(JOINTS, "position") == pytest.approx(before)


def test_currents_at_rest_are_the_dc_model_of_the_gravity_torque(sim):
    robot, clock, config = sim
    clock.t += 0.2
    memory = ALMemory(robot)
    keys = [f"Device/SubDeviceList/{j}/ElectricCurrent/Sensor/Value" for j in ("LKneePitch", "RKneePitch")]
    got = memory.getListData(keys)
    model = robot.model
    tau = model.gravity_torques(model.posture("crouch"))
    expected = DCMotorModel.from_config(config).motor_current(tau, np.zeros(3))[1]
    assert got == pytest.approx([expected, expected], rel=1e-6)
    assert nao_posture(model, "crouch")["LHipPitch"] == pytest.approx(model.posture_extras["naoqi"]["crouch"]["HipPitch"])


def test_unknown_memory_key_is_an_error(sim):
    robot, _, _ = sim
    with pytest.raises(RuntimeError):
        ALMemory(robot).getData("Device/SubDeviceList/LNose/Position/Sensor/Value")
