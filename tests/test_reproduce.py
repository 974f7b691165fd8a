"""The main job: the paper's numbers we compare with, and ``standup reproduce --quick`` end to end."""

import json

import pytest

from standup.cli import main
from standup.config import load_config
from standup.energy import saving_pct
from standup.reproduce import paper_results, quick_config

JOINTS = ("ankle", "knee", "hip")


def test_paper_savings_follow_from_the_paper_tables_raw_values():
    p = paper_results()
    t1 = p["table1"]["electrical_power_w"]
    for j in (*JOINTS, "total"):
        assert saving_pct(t1["ql"][j], t1["stock"][j]) == pytest.approx(t1["saving_pct"][j], abs=0.01)
    t2 = p["table2"]["lost_energy"]
    for j in JOINTS:
        assert -saving_pct(t2["ql"][j], t2["stock"][j]) == pytest.approx(t2["change_pct"][j], abs=0.15)
    # Table 1's power is 24.8 V times its current, the default voltage
    volts = load_config()["electrical"]["voltage_v"]
    for j in JOINTS:
        assert volts * p["table1"]["current_a"]["ql"][j] == pytest.approx(t1["ql"][j], rel=1e-3)


def test_quick_config_shrinks_the_protocol_only():
    config = load_config()
    quick = quick_config(config)
    assert quick["learning"]["episodes"] < config["learning"]["episodes"]
    assert quick["calibration"]["best_runs"] < config["calibration"]["best_runs"]
    assert quick["reward"] == config["reward"] and quick["electrical"] == config["electrical"]
    assert config["calibration"]["best_runs"] == 50  # the paper's best of 50 stays the default


@pytest.mark.slow
def test_reproduce_quick_runs_the_whole_chain_and_reports_beside_the_paper(tmp_path, capsys):
    out = tmp_path / "repro"
    assert main(["reproduce", "--quick", "--out", str(out), "--workers", "1"]) == 0
    m = json.loads((out / "metrics.json").read_text())
    assert m["protocol"]["quick"] is True
    assert m["protocol"]["best_runs"] == load_config()["reproduce"]["quick"]["best_runs"]
    assert m["baseline"]["label"] == "stock"
    assert m["routine"]["duration_s"] == pytest.approx(4.0)
    assert m["routine"]["dt_s"] == pytest.approx(0.01)
    for key in ("electrical_power_w", "lost_energy"):
        assert key in m["saving_pct"]["total"]
    report = (out / "report.md").read_text()
    assert "27.9 %" in report and "-28.6 %" in report and "Quick run" in report
    for f in ("route_learned.csv", "route_4s.csv", "evaluation/metrics.json", "evaluation/fig9_com.png"):
        assert (out / f).is_file(), f
    assert "saving" in capsys.readouterr().out


def test_a_routine_whose_zmp_leaves_the_sole_gets_a_warning():
    from standup.reproduce import balance_notes
    assert balance_notes({"zmp": {"min_margin_m": 0.004}}, 5.1, 4.0) == []
    notes = balance_notes({"zmp": {"min_margin_m": -0.0103}}, 5.1, 4.0)
    assert len(notes) == 1 and "10.3 mm" in notes[0] and "5.10 s" in notes[0]
