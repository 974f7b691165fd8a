"""A learned Q table reloaded (standup.Policy, standup rollout): the learner's own route again, and a
binning that does not fit the model or configuration refused."""

from __future__ import annotations

import os
import zipfile

import numpy as np
import pytest

import standup
from standup.cli import main
from standup.config.load import load_config
from standup.io.exceptions import InputError
from standup.learn.qlambda import learn
from standup.model.route import read_route_csv

SEED, EPISODES = 2, 3000


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    """A short seeded ``standup learn`` run."""
    out = tmp_path_factory.mktemp("learn") / "run"
    assert main(["learn", "--seed", str(SEED), "--episodes", str(EPISODES), "--out", str(out), "--no-plot"]) == 0
    return out


def test_a_reloaded_q_table_rolls_out_the_learners_own_route_bit_for_bit(run_dir, tmp_path, model, config):
    out = tmp_path / "rollout"
    assert main(["rollout", str(run_dir / "q_table.npz"), "--out", str(out)]) == 0
    for name in ("route.csv", "route_4s.csv"):
        assert (out / name).read_bytes() == (run_dir / name).read_bytes(), name
    # and from Python, against a fresh learning run of the same seed (not the files)
    result = learn(model, config, SEED, episodes=EPISODES)
    rollout = standup.Policy.load(run_dir / "q_table.npz", model, config).rollout()
    np.testing.assert_array_equal(rollout.route.t, result.greedy_route.t)
    np.testing.assert_array_equal(rollout.route.q, result.greedy_route.q)
    assert rollout.outcome == result.greedy_outcome and rollout.reward == result.greedy_reward
    import json

    summary = json.loads((out / "summary.json").read_text())
    assert summary["greedy_outcome"] == result.greedy_outcome and summary["greedy_steps"] == len(result.greedy_route) - 1
    assert read_route_csv(out / "route_4s.csv").duration_s == pytest.approx(config.resample.duration_s)


def test_the_policys_state_and_action_follow_the_stored_binning(run_dir, model, config):
    """State index by hand from the npz's own bin edges, action = first argmax of that row."""
    policy = standup.Policy.load(run_dir / "q_table.npz", model, config)
    with np.load(run_dir / "q_table.npz") as npz:
        a_bin, v_bin = float(npz["angle_bin_rad"]), float(npz["velocity_bin_rad_s"])
        lows = float(npz["ankle_low_rad"]), float(npz["knee_low_rad"])
        na, nk, nv, _, _ = (int(x) for x in npz["shape"])
        half = int(npz["velocity_half_bins"])
        q = npz["q"]
    rng = np.random.default_rng(0)
    for _ in range(200):
        x = np.zeros(23)
        x[0:3] = rng.uniform(model.limits.lower, model.limits.upper)
        x[3:6] = rng.uniform(-1.5, 1.5, 3)
        ia = min(na - 1, max(0, int(np.floor((x[0] - lows[0]) / a_bin))))
        ik = min(nk - 1, max(0, int(np.floor((x[1] - lows[1]) / a_bin))))
        va = min(nv - 1, max(0, int(np.floor(x[3] / v_bin + 0.5)) + half))
        vk = min(nv - 1, max(0, int(np.floor(x[4] / v_bin + 0.5)) + half))
        state = ((ia * nk + ik) * nv + va) * nv + vk
        assert policy.state(x) == state
        assert policy.action(x) == int(np.argmax(q[state]))


def test_the_config_beside_the_q_table_is_the_default(run_dir, model):
    assert (run_dir / "config.toml").is_file()  # learn wrote it
    policy = standup.Policy.load(run_dir / "q_table.npz", model)
    assert policy.config == load_config(run_dir / "config.toml")


@pytest.mark.parametrize("overlay, key", [
    # (max_states raised where the finer or wider bins exceed the default bound on the Q table)
    ("[learning]\nangle_bin_rad = 0.1\nmax_states = 10000000\n", "angle_bin_rad"),
    ("[learning]\nvelocity_bin_rad_s = 0.2\n", "velocity_bin_rad_s"),
    ("[learning]\nvelocity_range_rad_s = 0.5\n", "velocity_"),
    ("[reward]\nlimit_tolerance_rad = 0.2\n[learning]\nmax_states = 10000000\n", "ankle_low_rad"),
])
def test_a_mismatched_binning_is_refused_with_one_line_and_nothing_written(run_dir, tmp_path, capsys, overlay, key):
    conf = tmp_path / "c.toml"
    conf.write_text(overlay)
    out = tmp_path / "out"
    code = main(["rollout", str(run_dir / "q_table.npz"), "--out", str(out), "--config", str(conf)])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and "q_table.npz" in err and "binning does not match" in err
    assert key in err
    assert not out.exists()


def test_other_joint_limits_are_refused(run_dir, tmp_path, capsys, model):
    import re

    text = model.urdf_path.read_text()
    hip = re.search(r'<joint name="hip".*?</joint>', text, re.S).group(0)
    changed = re.sub(r'upper="([-0-9.e]+)"', lambda m: f'upper="{float(m.group(1)) - 0.05!r}"', hip)
    assert changed != hip  # the hip's upper limit moves 0.05 rad
    urdf = tmp_path / "other.urdf"
    urdf.write_text(text.replace(hip, changed))
    (tmp_path / "other.postures.toml").write_text(model.urdf_path.with_suffix(".postures.toml").read_text())
    code = main(["rollout", str(run_dir / "q_table.npz"), "--out", str(tmp_path / "o"), "--urdf", str(urdf),
                 "--config", str(run_dir / "config.toml")])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and "joint_upper_rad" in err


def test_a_file_that_is_no_q_table_or_lacks_the_binning_is_refused(run_dir, tmp_path, capsys):
    junk = tmp_path / "junk.npz"
    junk.write_bytes(b"not a zip")
    old = tmp_path / "old.npz"
    with zipfile.ZipFile(run_dir / "q_table.npz") as src, zipfile.ZipFile(old, "w") as dst:
        for name in src.namelist():
            if name not in ("joint_lower_rad.npy", "n_actions.npy"):
                dst.writestr(name, src.read(name))
    for path, problem in ((junk, "not a Q table"), (old, "lacks joint_lower_rad, n_actions"),
                          (tmp_path / "none.npz", "no such Q table file")):
        code = main(["rollout", str(path), "--out", str(tmp_path / "o")])
        err = capsys.readouterr().err
        assert code == 2 and err.count("\n") == 1 and problem in err and str(path) in err
    with pytest.raises(InputError, match="non-finite"):
        with np.load(run_dir / "q_table.npz") as npz:
            arrays = {k: npz[k] for k in npz.files}
        arrays["q"][0, 0] = np.nan
        np.savez(tmp_path / "nan.npz", **arrays)
        standup.Policy.load(tmp_path / "nan.npz")
    assert os.path.exists(run_dir / "q_table.npz")


def test_rollout_refuses_an_earlier_rollout_without_force(run_dir, tmp_path, capsys):
    out = tmp_path / "r"
    assert main(["rollout", str(run_dir / "q_table.npz"), "--out", str(out)]) == 0
    before = (out / "route.csv").read_bytes()
    assert main(["rollout", str(run_dir / "q_table.npz"), "--out", str(out)]) == 2
    assert (out / "route.csv").read_bytes() == before
    assert main(["rollout", str(run_dir / "q_table.npz"), "--out", str(out), "--force"]) == 0
