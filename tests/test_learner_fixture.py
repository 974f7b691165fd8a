"""The learner against a stored sweep (its configuration pinned in tests/data, not taken from the defaults):
what it decided (outcomes, steps) is still, bit for bit, what the implementation before issue 17's speed work
decided, and its greedy routes and rewards match that implementation's to 1e-12; the sums of its episode
rewards and Q values, recorded later by the present learner (the file says when), hold it to 1e-12 too (floats
move in their last bits with the numerical libraries and the CPU)."""

from __future__ import annotations

import json

import numpy as np
import pytest
from learner_fixture import (
    EXACT_FIELDS,
    FIXTURE_JSON,
    FLOAT_FIELDS,
    FLOAT_RTOL,
    fixture_config,
    run_fixture,
)


@pytest.mark.slow
def test_small_sweep_matches_the_stored_output_of_the_previous_learner():
    stored = json.loads(FIXTURE_JSON.read_text())["runs"]
    now = run_fixture(fixture_config())
    assert sorted(now) == sorted(stored)
    assert any(run["greedy_outcome"] == "stood" for run in stored.values())  # the sweep covers a stand-up
    for name, old in stored.items():
        for key in EXACT_FIELDS:
            assert now[name][key] == old[key], f"run {name}: {key} differs from the stored output"
        route_now, route_old = (np.array([[float.fromhex(v) for v in row] for row in r[name]["route_q"]])
                                for r in (now, stored))
        assert route_now.shape == route_old.shape and np.allclose(route_now, route_old, rtol=0, atol=1e-12), \
            f"run {name}: the greedy route differs"
        for key in FLOAT_FIELDS:
            assert float.fromhex(now[name][key]) == pytest.approx(float.fromhex(old[key]), rel=FLOAT_RTOL, abs=1e-12), \
                f"run {name}: {key} differs from the stored output"
