"""The MuJoCo contact model against closed-form answers, before it is trusted with the robot."""

from __future__ import annotations

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")

from standup.config.load import load_config  # noqa: E402
from standup.contact.model import (  # noqa: E402
    ContactModel,
    add_floor,
    add_planar_base,
    add_sole_box,
    build_contact_model,
    new_spec,
    set_inertia,
    sole_contact,
)
from standup.model.sagittal import SagittalModel  # noqa: E402

G = 9.81


def _block(mass, com_x, friction, half=(0.05, 0.03, 0.02)):
    """A rigid box on the floor with the planar base: sole from -half_x to +half_x."""
    spec = new_spec(2e-4, G)
    add_floor(spec, friction)
    body = spec.worldbody.add_body(name="block")
    add_planar_base(body)
    set_inertia(body, mass, [com_x, 0.0, half[2]], np.diag([1e-3, 1e-3, 1e-3]))
    add_sole_box(body, -half[0], half[0], 2 * half[2], 2 * half[1], friction)
    m = spec.compile()
    cm = ContactModel(model=m, sole_geom=mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "sole"),
                      floor_geom=mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "floor"), heel_site=0, toe_site=1,
                      foot_body=1, joint_qpos=np.array([], int), heel_x=-half[0], toe_x=half[0])
    return cm, mujoco.MjData(m)


def _settle(cm, data, seconds, force_x=0.0):
    n = int(round(seconds / cm.model.opt.timestep))
    for _ in range(n):
        data.qfrc_applied[0] = force_x
        mujoco.mj_step(cm.model, data)
    base = data.qpos[:3].copy()
    mujoco.mj_forward(cm.model, data)
    return sole_contact(cm, data, base)


def test_a_block_resting_on_the_floor_is_held_by_its_weight_at_its_centre_of_mass():
    mass, com_x = 2.5, 0.013
    cm, data = _block(mass, com_x, friction=0.7)
    fn, cop = _settle(cm, data, 1.0)
    assert fn == pytest.approx(mass * G, rel=1e-4)
    assert cop == pytest.approx(com_x, abs=1e-4)  # statics: the centre of pressure lies under the CoM


@pytest.mark.parametrize("share, slides", [(0.5, False), (1.5, True)])
def test_a_pushed_block_slides_only_beyond_coulomb_friction(share, slides):
    mass, mu, seconds = 1.0, 0.6, 0.5
    cm, data = _block(mass, 0.0, friction=mu)
    _settle(cm, data, 0.3)
    x0 = data.qpos[0]
    push = share * mu * mass * G
    _settle(cm, data, seconds, force_x=push)
    moved = data.qpos[0] - x0
    if slides:  # x = a t^2 / 2 with a = (F - mu m g) / m
        assert moved == pytest.approx(0.5 * (push - mu * mass * G) / mass * seconds**2, rel=0.03)
    else:
        assert abs(moved) < 1e-3


def test_a_single_link_pendulum_swings_with_its_analytic_small_angle_period():
    mass, length, i_com = 0.8, 0.12, 2.0e-3
    spec = new_spec(1e-4, G)
    link = spec.worldbody.add_body(name="link", pos=[0.0, 0.0, 1.0])
    set_inertia(link, mass, [0.0, 0.0, -length], np.diag([i_com, i_com, i_com]))
    link.add_joint(name="hinge", type=mujoco.mjtJoint.mjJNT_HINGE, axis=[0.0, -1.0, 0.0])
    m = spec.compile()
    data = mujoco.MjData(m)
    data.qpos[0] = 0.02
    n = int(round(3.0 / m.opt.timestep))
    angle = np.empty(n)
    for k in range(n):
        mujoco.mj_step(m, data)
        angle[k] = data.qpos[0]
    t = (np.arange(n) + 1) * m.opt.timestep
    down = np.flatnonzero((angle[:-1] > 0) & (angle[1:] <= 0))
    crossings = t[down] + angle[down] / (angle[down] - angle[down + 1]) * m.opt.timestep
    period = np.mean(np.diff(crossings))
    expected = 2 * np.pi * np.sqrt((i_com + mass * length**2) / (mass * G * length))
    assert period == pytest.approx(expected, rel=2e-3)


def test_the_robot_model_carries_the_urdf_masses_inertias_and_gravity_exactly():
    model = SagittalModel()
    config = load_config()
    cm = build_contact_model(model, config)
    rotor = config["simulate"]["rotor_inertia_kg_m2"] * np.eye(3)  # the drives' inertia, MuJoCo's armature
    data = mujoco.MjData(cm.model)
    rng = np.random.default_rng(0)
    for _ in range(5):
        q = rng.uniform(model.limits.lower, model.limits.upper)
        data.qpos[:] = 0.0
        data.qpos[cm.joint_qpos] = q
        mujoco.mj_forward(cm.model, data)
        full = np.zeros((cm.model.nv, cm.model.nv))
        mujoco.mj_fullM(cm.model, data, full)
        assert np.allclose(full[3:, 3:], model.mass_matrix(q) + rotor, atol=1e-9)  # joints' block: fixed-foot D(q)
        assert np.allclose(data.qfrc_bias[3:], model.gravity_torques(q), atol=1e-9)
        assert np.allclose(data.subtree_com[cm.foot_body][[0, 2]], model.com(q), atol=1e-9)
    assert cm.model.body_mass.sum() == pytest.approx(model.total_mass, rel=1e-12)
    assert np.allclose(cm.model.jnt_range[3:], np.column_stack([model.limits.lower, model.limits.upper]))
