"""Configuration overlay: unknown keys, wrong types and wrong signs are bad input naming the key."""

from __future__ import annotations

import pytest
import tomllib

from standup.config.load import config_to_toml, default_config, load_config
from standup.io.exceptions import InputError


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
    ("[motor.knee]\nzeta = -0.5\n", ["motor.knee.zeta", "(0, 100]", "-0.5"]),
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


def dotted_leaves(d, prefix=""):
    for k, v in d.items():
        if isinstance(v, dict):
            yield from dotted_leaves(v, f"{prefix}{k}.")
        else:
            yield f"{prefix}{k}", v


def test_every_number_in_the_defaults_has_a_declared_range_holding_its_default():
    """A key added to defaults.toml without a line in RANGES (or CHOICES / POSTURE_KEYS) fails here."""
    from standup.config.load import CHOICES, POSTURE_KEYS, RANGES, parse_range

    missing, outside = [], []
    for key, value in dotted_leaves(default_config()):
        if isinstance(value, bool):
            continue
        if isinstance(value, str):
            if key not in CHOICES and key not in POSTURE_KEYS:
                missing.append(key)
            elif key in CHOICES and value not in CHOICES[key]:
                outside.append(key)
            continue
        if key not in RANGES:
            missing.append(key)
            continue
        rng = parse_range(RANGES[key])
        values = value if isinstance(value, list) else [value]
        assert rng.is_list == isinstance(value, list), key
        if rng.is_list and not rng.min_len <= len(values) <= rng.max_len:
            outside.append(key)
        # independent of Range.contains: compare against the parsed bounds by hand
        for x in values:
            lo_ok = x >= rng.low if RANGES[key].lstrip().startswith("[") else x > rng.low
            hi_ok = x <= rng.high if RANGES[key].split("x")[0].rstrip().endswith("]") else x < rng.high
            if not (lo_ok and hi_ok):
                outside.append(key)
    assert not missing, f"keys without a declared range: {missing}"
    assert not outside, f"defaults outside their declared range: {outside}"
    stale = set(RANGES) - {k for k, _ in dotted_leaves(default_config())}
    assert not stale, f"ranges declared for keys that do not exist: {stale}"


@pytest.mark.parametrize("text, words", [
    ("[send]\nstiffness = 50\n", ["send.stiffness", "[0, 1]", "50"]),
    ("[send]\nposture_speed_fraction = 40\n", ["send.posture_speed_fraction", "(0, 1]"]),
    ("[send]\nposture_speed_fraction = 0\n", ["send.posture_speed_fraction", "(0, 1]"]),
    ("[send]\nrecord_period_s = 1e-7\n", ["send.record_period_s", "[0.01, 1]", "1e-07"]),
    ("[learning]\nlearning_rate = 5\n", ["learning.learning_rate", "(0, 1]"]),
    ("[learning]\ndiscount = 2.0\n", ["learning.discount", "(0, 1]"]),
    ("[learning]\ntrace_decay = -0.1\n", ["learning.trace_decay", "[0, 1]"]),
    ("[learning]\nepisodes = 1000000000\n", ["learning.episodes", "[1, 1000000]"]),
    ("[evaluation]\ndt_s = 1e-7\n", ["evaluation.dt_s", "[0.001, 0.1]"]),
    ("[evaluation]\ndt_s = nan\n", ["evaluation.dt_s", "finite", "nan"]),
    ("[checks]\nmax_duration_s = inf\n", ["checks.max_duration_s", "finite", "inf"]),
    ("[checks]\nmin_duration_s = 10.0\nmax_duration_s = 5.0\n", ["checks.min_duration_s", "checks.max_duration_s"]),
    ("[viz]\nrobot_rgb = ['a']\n", ["viz.robot_rgb", "3 numbers"]),
    ("[viz]\nrobot_rgb = ['a', 'b', 'c']\n", ["viz.robot_rgb[0]", "a number"]),
    ("[viz]\nrobot_rgb = [0.5, 0.5, 1.5]\n", ["viz.robot_rgb[2]", "[0, 1]", "1.5"]),
    ("[calibration.grid]\nlearning_rate = [0.1, 2.0]\n", ["calibration.grid.learning_rate[1]", "(0, 1]"]),
    ("[calibration.grid]\ntrace_decay = []\n", ["calibration.grid.trace_decay", "1 to 20"]),
    ("[sim_robot]\nnoise_seed = -1\n", ["sim_robot.noise_seed", "[0, "]),
])
def test_out_of_range_values_are_refused_naming_the_file_and_the_key(tmp_path, text, words):
    with pytest.raises(InputError) as err:
        load_config(write(tmp_path, text))
    message = str(err.value)
    assert "user.toml" in message and "\n" not in message and "np." not in message
    for w in words:
        assert w in message, message


@pytest.mark.parametrize("text", [
    "[reward]\ntorque_weight = 0\n",
    "[checks]\nzmp_margin_m = 0\n",
    "[electrical]\nno_load_current_a = 0\n",
    "[send]\nstiffness = 0\n",
    "[learning]\ndiscount = 1\n",
    "[send]\nrecord_period_s = 0.01\n",
])
def test_legitimate_zeros_and_edges_are_accepted(tmp_path, text):
    load_config(write(tmp_path, text))


def test_cli_refuses_an_out_of_range_config_with_exit_2_and_one_line(tmp_path, capsys):
    from standup.cli import main

    bad = write(tmp_path, "[checks]\nzmp_margin_m = 1e300\n")
    route = tmp_path / "r.csv"
    route.write_text("t,ankle,knee,hip\n0,0,0,0\n1,0,0,0\n")
    assert main(["check", str(route), "--config", str(bad)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "user.toml" in err and "checks.zmp_margin_m" in err
