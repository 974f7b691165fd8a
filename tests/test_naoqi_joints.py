"""The planar hip <-> NAO HipPitch mapping and the other leg joints along Crouch -> Stand."""

import numpy as np
import pytest

from standup.model.sagittal import SagittalModel
from standup.nao import joints as nj


@pytest.fixture(scope="module")
def model():
    return SagittalModel()


def test_postures_map_to_the_naoqi_values_of_the_postures_file(model):
    for name in ("crouch", "stand"):
        q = model.posture(name)
        nao = model.posture_extras["naoqi"][name]
        assert nj.nao_hip_pitch(model, q[0], q[1], q[2]) == pytest.approx(nao["HipPitch"], abs=1e-12)
        angles = nj.nao_leg_angles(model, q)
        assert angles["LHipYawPitch"] == pytest.approx(nao["HipYawPitch"], abs=1e-12)
        assert angles["RHipRoll"] == pytest.approx(nao["HipRoll_R"], abs=1e-12)
        assert angles["LAnkleRoll"] == pytest.approx(nao["AnkleRoll_L"], abs=1e-12)
        assert angles["RKneePitch"] == pytest.approx(q[1], abs=1e-12)


def test_progress_is_zero_at_crouch_one_at_stand_and_half_midway(model):
    c, s = model.posture("crouch"), model.posture("stand")
    m = 0.5 * (c + s)
    assert nj.progress(model, c[0], c[1]) == pytest.approx(0.0)
    assert nj.progress(model, s[0], s[1]) == pytest.approx(1.0)
    assert nj.progress(model, m[0], m[1]) == pytest.approx(0.5)
    # beyond the ends it is clipped
    assert nj.progress(model, c[0] - 1, c[1] + 1) == 0.0


def test_midway_hip_offset_is_the_mean_of_the_posture_offsets(model):
    off_c = -0.8768682343 - (-0.699999988)
    off_s = 0.006736861695 - 0.12741895
    assert nj.hip_offset(model, 0.5) == pytest.approx(0.5 * (off_c + off_s), abs=1e-9)


def test_planar_and_nao_conversions_invert_each_other(model):
    rng = np.random.default_rng(1)
    q = rng.uniform(model.limits.lower, model.limits.upper, size=(50, 3))
    back = nj.planar_from_nao(model, nj.nao_from_planar(model, q))
    np.testing.assert_allclose(back, q, atol=1e-12)
    np.testing.assert_array_equal(nj.nao_from_planar(model, q)[:, :2], q[:, :2])
