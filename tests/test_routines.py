"""The two stock reconstructions: minimum jerk Crouch -> Stand, and Crouch -> StandInit -> Stand as
ALRobotPosture goes; both 4 s at 10 ms, both pass standup check; the band of savings against them."""

import json

import numpy as np
import pytest
from conftest import REFERENCE_PARAMS

from standup.cli import main
from standup.evaluate.checks import check_route
from standup.evaluate.comparison import baseline_band
from standup.evaluate.energy import evaluate_motion, motion_from_route
from standup.evaluate.routines import stock_routine, via_posture_routine
from standup.model.route import write_route_csv


def test_standinit_posture_is_naos_from_the_reference_parameters(model):
    ref = json.loads(REFERENCE_PARAMS.read_text())["postures_rad"]["StandInit"]
    assert ref["HipYawPitch"] == 0 and ref["HipRoll"] == 0  # the planar hip is then HipPitch itself
    np.testing.assert_allclose(model.posture("standinit"), [ref["AnklePitch"], ref["KneePitch"], ref["HipPitch"]],
                               atol=1e-9)


def test_via_standinit_passes_standinit_at_rest_with_equal_peak_speeds(model):
    route = via_posture_routine(model)
    assert len(route) == 401 and route.duration_s == pytest.approx(4.0)
    np.testing.assert_allclose(np.diff(route.t), 0.01, atol=1e-12)
    crouch, mid, stand = model.posture("crouch"), model.posture("standinit"), model.posture("stand")
    np.testing.assert_allclose(route.q[0], crouch, atol=1e-12)
    np.testing.assert_allclose(route.q[-1], stand, atol=1e-12)
    k = int(np.argmin(np.abs(route.q - mid).max(axis=1)))
    np.testing.assert_allclose(route.q[k], mid, atol=1e-12)
    # a minimum-jerk move over d in T peaks at 15/8 d / T: both moves equally fast (within a sample of timing)
    t_mid = route.t[k]
    peak1 = 15 / 8 * np.abs(mid - crouch).max() / t_mid
    peak2 = 15 / 8 * np.abs(stand - mid).max() / (4.0 - t_mid)
    assert peak1 == pytest.approx(peak2, rel=0.01)
    speed = np.abs(np.diff(route.q, axis=0) / 0.01).max(axis=1)
    assert speed[k - 1] < 0.01 * peak1 and speed[k] < 0.01 * peak1  # at rest at StandInit


@pytest.mark.parametrize("build", [stock_routine, via_posture_routine], ids=["minimum_jerk", "via_standinit"])
def test_both_reconstructions_pass_standup_check(model, config, build):
    report = check_route(build(model), model, config)
    assert report.passed, [r.detail for r in report.failed]


def test_band_gives_the_savings_against_both_reconstructions(model, config):
    routine = stock_routine(model)
    own = evaluate_motion(model, motion_from_route(routine, config), config).metrics
    band = baseline_band(model, config, own)
    assert set(band["saving_pct"]) == {"minimum_jerk", "via_standinit"}
    assert band["saving_pct"]["minimum_jerk"]["lost_energy"] == pytest.approx(0.0, abs=1e-9)
    via = evaluate_motion(model, motion_from_route(via_posture_routine(model), config), config).metrics["total"]
    for key in ("lost_energy", "electrical_power_w", "electrical_power_per_motor_w"):
        expect = 100 * (via[key] - own["total"][key]) / via[key]
        assert band["saving_pct"]["via_standinit"][key] == pytest.approx(expect, rel=1e-9)
        assert band["saving_pct_range"][key]["min"] == pytest.approx(min(expect, band["saving_pct"]["minimum_jerk"][key]))
        assert band["saving_pct_range"][key]["max"] == pytest.approx(max(expect, band["saving_pct"]["minimum_jerk"][key]))
    assert all(r["check_passed"] for r in band["reconstructions"].values())


@pytest.mark.slow
def test_evaluate_writes_the_band_against_stock_only(model, tmp_path):
    route = write_route_csv(tmp_path / "r.csv", via_posture_routine(model))
    out = tmp_path / "against_stock"
    assert main(["evaluate", str(route), "--optimal", "none", "--out", str(out)]) == 0
    m = json.loads((out / "metrics.json").read_text())
    assert m["baseline_band"]["saving_pct"]["via_standinit"]["lost_energy"] == pytest.approx(0.0, abs=1e-9)
    assert "Sensitivity to the stock reconstruction" in (out / "report.md").read_text()
    other = tmp_path / "against_route"
    assert main(["evaluate", str(route), "--baseline", str(route), "--optimal", "none", "--out", str(other)]) == 0
    assert "baseline_band" not in json.loads((other / "metrics.json").read_text())


def test_yardstick_rows_quote_the_band_and_the_per_motor_power(model, config):
    from standup.evaluate.report import yardstick_rows

    routine = via_posture_routine(model)
    a = evaluate_motion(model, motion_from_route(routine, config), config).metrics
    b = evaluate_motion(model, motion_from_route(stock_routine(model), config), config).metrics
    rows = yardstick_rows({"routine": a, "baseline": b, "baseline_band": baseline_band(model, config, a)})
    assert f"{a['total']['electrical_power_per_motor_w']:.4g}" in rows[0] and "23.31" in rows[0]
    via = next(r for r in rows if "'via_standinit'" in r)
    assert "+0.00 % / +0.00 %" in via  # the routine is that reconstruction itself
    assert any(r.startswith("| saving band") for r in rows)
