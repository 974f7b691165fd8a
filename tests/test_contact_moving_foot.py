"""Our ZMP and torques of a motion whose foot moves (``contact.moving_foot``), against Newton-Euler by hand and MuJoCo's contact forces."""

from __future__ import annotations

import numpy as np
import pytest

from standup.contact.moving_foot import moving_foot_rnea
from standup.model.route import Route, read_route_csv
from standup.model.sagittal import SagittalModel

LEARNED = __import__("pathlib").Path(__file__).resolve().parents[1] / "docs" / "reproduce_nao" / "route_4s.csv"


@pytest.fixture(scope="module")
def nao():
    return SagittalModel()


def _hand_floor_wrench(model, q, base, base_vel, base_acc):
    """(fx, fz, ty, zmp x) in the foot frame about its sole origin, of the robot held rigid at ``q``
    while its foot moves in the plane, by Newton-Euler over the links: each CoM's acceleration
    a_O + alpha x r - omega^2 r, the floor's force sum m (a - g), its moment sum r x m (a - g) +
    I_yy alpha (every joint turns about y, so each link's I_yy is that of the world's y)."""
    x, z, pitch = base
    omega, alpha = base_vel[2], base_acc[2]
    c, s = np.cos(pitch), np.sin(pitch)
    rot = np.array([[c, s], [-s, c]])  # (x, z) of a foot-frame vector in the world, rotation about +y
    force, moment = np.zeros(2), 0.0
    for k, (m, com) in enumerate(zip(model.link_masses(), model.link_coms(q))):
        r = rot @ com
        acc = np.array([base_acc[0], base_acc[1]]) + alpha * np.array([r[1], -r[0]]) - omega**2 * r
        f = m * (acc + np.array([0.0, model.gravity_m_s2]))
        force += f
        moment += r[1] * f[0] - r[0] * f[1] + model.link_inertia(k)[2][1, 1] * alpha
    fx, fz = rot.T @ force  # into the foot frame; the moment about y is the same in both
    return fx, fz, moment, -moment / fz


def test_with_the_foot_at_rest_it_is_the_fixed_foot_model(nao):
    rng = np.random.default_rng(1)
    for _ in range(5):
        q = rng.uniform(nao.limits.lower, nao.limits.upper)
        v, a = rng.normal(size=3), rng.normal(size=3) * 10
        full = moving_foot_rnea(nao, np.zeros(3), np.zeros(3), np.zeros(3), q, v, a)
        assert np.allclose(full[:6], nao.ground_wrench(q, v, a), atol=1e-10)
        assert np.allclose(full[6:], nao.rnea(q, v, a), atol=1e-10)


@pytest.mark.parametrize("base_acc", [(0.0, 0.0, 2.0), (0.3, -0.5, 0.0), (-0.2, 0.4, -3.0)])
def test_the_feet_own_acceleration_moves_the_zmp_as_newton_euler_by_hand(nao, base_acc):
    q = nao.posture("crouch")
    base, base_vel = np.array([0.01, -2e-4, 3e-3]), np.array([0.02, -0.01, 0.5])
    fx, fz, ty, zmp = _hand_floor_wrench(nao, q, base, base_vel, np.array(base_acc))
    full = moving_foot_rnea(nao, base, base_vel, base_acc, q, np.zeros(3), np.zeros(3))
    assert full[[0, 2, 4]] == pytest.approx([fx, fz, ty], abs=1e-9)
    w = moving_foot_rnea(nao, base, base_vel, base_acc, q, np.zeros(3), np.zeros(3))
    assert -w[4] / w[2] == pytest.approx(zmp, abs=1e-12)
    # and the foot-fixed formula misses it: a pitch acceleration of 1 rad/s^2 is millimetres of ZMP
    if base_acc[2]:
        assert abs(zmp - nao.zmp(q)) > 1e-3


@pytest.mark.slow
def test_mujocos_centre_of_pressure_is_our_zmp_of_a_start_from_rest_with_the_feet_motion(nao):
    """The learned routine's first 0.2 s: it starts moving (about 0.16 rad/s, 2 rad/s^2) from rest, the
    foot rocks on the soft contact, and the foot-fixed ZMP misses MuJoCo's centre of pressure by
    millimetres; with the foot's own motion, our ZMP (Pinocchio, no MuJoCo) is MuJoCo's to 0.05 mm."""
    pytest.importorskip("mujoco")
    from standup.config.load import load_config
    from standup.contact.simulation import simulate

    full = read_route_csv(LEARNED)
    start = full.t <= 0.2 + 1e-9
    result = simulate(nao, Route(full.t[start], full.q[start]), load_config())
    cop = result.agreement["cop_vs_zmp"]
    assert cop["samples_without_contact"] == 0
    assert cop["max_abs_diff_simulated_motion_foot_fixed_m"] > 1e-3  # the case has the cause in it
    assert cop["max_abs_foot_pitch_acceleration_rad_s2"] > 0.1
    # 0.05 mm: MuJoCo's centre of pressure leaves out the friction's moment about the sole plane
    # (contact points 0.1 mm deep, friction up to a tenth of the normal force)
    assert cop["max_abs_diff_simulated_motion_m"] < 5e-5
    torque = result.agreement["torque_vs_rnea"]
    assert max(torque["max_abs_diff_nm"].values()) < 1e-6
    assert max(torque["max_abs_diff_foot_fixed_nm"].values()) > 1e-2
