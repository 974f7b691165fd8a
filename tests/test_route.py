"""Route CSV: round trip, and the problems that make a file bad input."""

from __future__ import annotations

import numpy as np
import pytest

from standup.evaluate.routines import stock_routine
from standup.io.exceptions import InputError
from standup.model.minimum_jerk import minimum_jerk
from standup.model.route import Route, read_route_csv, write_route_csv


def test_round_trip_is_exact(tmp_path):
    rng = np.random.default_rng(0)
    route = Route(np.arange(5) * 0.01, rng.normal(size=(5, 3)))
    back = read_route_csv(write_route_csv(tmp_path / "r.csv", route))
    np.testing.assert_array_equal(back.t, route.t)
    np.testing.assert_array_equal(back.q, route.q)


@pytest.mark.parametrize("text, words", [
    ("t,ankle,knee\n0,1,2\n", ["header"]),
    ("t,ankle,knee,hip\n0,1,2,3\n", ["at least 2"]),
    ("t,ankle,knee,hip\n0,1,2,3\n0,1,2,3\n", ["strictly increasing", "row 2"]),
    ("t,ankle,knee,hip\n0,1,2,3\n0.1,nan,2,3\n", ["non-finite", "row 2"]),
    ("t,ankle,knee,hip\n0,1,2,3\n0.1,x,2,3\n", ["not numeric"]),
    ("t,ankle,knee,hip\n0.5,1,2,3\n0.6,1,2,3\n", ["start at 0"]),
])
def test_bad_route_files(tmp_path, text, words):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    with pytest.raises(InputError) as err:
        read_route_csv(path)
    assert "bad.csv" in str(err.value)
    for w in words:
        assert w in str(err.value)


def test_lenient_read_keeps_nan_for_the_checks(tmp_path):
    path = tmp_path / "nan.csv"
    path.write_text("t,ankle,knee,hip\n0,1,2,3\n0.1,nan,2,3\n")
    assert np.isnan(read_route_csv(path, strict=False).q[1, 0])


def test_minimum_jerk_profile_is_smooth_at_both_ends():
    s = np.linspace(0, 1, 1001)
    y = minimum_jerk(s)
    dy = np.gradient(y, s)
    assert y[0] == 0 and y[-1] == 1
    assert abs(dy[0]) < 1e-3 and abs(dy[-1]) < 1e-3
    assert dy.max() == pytest.approx(1.875, abs=1e-3)  # 30 s^2 (1 - s)^2 at s = 1/2


def test_stock_routine_runs_crouch_to_stand_in_4s_at_10ms(nao):
    route = stock_routine(nao)
    assert len(route) == 401 and route.duration_s == pytest.approx(4.0)
    np.testing.assert_array_equal(route.q[0], nao.posture("crouch"))
    np.testing.assert_allclose(route.q[-1], nao.posture("stand"), atol=1e-15)
