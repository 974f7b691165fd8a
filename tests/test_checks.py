"""Safety checks: NAO's own routine passes; limits, speed, balance, start jumps and bad data fail."""

import numpy as np
import pinocchio as pin
import pytest

from standup.checks import check_route, position_bounds
from standup.cli import main
from standup.route import Route, write_route_csv
from standup.routines import minimum_jerk, stock_routine


def moved(model, goal, duration_s=4.0, dt_s=0.01, hold_s=0.0):
    """Minimum-jerk route from Crouch to ``goal``, then held for ``hold_s``."""
    start = model.posture("crouch")
    t = np.round(np.arange(0, duration_s + hold_s + dt_s / 2, dt_s), 12)
    s = minimum_jerk(t / duration_s)
    return Route(t, start + s[:, None] * (np.asarray(goal) - start))


def test_stock_crouch_to_stand_passes_every_check(model, config):
    report = check_route(stock_routine(model), model, config)
    assert report.passed, [r.detail for r in report.failed]


def test_nao_postures_sit_at_their_limits_and_the_tolerance_admits_exactly_them(model, config):
    lo, hi = position_bounds(model, config)
    stand, crouch = model.posture("stand"), model.posture("crouch")
    # The facts the tolerance exists for, from the URDF and the postures file:
    assert stand[1] < model.limits.lower[1] and model.limits.lower[1] - stand[1] < 1e-7
    assert 0 < model.limits.upper[1] - crouch[1] < config["checks"]["joint_limit_margin_rad"]
    assert lo[1] <= stand[1] and hi[1] >= crouch[1]
    c = config["checks"]
    # Crouch's knee may be exceeded by the posture tolerance; Stand's knee is capped by the URDF limit.
    assert hi[1] == pytest.approx(crouch[1] + c["posture_tolerance_rad"])
    assert lo[1] == pytest.approx(model.limits.lower[1] - c["limit_tolerance_rad"])
    assert hi[1] < model.limits.upper[1]
    # Elsewhere the margin applies: the hip's range is the URDF's less the margin.
    m = config["checks"]["joint_limit_margin_rad"]
    assert lo[2] == pytest.approx(model.limits.lower[2] + m) and hi[2] == pytest.approx(model.limits.upper[2] - m)


def test_route_crossing_the_knee_limit_fails_position_at_the_crossing(model, config):
    route = stock_routine(model)
    route.q[:, 1] -= 0.3 * np.exp(-((route.t - 3.5) / 0.2) ** 2)  # the knee overstretches near t = 3.5 s
    report = check_route(route, model, config)
    pos = report["position"]
    assert not pos.passed and pos.joint == "knee"
    expected = np.argmin(route.q[:, 1])
    assert pos.sample == expected
    assert pos.slack == pytest.approx(route.q[expected, 1] - position_bounds(model, config)[0][1])


def test_too_fast_route_fails_velocity_with_the_hand_computed_peak(model, config):
    route = moved(model, model.posture("stand"), duration_s=0.3)
    report = check_route(route, model, config)
    vel = report["velocity"]
    assert not vel.passed
    steps = np.abs(np.diff(route.q, axis=0) / np.diff(route.t)[:, None])
    assert vel.worst == pytest.approx(steps.max())
    assert vel.worst > model.limits.velocity.max()


def test_leaning_posture_tips_the_zmp_out_of_the_sole(model, config):
    goal = model.posture("stand") + np.array([-0.45, 0.0, 0.0])  # shank forward: the body leans over the toes
    route = moved(model, goal, duration_s=4.0, hold_s=1.0)
    report = check_route(route, model, config)
    zmp = report["zmp"]
    assert not zmp.passed
    # Held still at the end, the ZMP is the CoM's ground projection (Pinocchio's centerOfMass).
    data = model.ff_model.createData()
    qf = np.concatenate([[0, 0, 0, 0, 0, 0, 1.0], goal])
    com_x = pin.centerOfMass(model.ff_model, data, qf)[0]
    assert com_x > model.toe_x
    assert zmp.worst <= model.toe_x - com_x + 1e-6


def test_start_away_from_crouch_is_a_jump(model, config):
    route = stock_routine(model)
    route.q[0] += np.array([0.0, -0.2, 0.0])
    report = check_route(route, model, config)
    assert not report["start"].passed and report["start"].joint == "knee"
    assert report["start"].slack == pytest.approx(config["checks"]["start_tolerance_rad"] - 0.2)


def test_cli_exit_codes_pass_fail_bad_input(model, tmp_path, capsys):
    good, fast = tmp_path / "good.csv", tmp_path / "fast.csv"
    write_route_csv(good, stock_routine(model))
    write_route_csv(fast, moved(model, model.posture("stand"), duration_s=0.3))
    assert main(["check", str(good)]) == 0
    assert main(["check", str(fast)]) == 1
    out = capsys.readouterr().out
    assert "velocity  FAIL" in out
    assert main(["check", str(tmp_path / "missing.csv")]) == 2


def test_nan_and_backwards_time_are_failed_checks_not_bad_input(model, tmp_path, capsys):
    lines = (tmp_path / "x.csv")
    write_route_csv(lines, stock_routine(model))
    rows = lines.read_text().splitlines()
    nan_rows = rows.copy()
    nan_rows[100] = "0.99,nan,1.0,-0.5"
    (tmp_path / "nan.csv").write_text("\n".join(nan_rows) + "\n")
    back = rows.copy()
    back[50], back[51] = back[51], back[50]
    (tmp_path / "back.csv").write_text("\n".join(back) + "\n")
    assert main(["check", str(tmp_path / "nan.csv")]) == 1
    out = capsys.readouterr().out
    assert "finite    FAIL" in out and "sample 99" in out
    assert main(["check", str(tmp_path / "back.csv")]) == 1
    assert "time      FAIL" in capsys.readouterr().out


def test_margins_come_from_the_config(model, tmp_path):
    strict = tmp_path / "strict.toml"
    strict.write_text("[checks]\nzmp_margin_m = 0.04\n")  # more than the stock routine's 27.7 mm least margin
    route = tmp_path / "stock.csv"
    write_route_csv(route, stock_routine(model))
    assert main(["check", str(route)]) == 0
    assert main(["check", str(route), "--config", str(strict)]) == 1
