"""Resampling a learned route to the 4 s routine: exact ends, time stretch, smoothness."""

import numpy as np
import pytest

from standup.config import load_config
from standup.model import SagittalModel
from standup.resample import resample_route, route_4s
from standup.route import Route, validate_route
from standup.routines import minimum_jerk


@pytest.fixture(scope="module")
def model():
    return SagittalModel()


def test_a_smooth_route_is_reproduced_on_the_new_time_base(model):
    """A minimum-jerk Crouch->Stand route over 3 s at 50 ms, resampled to 4 s, equals the same
    minimum-jerk profile over 4 s (closed form), to spline accuracy."""
    crouch, stand = model.posture("crouch"), model.posture("stand")
    t = np.arange(61) * 0.05
    src = Route(t, crouch + minimum_jerk(t / 3.0)[:, None] * (stand - crouch))
    out = resample_route(src, crouch, stand, 4.0, 0.01)
    expected = crouch + minimum_jerk(out.t / 4.0)[:, None] * (stand - crouch)
    np.testing.assert_allclose(out.q, expected, atol=2e-4)


def test_routine_starts_at_crouch_ends_at_stand_even_when_the_route_stops_short(model):
    crouch, stand = model.posture("crouch"), model.posture("stand")
    t = np.arange(41) * 0.05
    short = stand + np.array([0.08, 0.05, -0.07])  # within a stand tolerance, not on Stand
    src = Route(t, crouch + minimum_jerk(t / t[-1])[:, None] * (short - crouch))
    out = route_4s(src, model, load_config())
    validate_route(out)
    assert len(out) == 401 and out.t[-1] == 4.0
    np.testing.assert_array_equal(out.q[0], crouch)
    np.testing.assert_array_equal(out.q[-1], stand)
    # smooth: velocity and acceleration by finite differences stay bounded and continuous
    v = np.diff(out.q, axis=0) / 0.01
    acc = np.diff(v, axis=0) / 0.01
    assert np.max(np.abs(v)) < 2.0
    assert np.max(np.abs(np.diff(acc, axis=0))) < 0.5  # no jumps in acceleration (rad/s^2 per sample)
    np.testing.assert_allclose(v[0], 0.0, atol=0.05)
    np.testing.assert_allclose(v[-1], 0.0, atol=0.05)
