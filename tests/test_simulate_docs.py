"""The MuJoCo results page (docs/results/simulate.md) quotes the result files' numbers (docs/simulate_nao/)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PAGE = ROOT / "docs" / "results" / "simulate.md"
RUNS = ("stock", "learned", "optimal", "optimal_without_envelope", "lean_forward")


def table_row(name: str, summary: dict) -> str:
    """The page's row of one run, from its summary.json (written here independently of docs/results_block.py)."""
    a = summary["agreement"]
    e = a["energy"]["total"]
    cop = a["cop_vs_zmp"]

    def energy(key):
        return f"{e[key]['mujoco']:.3f} / {e[key]['evaluate']:.3f} ({e[key]['diff_pct']:+.1f} %)"

    return (f"| `{name}` | {summary['verdict']} | {energy('mean_abs_power_w')} | {energy('lost_energy')} | "
            f"{cop['max_abs_diff_route_m'] * 1000:.1f} / {cop['rms_diff_route_m'] * 1000:.1f} | "
            f"{summary['measures']['max_heel_lift_m'] * 1000:.2f} / {summary['measures']['max_toe_lift_m'] * 1000:.2f} |")


@pytest.mark.parametrize("name", RUNS)
def test_simulate_page_table_is_the_result_files(name):
    summary = json.loads((ROOT / "docs" / "simulate_nao" / name / "summary.json").read_text())
    assert table_row(name, summary) in PAGE.read_text().splitlines()


def _summary(name):
    return json.loads((ROOT / "docs" / "simulate_nao" / name / "summary.json").read_text())


def test_simulate_page_findings_are_the_result_files():
    page = " ".join(PAGE.read_text().split())
    stock, learned = _summary("stock"), _summary("learned")
    e = stock["agreement"]["energy"]["total"]
    worst = max(abs(e["mean_abs_power_w"]["diff_pct"]), abs(e["lost_energy"]["diff_pct"]))
    assert f"`stock` {stock['verdict']}: Eq. 6 and Eq. 8 of the two engines differ by at most {worst:.1f} %" in page
    assert f"within {stock['agreement']['cop_vs_zmp']['max_abs_diff_route_m'] * 1000:.1f} mm of `evaluate`'s ZMP" in page
    e, cop = learned["agreement"]["energy"]["total"], learned["agreement"]["cop_vs_zmp"]
    assert f"differs from `evaluate`'s by {e['mean_abs_power_w']['diff_pct']:+.1f} %, Eq. 8 by {e['lost_energy']['diff_pct']:+.1f} %" in page
    side = "within" if max(abs(e["mean_abs_power_w"]["diff_pct"]), abs(e["lost_energy"]["diff_pct"])) <= 5 else "beyond"
    assert f"Eq. 8 by {e['lost_energy']['diff_pct']:+.1f} %, {side} the 5 % target" in page
    assert f"within {cop['rms_diff_route_m'] * 1000:.1f} mm rms" in page
    assert f"(at most {cop['max_abs_diff_route_m'] * 1000:.1f} mm)" in page
    assert f"{cop['max_abs_diff_simulated_motion_m'] * 1000:.1f} mm of our ZMP" in page
    knee = _summary("optimal_without_envelope")["servo"]["min_torque_limit_nm"]["knee"]
    assert f"about {knee:.0f} N m left" in page
    for name in ("optimal", "optimal_without_envelope", "lean_forward"):
        assert f"`{name}` " in page and f") {_summary(name)['verdict']}" in page or f"`{name}` {_summary(name)['verdict']}" in page
