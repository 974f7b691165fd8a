"""solve_checked's refinement: which servo steps each solve constrains, when it stops, and when it says no."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

import standup.optimal.solve as solve_module
from standup.optimal.views import ExecutedMaps

STEPS = 25  # servo steps of the fake executed motion
PER_CYCLE = 10  # so the cycle rows are steps 0, 10, 20


class _FakeProblem:
    def with_maps(self, t, lin, off):
        return "fine view"


def _run(monkeypatch, violated_per_solve):
    """solve_checked on fakes: solve k (1-based) sees limits left at the steps ``violated_per_solve[k-1]``
    (the last entry repeats). Returns (result, the steps each solve's servo view got)."""
    maps = ExecutedMaps(np.arange(STEPS) * 1e-3, np.zeros((3, STEPS, 3, 1)), np.zeros((3, STEPS, 3)), PER_CYCLE)
    rows, calls = [], []
    monkeypatch.setattr(solve_module, "executed_maps", lambda problem, config: maps)
    monkeypatch.setattr(solve_module, "check_views", lambda problem, config, steps, m: rows.append(list(steps)) or {})

    def fake_solve(problem, bounds, section, objective, **kw):
        calls.append(kw["x0"])
        return SimpleNamespace(x=np.array([float(len(calls))]), violation={}, success=True, status="Solve_Succeeded")

    def fake_violations(x, fine, bounds):
        assert fine == "fine view"
        bad = violated_per_solve[min(len(calls), len(violated_per_solve)) - 1]
        v = np.full(STEPS, -1.0)
        v[list(bad)] = 1e-3
        return {"torque_nm": v, "zmp_m": np.full(STEPS, -1.0), "torque_speed_usage": np.full(STEPS, -1.0)}

    monkeypatch.setattr(solve_module, "solve", fake_solve)
    monkeypatch.setattr(solve_module, "servo_step_violations", fake_violations)
    section = SimpleNamespace(constraint_tolerance=1e-8)
    config = SimpleNamespace(evaluation=SimpleNamespace(route_motion="commanded"))  # no executed cost view
    result = solve_module.solve_checked(_FakeProblem(), None, section, config)
    return result, rows, calls


def test_violated_steps_and_their_neighbours_join_the_cycle_rows_until_none_is_left(monkeypatch):
    result, rows, calls = _run(monkeypatch, [[5, 24], []])
    assert rows == [[0, 10, 20], [0, 4, 5, 6, 10, 20, 23, 24]]  # 25 is past the last step
    assert calls == [None, 1.0]  # the second solve starts from the first optimum
    assert result.success and result.violation["servo_step_torque_nm"] == 0.0


def test_it_says_no_after_max_solves_that_keep_finding_new_steps(monkeypatch):
    result, rows, _ = _run(monkeypatch, [[i] for i in range(1, 2 * solve_module.MAX_SOLVES, 2)])
    assert len(rows) == solve_module.MAX_SOLVES
    assert not result.success and "servo steps" in result.status
    assert result.violation["servo_step_torque_nm"] == pytest.approx(1e-3)


def test_it_says_no_when_a_limit_is_left_at_a_step_already_constrained(monkeypatch):
    # IPOPT stopping at its acceptable level may leave a constrained row outside: no new step to add
    result, rows, _ = _run(monkeypatch, [[10]])
    assert rows == [[0, 10, 20], [0, 9, 10, 11, 20]]
    assert not result.success


def test_a_step_whose_foot_carries_no_load_is_a_zmp_violation():
    bounds = SimpleNamespace(lower=np.full(3, -9.0), upper=np.full(3, 9.0), velocity=np.full(3, 9.0),
                             effort=np.full(3, 9.0), zmp_lo=-0.1, zmp_hi=0.1, stall_torque_nm=np.inf,
                             no_load_speed_rad_s=np.inf, usage_max=1.0)
    fine = SimpleNamespace(dynamics=lambda x: (np.zeros((2, 3)), np.array([[10.0, 0.0], [-1.0, 0.0]])),
                           trajectory=lambda x: SimpleNamespace(q=np.zeros((2, 3)), qd=np.zeros((2, 3))))
    seen = solve_module.servo_step_violations(None, fine, bounds)
    assert seen["zmp_m"][0] < 0 and seen["zmp_m"][1] == np.inf
