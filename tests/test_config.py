"""Configuration overlay: unknown keys, wrong types and wrong signs are bad input naming the key."""

from __future__ import annotations

import tomllib

import pytest

from standup.config import config_to_toml, default_config, load_config
from standup.exceptions import InputError


def write(tmp_path, text):
    path = tmp_path / "user.toml"
    path.write_text(text)
    return path


def test_overlay_changes_only_the_given_key(tmp_path):
    config = load_config(write(tmp_path, "[motor.knee]\nzeta = 1.1\n"))
    assert config["motor"]["knee"]["zeta"] == 1.1
    assert config["motor"]["ankle"] == default_config()["motor"]["ankle"]


def test_integer_is_accepted_for_a_float_key(tmp_path):
    assert load_config(write(tmp_path, "[motor.knee]\nzeta = 1\n"))["motor"]["knee"]["zeta"] == 1.0


@pytest.mark.parametrize("text, words", [
    ("[motor.knee]\nzetta = 1.0\n", ["motor.knee.zetta", "unknown"]),
    ("[motorz]\na = 1\n", ["motorz", "unknown section"]),
    ("[motor.knee]\nzeta = \"high\"\n", ["motor.knee.zeta", "number"]),
    ("[motor.knee]\nzeta = -0.5\n", ["motor.knee.zeta", "positive"]),
    ("[motor.knee]\nzeta = true\n", ["motor.knee.zeta", "number"]),
    ("[motor]\nknee = 3\n", ["motor.knee", "section"]),
    ("[motor.knee\n", ["not valid TOML"]),
])
def test_bad_values_name_the_key(tmp_path, text, words):
    with pytest.raises(InputError) as err:
        load_config(write(tmp_path, text))
    for w in words:
        assert w in str(err.value)
    assert "user.toml" in str(err.value)


def test_missing_config_file(tmp_path):
    with pytest.raises(InputError, match="no such"):
        load_config(tmp_path / "nope.toml")


def test_config_written_back_reads_the_same():
    config = default_config()
    assert tomllib.loads(config_to_toml(config)) == config
