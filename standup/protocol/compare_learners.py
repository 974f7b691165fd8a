"""Learners for ``standup compare``: a registry name -> train(env factory, budget, seed) -> route."""

from __future__ import annotations

import importlib
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from standup.config.sections import Config, PPO
from standup.io.exceptions import InputError
from standup.model.route import Route

#: The optional dependency group that provides PPO (pyproject.toml).
PPO_EXTRA = "ppo"


@dataclass
class LearnerRun:
    """One training run: its greedy rollout and what it cost."""

    route: Route          # greedy/deterministic rollout from Crouch at the control rate, t from 0 (s, rad)
    outcome: str          # "stood", "fell", "limit" or "timeout" (standup.sim.step.OUTCOMES)
    reward: float         # Eq. 5 reward of that rollout
    steps: int            # environment control steps spent on training (rollout excluded)
    details: dict = field(default_factory=dict)  # learner-specific facts (episodes, ...), JSON-able


TrainFn = Callable[[Callable, int, int], LearnerRun]


@dataclass(frozen=True)
class LearnerSpec:
    """A registered learner: ``train(make_env, budget_steps, seed)``; ``extra`` names the optional
    dependency group it needs (None: none); ``describe(config)`` gives its settings for the table."""

    name: str
    train: TrainFn
    extra: str | None
    modules: tuple[str, ...] = ()
    describe: Callable[[dict], dict] = lambda config: {}
    prepare: Callable[[Callable], None] = lambda make_env: None  # one-off set-up kept out of the timing


# --------------------------------------------------------------------------- Q(lambda)
def learn_for_steps(model, config: Config, seed: int, budget_steps: int):
    """Q(lambda) whole episodes until ``budget_steps`` control steps are spent.

    Returns (LearnerRun, episodes). The run is the one ``standup.learn.qlambda.learn(model, config,
    seed, episodes)`` makes with that many episodes, bit for bit (the same Learner, advanced in chunks).
    """
    from standup.learn.qlambda import OUTCOME_NAMES, Learner
    from standup.sim import step as sim

    if budget_steps < 1:
        raise InputError("budget", f"budget_steps must be >= 1, not {budget_steps}")
    learner = Learner(model, config, seed)
    max_steps = int(learner.s[sim.MAX_STEPS])
    rewards = np.zeros(budget_steps)          # an episode takes >= 1 step: never more episodes than steps
    steps = np.zeros(budget_steps, dtype=np.int64)
    outcomes = np.zeros(budget_steps, dtype=np.int64)
    episodes, used = 0, 0
    while used < budget_steps:
        chunk = max(1, (budget_steps - used) // max_steps)  # cannot overrun while a chunk has > 1 episode
        used += learner.run(episodes, episodes + chunk, rewards, steps, outcomes)
        episodes += chunk
    rows, outcome, reward = learner.rollout()
    t = np.round(np.arange(len(rows)) * float(learner.s[sim.DT]), 12)
    run = LearnerRun(Route(t, rows[:, 0:3]), OUTCOME_NAMES[outcome], float(reward), int(used),
                     {"episodes": episodes, "episodes_stood": int(np.sum(outcomes[:episodes] == sim.STOOD))})
    return run, episodes


def train_qlambda(make_env: Callable, budget_steps: int, seed: int) -> LearnerRun:
    """Tabular Q(lambda) with ``[learning]`` on the environment's simulator (its model and configuration)."""
    env = make_env().unwrapped
    run, _ = learn_for_steps(env.model, env.config, seed, budget_steps)
    return run


def prepare_qlambda(make_env: Callable) -> None:
    """Compile (or load from numba's cache) the learning kernels before any run is timed."""
    from standup.learn.qlambda import warm_up

    env = make_env().unwrapped
    warm_up(env.model, env.config)


def describe_qlambda(config: Config) -> dict:
    ln = config.learning
    return {k: getattr(ln, k) for k in ("learning_rate", "trace_decay", "epsilon_half_life_episodes", "discount", "initial_q")}


# --------------------------------------------------------------------------- PPO
def require_extra(spec: LearnerSpec) -> None:
    """Raise InputError (exit 2, one line naming the extra) unless the learner's modules import."""
    for module in spec.modules:
        try:
            importlib.import_module(module)
        except ImportError:
            raise InputError(f"--learner {spec.name}",
                             f"needs the optional extra '{spec.extra}' ({module} is not installed): "
                             f"pip install 'standup[{spec.extra}]'") from None


def joint_angles(env) -> np.ndarray:
    """The simulator's joint angles (rad, ankle, knee, hip) at full precision (the observation is float32)."""
    from standup.sim import step as sim
    return env.unwrapped.sim.x[sim.X_Q:sim.X_Q + 3].copy()


def deterministic_rollout(policy: Callable[[np.ndarray], int], make_env: Callable, seed: int) -> LearnerRun:
    """Roll ``policy(observation) -> action`` out from Crouch to the end of an episode."""
    env = make_env()
    obs, _ = env.reset(seed=seed)
    q = [joint_angles(env)]
    reward, info, done = 0.0, {}, False
    while not done:
        obs, reward, terminated, truncated, info = env.step(policy(obs))
        q.append(joint_angles(env))
        done = terminated or truncated
    dt = float(env.unwrapped.sim.dt_s)
    t = np.round(np.arange(len(q)) * dt, 12)
    return LearnerRun(Route(t, np.array(q)), str(info["outcome"]), float(reward), 0)


def ppo_kwargs(section: PPO, seed: int) -> dict:
    """stable-baselines3 PPO keyword arguments from ``[ppo]``."""
    keys = ("learning_rate", "n_steps", "batch_size", "n_epochs", "gamma", "gae_lambda", "clip_range",
            "ent_coef", "vf_coef", "max_grad_norm")
    kwargs = {k: getattr(section, k) for k in keys}
    kwargs["policy_kwargs"] = {"net_arch": [int(w) for w in section.hidden_layers]}
    return {**kwargs, "seed": int(seed), "device": "cpu", "verbose": 0}


def check_ppo_section(section: PPO) -> None:
    """Bad input unless the rollout splits into whole minibatches (each key's own range is checked at load)."""
    rollout = section.n_envs * section.n_steps
    if rollout % section.batch_size:
        raise InputError("config [ppo]", f"batch_size {section.batch_size} must divide n_envs * n_steps = {rollout}")


def _episode_counter():
    """An SB3 callback that counts finished training episodes and those that stood up."""
    from stable_baselines3.common.callbacks import BaseCallback

    class EpisodeCounter(BaseCallback):
        def __init__(self):
            super().__init__()
            self.episodes, self.stood = 0, 0

        def _on_step(self) -> bool:
            for done, info in zip(self.locals["dones"], self.locals["infos"]):
                if done:
                    self.episodes += 1
                    self.stood += info.get("outcome") == "stood"
            return True

    return EpisodeCounter()


def train_ppo(make_env: Callable, budget_steps: int, seed: int) -> LearnerRun:
    """PPO (stable-baselines3, ``[ppo]``) on ``n_envs`` copies of the environment, then its deterministic rollout."""
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import DummyVecEnv

    section = make_env().unwrapped.config.ppo
    check_ppo_section(section)
    torch.set_num_threads(int(section.torch_threads))
    venv = DummyVecEnv([make_env] * int(section.n_envs))
    agent = PPO("MlpPolicy", venv, **ppo_kwargs(section, seed))
    counter = _episode_counter()
    agent.learn(total_timesteps=int(budget_steps), callback=counter)
    run = deterministic_rollout(lambda obs: int(agent.predict(obs, deterministic=True)[0]), make_env, seed)
    run.steps = int(agent.num_timesteps)
    run.details = {"episodes": counter.episodes, "episodes_stood": counter.stood, "updates": int(agent._n_updates)}
    venv.close()
    return run


def describe_ppo(config: Config) -> dict:
    return config.ppo.as_dict()


LEARNERS: dict[str, LearnerSpec] = {
    "qlambda": LearnerSpec("qlambda", train_qlambda, None, (), describe_qlambda, prepare_qlambda),
    "ppo": LearnerSpec("ppo", train_ppo, PPO_EXTRA, ("torch", "stable_baselines3"), describe_ppo),
}


def register_learner(spec: LearnerSpec) -> None:
    """Add a learner to the registry (``standup compare --learner NAME`` then finds it)."""
    LEARNERS[spec.name] = spec


def get_learner(name: str) -> LearnerSpec:
    """The registered learner ``name``, its extra checked (InputError otherwise).

    Every learner gets the same task, the Gymnasium environment that ``make_env`` returns (the
    stand-up simulator on one model and configuration), and the same budget: a number of environment
    control steps. After training, each returns its greedy (deterministic) rollout from Crouch as a
    route at the control rate; the harness retimes and evaluates every route the same way.

    - ``qlambda``: the project's tabular Watkins Q(lambda) (``standup.learn.qlambda``), run on the
      environment's own simulator (model and configuration) through its compiled episode loop;
      whole episodes until the budget is spent (the last one may overrun it by less than one episode).
    - ``ppo``: Proximal Policy Optimization from stable-baselines3 (the optional extra ``ppo``) on the
      environment itself, with the hyperparameters of ``[ppo]``; SB3 collects whole rollouts of
      ``n_envs * n_steps`` steps, so the budget is rounded up to a multiple of that.
    """
    if name not in LEARNERS:
        raise InputError("--learner", f"unknown learner '{name}' (known: {', '.join(LEARNERS)})")
    spec = LEARNERS[name]
    require_extra(spec)
    return spec


__all__ = ["LearnerRun", "LearnerSpec", "LEARNERS", "register_learner", "get_learner", "learn_for_steps",
           "deterministic_rollout", "PPO_EXTRA"]
