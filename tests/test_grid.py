"""Grid files: the paper's 5x5x5 default, and exit code 2 naming the fault for a bad file."""

from __future__ import annotations

import itertools

import pytest

from standup.cli import main
from standup.config.load import load_config, overlay
from standup.io.exceptions import InputError
from standup.protocol.grid import PARAMETERS, grid_from_mapping, load_grid

FALLBACK = {"learning_rate": 0.1, "trace_decay": 0.9, "epsilon_half_life_episodes": 100.0}


def test_default_grid_is_five_values_of_each_parameter():
    config = load_config()
    values = config.calibration.grid.as_dict()
    assert set(values) == set(PARAMETERS)
    assert all(len(values[p]) == 5 for p in PARAMETERS)


def test_grid_sets_are_the_cartesian_product_in_file_order(tmp_path):
    path = tmp_path / "grid.toml"
    path.write_text("learning_rate = [0.1, 0.2]\ntrace_decay = [0.0, 0.9]\nepsilon_half_life_episodes = [10, 20, 40]\n")
    grid = load_grid(path, overlay(load_config(), {"learning": FALLBACK}))
    expected = [dict(zip(PARAMETERS, c)) for c in itertools.product([0.1, 0.2], [0.0, 0.9], [10.0, 20.0, 40.0])]
    assert grid.sets() == expected
    assert len(grid) == 12


def test_parameter_left_out_of_the_grid_keeps_its_learning_value(tmp_path):
    path = tmp_path / "grid.toml"
    path.write_text("learning_rate = [0.1, 0.2]\n")
    grid = load_grid(path, overlay(load_config(), {"learning": FALLBACK}))
    assert [s["trace_decay"] for s in grid.sets()] == [0.9, 0.9]
    assert [s["epsilon_half_life_episodes"] for s in grid.sets()] == [100.0, 100.0]


@pytest.mark.parametrize("text, named", [
    ("learning_rate = [0.1]\ndiscount = [0.9]\n", "discount"),
    ("learning_rate = []\ntrace_decay = [0.5]\n", "learning_rate"),
    ("trace_decay = [0.5, 1.5]\n", "trace_decay"),
    ("learning_rate = [0.0]\n", "learning_rate"),
    ("epsilon_half_life_episodes = 50\n", "epsilon_half_life_episodes"),
    ("learning_rate = [0.1, 0.1]\n", "learning_rate"),
    ("learning_rate = ['fast']\n", "learning_rate"),
])
def test_bad_grid_is_input_error_naming_the_parameter(tmp_path, text, named):
    path = tmp_path / "grid.toml"
    path.write_text(text)
    with pytest.raises(InputError) as err:
        load_grid(path, overlay(load_config(), {"learning": FALLBACK}))
    assert named in str(err.value) and str(path) in str(err.value)


@pytest.mark.parametrize("text, named", [
    ("learning_rate = [0.1]\ntrace_decay = [0.5]\nepsilon_half_life_episodes = [50]\nexploration = [1]\n", "exploration"),
    ("learning_rate = [0.1]\ntrace_decay = []\nepsilon_half_life_episodes = [50]\n", "trace_decay"),
])
def test_calibrate_with_bad_grid_exits_2_naming_it(tmp_path, capsys, text, named):
    path = tmp_path / "grid.toml"
    path.write_text(text)
    code = main(["calibrate", "--grid", str(path), "--out", str(tmp_path / "out"), "--quiet"])
    err = capsys.readouterr().err
    assert code == 2
    assert named in err and str(path) in err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert not (tmp_path / "out").exists()


def test_calibrate_with_missing_grid_file_exits_2(tmp_path, capsys):
    code = main(["calibrate", "--grid", str(tmp_path / "nope.toml"), "--out", str(tmp_path / "out"), "--quiet"])
    assert code == 2
    assert "nope.toml" in capsys.readouterr().err


def test_unknown_parameter_in_mapping_is_refused_before_anything_else():
    with pytest.raises(InputError, match="unknown parameter 'gamma'"):
        grid_from_mapping({"gamma": []}, "g.toml", FALLBACK)
