"""Watkins Q(lambda): binning, reproducibility, the records, the greedy rollout and the API shape."""

import math

import numpy as np
import pytest

from standup import learning, sim
from standup.config import load_config, overlay
from standup.learning import LearningResult, learn, learning_params, n_states, state_index
from standup.model import SagittalModel
from standup.route import Route

EPISODES = 200


@pytest.fixture(scope="module")
def model():
    return SagittalModel()


@pytest.fixture(scope="module")
def config():
    return load_config()


def test_state_bins_follow_the_configured_steps(model, config):
    lp = learning_params(model, config)
    tol = config["reward"]["limit_tolerance_rad"]
    span = model.limits.upper - model.limits.lower + 2 * tol
    assert lp[learning.L_NA] == math.ceil(span[0] / (math.pi / 20))
    assert lp[learning.L_NK] == math.ceil(span[1] / (math.pi / 20))
    x = np.zeros(sim.N_STATE)
    x[sim.X_Q:sim.X_Q + 3] = model.limits.lower - tol + 1e-12
    assert state_index(lp, x) == int(lp[learning.L_VHALF]) * int(lp[learning.L_NV]) + int(lp[learning.L_VHALF])
    # one velocity bin (0.1 rad/s) up on the knee moves the index by one
    x2 = x.copy()
    x2[sim.X_V + 1] = 0.1
    assert state_index(lp, x2) - state_index(lp, x) == 1
    # one angle bin up on the ankle moves it by n_knee * n_vel^2
    x3 = x.copy()
    x3[sim.X_Q] += math.pi / 20
    nv = int(lp[learning.L_NV])
    assert state_index(lp, x3) - state_index(lp, x) == int(lp[learning.L_NK]) * nv * nv
    assert n_states(lp) == lp[learning.L_NA] * lp[learning.L_NK] * nv * nv


def test_same_seed_gives_identical_run_and_other_seed_does_not(model, config):
    a = learn(model, config, seed=5, episodes=EPISODES)
    b = learn(model, config, seed=5, episodes=EPISODES)
    c = learn(model, config, seed=6, episodes=EPISODES)
    assert np.array_equal(a.q_table, b.q_table)
    assert np.array_equal(a.episode_rewards, b.episode_rewards)
    assert np.array_equal(a.greedy_route.q, b.greedy_route.q)
    assert not np.array_equal(a.q_table, c.q_table)


def test_progress_chunks_do_not_change_the_result(model, config):
    seen = []
    a = learn(model, config, seed=3, episodes=EPISODES, progress=lambda d, t: seen.append((d, t)))
    b = learn(model, config, seed=3, episodes=EPISODES)
    assert seen[-1] == (EPISODES, EPISODES) and len(seen) > 1
    assert np.array_equal(a.q_table, b.q_table)


def test_result_has_the_protocol_api_shape(model, config):
    r = learn(model, config, seed=1, episodes=50)
    assert isinstance(r, LearningResult)
    for name in ("episode_rewards", "episode_steps", "episode_outcomes"):
        assert getattr(r, name).shape == (50,)
    assert r.q_table.shape[1] == 9
    assert isinstance(r.greedy_reward, float)
    assert r.greedy_outcome in ("stood", "fell", "limit", "timeout")
    assert isinstance(r.greedy_route, Route)
    assert r.steps_total == int(np.sum(r.episode_steps))
    assert r.wall_s > 0


def test_episode_records_are_eq5_values(model, config):
    r = learn(model, config, seed=2, episodes=EPISODES)
    fail = r.episode_outcomes == sim.FELL
    fail |= r.episode_outcomes == sim.LIMIT
    assert np.all(r.episode_rewards[fail] == config["reward"]["fail"])
    assert np.all(r.episode_rewards[r.episode_outcomes == sim.TIMEOUT] == 0.0)
    stood = r.episode_outcomes == sim.STOOD
    assert np.all((r.episode_rewards[stood] > 0) & (r.episode_rewards[stood] < 3))
    assert np.all(r.episode_outcomes != sim.RUNNING)


def test_greedy_route_replays_in_the_simulator(model, config):
    """The route is the greedy policy's rollout: replaying its actions in the Python StandUpSim
    (the same step) gives the same angles and outcome."""
    r = learn(model, config, seed=4, episodes=EPISODES)
    lp = learning_params(model, config)
    s = sim.StandUpSim(model, config)
    res = s.reset()
    np.testing.assert_allclose(r.greedy_route.q[0], model.posture("crouch"), atol=1e-12)
    for k in range(1, len(r.greedy_route)):
        state = state_index(lp, s.x)
        action = int(np.argmax(r.q_table[state]))  # first maximum, as the rollout
        res = s.step(action)
        np.testing.assert_array_equal(res.q, r.greedy_route.q[k])
    assert res.done and res.outcome == r.greedy_outcome
    assert res.reward == pytest.approx(r.greedy_reward, abs=0)
    np.testing.assert_allclose(np.diff(r.greedy_route.t), config["sim"]["control_dt_s"], atol=1e-9)


def test_q_values_move_towards_the_terminal_rewards(model, config):
    """With no bootstrap (discount ~0) and alpha = 1, the last pair of an episode takes its reward."""
    cfg = overlay(config, {"learning": {"discount": 1e-9, "learning_rate": 1.0, "initial_q": 0.0}})
    r = learn(model, cfg, seed=0, episodes=1)
    assert np.min(r.q_table) == pytest.approx(min(0.0, r.episode_rewards[0]))


def test_learner_memory_is_small(model, config):
    lp = learning_params(model, config)
    table_mb = n_states(lp) * 9 * (8 + 4) / 1e6  # Q (float64) + trace index (int32)
    assert table_mb < 100


@pytest.mark.slow
def test_default_configuration_stands_up_for_a_seed(model, config):
    """A full default run (about a second) learns a route that stands (positive reward)."""
    results = [learn(model, config, seed=s) for s in (0, 1, 2)]
    assert sum(r.greedy_reward > 0 for r in results) >= 2
    for r in results:
        if r.greedy_outcome == "stood":
            final = r.greedy_route.q[-1]
            assert np.all(np.abs(final - model.posture("stand")) <= config["reward"]["stand_tolerance_rad"])
