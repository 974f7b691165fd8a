"""The default `standup reproduce` recorded in docs/reproduce_nao meets issue 12's targets on its own files:
the calibration winner lies inside the grid on every axis, >= 90 % of the best-of-N runs stood, and the
sent 4 s routine's CoM x mean (recomputed from route_4s.csv with Pinocchio) is at most 6 mm."""

import json
import tomllib
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from eq2_reference import eq2_every_ms

from standup.config.load import load_config
from standup.model.route import Route
from standup.model.sagittal import bundled_urdf
from standup.protocol.grid import PARAMETERS

RUN = Path(__file__).resolve().parent.parent / "docs" / "reproduce_nao"


def _metrics() -> dict:
    return json.loads((RUN / "metrics.json").read_text())


def test_the_recorded_run_used_the_default_grid_and_its_winner_is_inside_it_on_every_axis():
    grid = tomllib.loads((RUN / "config.toml").read_text())["calibration"]["grid"]
    default = load_config().calibration.grid
    assert {n: list(grid[n]) for n in PARAMETERS} == {n: list(getattr(default, n)) for n in PARAMETERS}  # default protocol
    winner = _metrics()["protocol"]["best_params"]
    for name in PARAMETERS:
        values = sorted(grid[name])
        assert winner[name] in values
        assert values[0] < winner[name] < values[-1], f"{name} = {winner[name]} sits on the grid's edge {values}"


def test_at_least_nine_in_ten_best_of_n_runs_stood_counted_from_the_run_list():
    doc = json.loads((RUN / "best_spread.json").read_text())
    runs = doc["runs"]
    stood = sum(1 for r in runs if r["outcome"] == "stood")
    assert len(runs) == _metrics()["protocol"]["best_runs"] == 50
    assert stood == doc["summary"]["stood"]
    assert stood >= 0.9 * len(runs)
    assert sum(1 for r in runs if r["outcome"] == "stood" and r["passed"]) >= 0.9 * stood


def test_the_sent_routine_keeps_its_com_x_mean_within_6_mm_recomputed_with_pinocchio():
    data = np.genfromtxt(RUN / "route_4s.csv", delimiter=",", names=True)
    t, q = data["t"], np.column_stack([data["ankle"], data["knee"], data["hip"]])
    # what the joints execute with it as their command (scipy's Eq. 2 on a 1 ms grid), as evaluate reads it
    t_exec, q = eq2_every_ms(load_config(RUN / "config.toml"), Route(t, q), t[-1], every=10)[:2]
    assert np.allclose(t_exec, t, atol=1e-9)  # the route's 10 ms samples are every tenth step
    model = pin.buildModelFromUrdf(str(bundled_urdf()), pin.JointModelFreeFlyer())  # the foot a body too
    pdata = model.createData()
    foot_at_origin = np.array([0, 0, 0, 0, 0, 0, 1.0])
    com_x = np.array([pin.centerOfMass(model, pdata, np.concatenate([foot_at_origin, qi]))[0] for qi in q])
    mean = np.trapezoid(com_x, t) / (t[-1] - t[0])
    assert mean == pytest.approx(_metrics()["routine"]["com"]["x_mean_m"], abs=1e-5)
    assert mean <= 0.006
