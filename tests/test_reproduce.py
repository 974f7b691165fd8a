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


@pytest.mark.slow
def test_the_routine_is_the_best_reward_whose_4s_routine_passes_check():
    from types import SimpleNamespace

    from standup.calibration import config_with_params
    from standup.checks import check_route
    from standup.learning import learn
    from standup.model import SagittalModel
    from standup.resample import route_4s
    from standup.reproduce import select_winner

    model, cfg = SagittalModel(), quick_config(load_config())
    params = {"learning_rate": 0.3, "trace_decay": 0.8, "epsilon_half_life_episodes": 1125.0}
    records, passing = [], {}
    for run, seed in enumerate((11, 12, 13, 14)):
        result = learn(model, config_with_params(cfg, params), seed)
        records.append({"run": run, "seed": seed, "reward": result.greedy_reward})
        passing[run] = check_route(route_4s(result.greedy_route, model, cfg), model, cfg).passed
    best = SimpleNamespace(params=params, records=records, warnings=[],
                           winner_run=max(records, key=lambda r: r["reward"])["run"])
    notes = []
    chosen, result, routine, paper_pick = select_winner(model, cfg, cfg, best, notes)
    assert paper_pick["run"] == best.winner_run
    good = [r for r in records if passing[r["run"]]]
    if good:
        assert chosen["reward"] == max(r["reward"] for r in good)
        assert check_route(routine, model, cfg).passed
    else:
        assert chosen is paper_pick and any("do not send" in n for n in notes)
    cfg_literal = {**cfg, "reproduce": {**cfg["reproduce"], "require_check": False}}
    chosen, _, _, _ = select_winner(model, cfg_literal, cfg, best, [])
    assert chosen is paper_pick
