"""The README's table of `standup simulate` results is the result files' numbers (docs/simulate_nao/)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from standup.config.load import load_config

ROOT = Path(__file__).resolve().parents[1]
RUNS = ("stock", "learned", "optimal", "optimal_without_envelope", "lean_forward")


def table_row(name: str, summary: dict) -> str:
    """The README row of one run, from its summary.json."""
    a = summary["agreement"]
    e = a["energy"]["total"]
    cop = a["cop_vs_zmp"]

    def energy(key):
        return f"{e[key]['mujoco']:.3f} / {e[key]['evaluate']:.3f} ({e[key]['diff_pct']:+.1f} %)"

    return (f"| `{name}` | {summary['verdict']} | {energy('mean_abs_power_w')} | {energy('lost_energy')} | "
            f"{cop['max_abs_diff_route_m'] * 1000:.1f} / {cop['rms_diff_route_m'] * 1000:.1f} | "
            f"{summary['measures']['max_heel_lift_m'] * 1000:.2f} / {summary['measures']['max_toe_lift_m'] * 1000:.2f} |")


@pytest.mark.parametrize("name", RUNS)
def test_readme_simulate_table_is_the_result_files(name):
    summary = json.loads((ROOT / "docs" / "simulate_nao" / name / "summary.json").read_text())
    assert table_row(name, summary) in (ROOT / "README.md").read_text().splitlines()


def _summary(name):
    return json.loads((ROOT / "docs" / "simulate_nao" / name / "summary.json").read_text())


def test_readme_simulate_prose_is_the_result_files():
    readme = (ROOT / "README.md").read_text()
    e = _summary("stock")["agreement"]["energy"]["total"]  # "Eq. 6 and Eq. 8 within 2 %"
    assert abs(e["mean_abs_power_w"]["diff_pct"]) < 2 and abs(e["lost_energy"]["diff_pct"]) < 2
    assert _summary("stock")["agreement"]["cop_vs_zmp"]["max_abs_diff_route_m"] < 0.002  # "within 2 mm"
    learned = _summary("learned")["agreement"]
    e, cop = learned["energy"]["total"], learned["cop_vs_zmp"]
    flat = " ".join(readme.split())
    assert f"Eq. 6 ({e['mean_abs_power_w']['diff_pct']:+.1f} %)" in flat and abs(e["mean_abs_power_w"]["diff_pct"]) < 5
    assert f"Eq. 8 ({e['lost_energy']['diff_pct']:+.1f} %)" in flat and abs(e["lost_energy"]["diff_pct"]) < 5
    lag = learned["motor_lag"]
    assert f"{lag['total']['lost_energy']['diff_pct']:+.1f} % on Eq. 8" in flat
    assert f"within {abs(lag['mujoco_vs_motor_response_pct']['lost_energy']):.1f} % of that" in flat
    assert f"within {cop['rms_diff_route_m'] * 1000:.1f} mm rms" in readme
    assert f"(at most {cop['max_abs_diff_route_m'] * 1000:.1f} mm, at the start" in readme
    assert cop["max_abs_diff_route_at_s"] < 0.1
    assert f"{cop['max_abs_diff_simulated_motion_m'] * 1000:.1f} mm of our ZMP" in " ".join(readme.split())
    optimal = _summary("optimal")["agreement"]
    e, lag = optimal["energy"]["total"], optimal["motor_lag"]["total"]
    assert (f"(Eq. 6 {e['mean_abs_power_w']['diff_pct']:+.1f} %, Eq. 8 {e['lost_energy']['diff_pct']:+.1f} %, a missed "
            "target)") in flat and e["lost_energy"]["diff_pct"] > 5
    assert f"Eq. 6 {lag['mean_abs_power_w']['diff_pct']:+.1f} % and Eq. 8 {lag['lost_energy']['diff_pct']:+.1f} %" in flat
    config = load_config()  # the joints' lag 2 zeta w (Eq. 2's low-frequency delay), from [motor]
    lags_ms = [2e3 * getattr(config.motor, j).zeta * getattr(config.motor, j).omega_s for j in ("ankle", "knee", "hip")]
    assert f"lag of {min(lags_ms):.0f}-{max(lags_ms):.0f} ms" in flat
    knee = _summary("optimal_without_envelope")["servo"]["min_torque_limit_nm"]["knee"]
    assert f"about {knee:.0f} N m left" in readme
    assert _summary("optimal")["verdict"] == "stood" and _summary("optimal_without_envelope")["verdict"] == "fell"
