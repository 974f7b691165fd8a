"""Bad input is exit 2 with one line naming the file, before any work it would cost: huge fields,
absurd times, logs beyond the declared limits, options outside their keys' ranges."""

from __future__ import annotations

import numpy as np
import pytest

from standup.cli import main
from standup.config.load import default_config


def one_line(capsys) -> str:
    err = capsys.readouterr().err.strip()
    lines = err.splitlines()
    assert len(lines) == 1, err
    assert "Traceback" not in err and "np.float64" not in err
    return lines[0]


@pytest.fixture
def stock_text(model):
    from standup.evaluate.routines import stock_routine
    from standup.model.route import route_to_csv_text

    return route_to_csv_text(stock_routine(model))


def commands(path, tmp_path):
    return [["check", path], ["export", path, "--format", "naoqi-json", "--out", tmp_path / "x.json"],
            ["evaluate", path, "--optimal", "none", "--out", tmp_path / "ev"]]


@pytest.mark.parametrize("damage", ["huge_field", "huge_time", "absurd_span"])
def test_route_files_beyond_the_reading_limits_are_one_line_exit_2(tmp_path, stock_text, capsys, damage):
    rows = stock_text.splitlines()
    if damage == "huge_field":  # above csv's own 128 KB field limit, and far above ours
        rows[5] = "0.04," + "1" * 200_000 + ",2.1,-0.87"
    elif damage == "huge_time":
        rows[-1] = "1e300," + rows[-1].split(",", 1)[1]
    else:
        rows[-1] = "1e5," + rows[-1].split(",", 1)[1]
    path = tmp_path / "damaged.csv"
    path.write_text("\n".join(rows) + "\n")
    for args in commands(path, tmp_path):
        assert main([str(a) for a in args]) == 2, args
        line = one_line(capsys)
        assert str(path) in line
        assert ("max_field_chars" if damage == "huge_field" else "max_route_duration_s") in line
    assert not (tmp_path / "x.json").exists() and not (tmp_path / "ev").exists()


def test_the_limits_are_far_above_a_real_routine():
    """The declared limits leave every real input through: a 4 s routine at 1 ms, a 10 min log."""
    limits = default_config().limits
    assert limits.max_route_rows >= 4 / 0.001 and limits.max_route_duration_s >= 10 * 4.0
    assert limits.max_log_rows * 0.01 >= 600 and limits.max_log_duration_s >= 600
    assert limits.max_route_duration_s > default_config().checks.max_duration_s


@pytest.fixture
def log_path(model, tmp_path):
    from standup.evaluate.routines import stock_routine
    from standup.nao.sensor_log import SensorLog, write_sensor_log_csv

    route = stock_routine(model, dt_s=0.02)
    log = SensorLog.from_planar(model, route.t, route.q, current=np.full((len(route), 3), 0.2), command=route.q)
    path = tmp_path / "log.csv"
    write_sensor_log_csv(path, log, names="short")
    return path


@pytest.mark.parametrize("limit, words", [("max_log_rows = 100", "more than 100 data rows"),
                                          ("max_log_duration_s = 2.0", "max_log_duration_s")])
def test_logs_beyond_the_declared_limits_are_refused_by_identify_and_evaluate(tmp_path, log_path, capsys, limit, words):
    config = tmp_path / "limits.toml"
    config.write_text(f"[limits]\n{limit}\n")
    for args in (["identify", log_path, "--config", config],
                 ["evaluate", log_path, "--optimal", "none", "--config", config, "--out", tmp_path / "ev"]):
        assert main([str(a) for a in args]) == 2, args
        line = one_line(capsys)
        assert str(log_path) in line and words in line
    assert not (tmp_path / "ev").exists()


@pytest.mark.parametrize("args, option", [
    (["learn", "--episodes", "0"], "--episodes"),
    (["learn", "--episodes", "1000000000"], "--episodes"),
    (["learn", "--seed", "-3"], "--seed"),
    (["calibrate", "--runs", "0"], "--runs"),
    (["calibrate", "--workers", "0"], "--workers"),
    (["reproduce", "--workers", "1000"], "--workers"),
    (["optimal", "--duration", "inf"], "--duration"),
    (["optimal", "--duration", "-4"], "--duration"),
])
def test_options_outside_their_keys_ranges_are_refused_before_any_work(tmp_path, capsys, args, option):
    out = tmp_path / "out"
    assert main([*args, "--out", str(out)]) == 2
    assert one_line(capsys).split(": error: ")[1].startswith(option)
    assert not out.exists()
