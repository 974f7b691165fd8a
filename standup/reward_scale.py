"""How the paper's Eq. 5 torque term scales to another robot: the static torque of standing up."""

from __future__ import annotations

import numpy as np

from standup.model import SagittalModel


def static_mean_torque(model, samples: int) -> float:
    """Mean over ``samples`` postures on the straight joint-space line Crouch -> Stand of the mean
    |gravity torque| of the three joints (N m): about the "average torque" of a slow stand-up."""
    crouch, stand = model.posture("crouch"), model.posture("stand")
    path = [crouch + t * (stand - crouch) for t in np.linspace(0.0, 1.0, samples)]
    return float(np.mean([np.abs(model.gravity_torques(q)).mean() for q in path]))


def scaled_torque_weight(model, reference, torque_weight: float, samples: int) -> float:
    """``reward.torque_weight`` (1/N m) that gives ``model`` the same torque penalty for a slow stand-up
    as ``torque_weight`` gives the ``reference`` robot (NAO): scaled by their static mean torques."""
    return torque_weight * static_mean_torque(reference, samples) / static_mean_torque(model, samples)


def standing_reward_estimate(model, reward: dict, samples: int) -> float:
    """Eq. 5's reward for standing after a slow stand-up: stand - torque_weight * static mean torque."""
    return reward["stand"] - reward["torque_weight"] * static_mean_torque(model, samples)


def reward_check(model, config: dict) -> str:
    """One paragraph: would Eq. 5 with this configuration's [reward] reward this robot for standing?"""
    reward, n = config["reward"], config["reduce"]["reward_check_samples"]
    nao = SagittalModel()
    torque, nao_torque = static_mean_torque(model, n), static_mean_torque(nao, n)
    standing = standing_reward_estimate(model, reward, n)
    weight = scaled_torque_weight(model, nao, reward["torque_weight"], n)
    text = (f"Reward check: a slow Crouch-to-Stand needs a mean |torque| of {torque:.3g} N m (NAO: {nao_torque:.3g}), "
            f"so Eq. 5 would score standing {reward['stand']:g} - {reward['torque_weight']:g} x {torque:.3g} = {standing:.3g}")
    below = [f"{what} ({reward[key]:g})" for what, key in (("a fall", "fail"), ("a time-out", "timeout"))
             if standing < reward[key]]
    if below:
        text += (f", below {' and '.join(below)}: a learner would rather not stand. Give [reward] torque_weight = "
                 f"{weight:.3g} (NAO's torque penalty scaled to this robot) in a --config file.")
    else:
        text += f"; NAO's torque penalty scaled to this robot would be torque_weight = {weight:.3g}."
    return text
