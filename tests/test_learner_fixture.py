"""The learner gives, bit for bit, the rewards, routes and Q tables of the implementation before issue 17's
speed work (a stored sweep; its configuration is pinned in tests/data, not taken from the defaults)."""

from __future__ import annotations

import json

import pytest

from learner_fixture import FIXTURE_JSON, fixture_config, run_fixture


@pytest.mark.slow
def test_small_sweep_matches_the_stored_output_of_the_previous_learner_to_the_bit():
    stored = json.loads(FIXTURE_JSON.read_text())["runs"]
    now = run_fixture(fixture_config())
    assert sorted(now) == sorted(stored)
    assert any(run["greedy_outcome"] == "stood" for run in stored.values())  # the sweep covers a stand-up
    for name, old in stored.items():
        assert now[name] == old, f"run {name} differs from the stored output"
