"""The best-of-N spread: fractions that stood and passed, and the quartiles of their savings."""

import pytest

from standup.protocol.run_spread import quartiles, spread_summary


def row(run, outcome, passed, el=None, le=None):
    saving = None if el is None else {"electrical_power_w": el, "lost_energy": le}
    return {"run": run, "outcome": outcome, "stood": outcome == "stood", "passed": passed, "saving_pct": saving}


def test_quartiles_interpolate_linearly_between_ranked_values():
    # ranks 0..3 of 10, 20, 30, 40: q1 at rank 0.75 -> 17.5, median at 1.5 -> 25, q3 at 2.25 -> 32.5
    q = quartiles([40.0, 10.0, 30.0, 20.0])
    assert q == {"median": 25.0, "q1": 17.5, "q3": 32.5, "iqr": 15.0, "n": 4}
    assert quartiles([]) is None


def test_spread_counts_stood_and_passing_runs_and_their_savings_separately():
    rows = [row(0, "stood", True, 30.0, 50.0), row(1, "stood", False, 10.0, 20.0), row(2, "fell", False),
            row(3, "stood", True, 20.0, 40.0), row(4, "timeout", False)]
    s = spread_summary(rows)
    assert (s["runs"], s["stood"], s["passed"]) == (5, 3, 2)
    assert s["stood_fraction"] == pytest.approx(0.6) and s["passed_fraction"] == pytest.approx(0.4)
    assert s["passed_fraction_of_stood"] == pytest.approx(2 / 3)
    assert s["saving_pct_stood"]["electrical_power_w"]["median"] == 20.0
    assert s["saving_pct_passed"]["lost_energy"] == {"median": 45.0, "q1": 42.5, "q3": 47.5, "iqr": 5.0, "n": 2}


def test_no_run_standing_gives_no_savings_rather_than_a_number():
    s = spread_summary([row(0, "fell", False), row(1, "timeout", False)])
    assert s["stood"] == 0 and s["passed_fraction_of_stood"] is None
    assert s["saving_pct_stood"]["lost_energy"] is None
