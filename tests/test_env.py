"""The Gymnasium environment: registered, passes check_env, wraps the simulator step itself."""

import gymnasium as gym
import numpy as np
from gymnasium.utils.env_checker import check_env

import standup.env  # noqa: F401  (registers the id)
from standup import sim as sim_module
from standup.config import load_config
from standup.env import ENV_ID, NaoStandUpEnv
from standup.model import SagittalModel
from standup.sim import StandUpSim, action_index


def test_env_is_registered_and_passes_the_checker():
    env = gym.make(ENV_ID)
    check_env(env.unwrapped)
    assert env.action_space == gym.spaces.Discrete(9)
    assert isinstance(env.observation_space, gym.spaces.Box)


def test_reset_starts_at_crouch_and_is_reproducible():
    env = NaoStandUpEnv()
    obs1, info = env.reset(seed=1)
    obs2, _ = env.reset(seed=1)
    np.testing.assert_array_equal(obs1, obs2)
    np.testing.assert_allclose(obs1[:3], SagittalModel().posture("crouch"), atol=1e-6)
    assert info["outcome"] == "running"


def test_env_steps_are_the_simulator_steps():
    """Same actions -> the same state as a bare StandUpSim; the env owns a StandUpSim and calls
    the compiled ``sim_step`` (not a copy)."""
    model, config = SagittalModel(), load_config()
    env = NaoStandUpEnv(config=config, model=model)
    ref = StandUpSim(model, config)
    assert isinstance(env.sim, StandUpSim)
    env.reset(seed=0)
    ref.reset()
    rng = np.random.default_rng(0)
    for _ in range(30):
        a = int(rng.integers(9))
        obs, reward, terminated, truncated, info = env.step(a)
        r = ref.step(a)
        np.testing.assert_allclose(obs[:3], r.q, rtol=1e-6)
        assert reward == r.reward and info["outcome"] == r.outcome
        if terminated or truncated:
            break
    calls = []
    original = sim_module.sim_step
    try:
        sim_module.sim_step = lambda *args: calls.append(args) or original(*args)
        env.reset()
        env.step(4)
    finally:
        sim_module.sim_step = original
    assert len(calls) == 1


def test_time_out_truncates_with_zero_reward_and_terms_in_info():
    env = NaoStandUpEnv()
    env.reset(seed=0)
    total = 0.0
    while True:
        obs, reward, terminated, truncated, info = env.step(action_index(0, 0))
        total += reward
        if terminated or truncated:
            break
    assert truncated and not terminated
    assert info["outcome"] == "timeout" and total == 0.0
    for key in ("reward_fail", "reward_stand", "reward_torque", "reward_timeout", "average_torque_nm"):
        assert key in info


def test_a_fall_terminates_with_the_fail_reward():
    env = NaoStandUpEnv()
    env.reset(seed=0)
    for _ in range(500):
        obs, reward, terminated, truncated, info = env.step(action_index(0, -1))
        if terminated or truncated:
            break
    assert terminated and info["outcome"] == "fell"
    assert reward == info["reward_fail"] == -10.0
