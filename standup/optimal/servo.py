"""The optimum's servo view: the motion NAO's joints execute with the optimum's route as their command."""

from __future__ import annotations

import copy

import numpy as np

from standup.config.sections import Config
from standup.model.joints import JOINTS
from standup.model.motor import JointMotor
from standup.model.servo_response import fine_step, ramped_response
from standup.optimal.problem import StandUpProblem

#: Map entries below this (rad per rad of control point) are dropped from the executed motion's maps: the
#: motor model's memory decays as exp(-45 t / s), so the Jacobian stays banded (0.5 s) instead of dense.
NEGLIGIBLE = 1e-13


def executed_problem(problem: StandUpProblem, config: Config) -> StandUpProblem:
    """A copy of ``problem`` whose affine maps x -> (q, qd, qdd) give, at the same sample times, the motion
    of ``standup check``'s servo check: each joint's Eq. 2 motor model (``[motor]``) driven by the route's
    angle on a grid of ``[checks] servo_step_s``, from rest at Crouch. Its ``dynamics`` are then the torques
    and ground wrench of what the robot executes (the motor model is linear, so the maps stay affine)."""
    c = config.checks
    dt = float(problem.t[1] - problem.t[0])
    step, per_sample = fine_step(dt, c.servo_step_s)
    fine = np.arange((problem.n - 1) * per_sample + 1) * step
    lin_cmd, off_cmd = problem._affine_maps(fine)
    lin, off = np.zeros_like(problem.lin), np.zeros_like(problem.off)
    for j, name in enumerate(JOINTS):
        m = getattr(config.motor, name)
        columns = np.column_stack([lin_cmd[0, :, j], off_cmd[0, :, j]])  # from rest at the (fixed) first command
        for d, values in enumerate(ramped_response(JointMotor(m.omega_s, m.zeta), step, columns)):
            values = values[::per_sample]
            lin[d, :, j] = np.where(np.abs(values[:, :-1]) < NEGLIGIBLE, 0.0, values[:, :-1])
            off[d, :, j] = values[:, -1]
    executed = copy.copy(problem)
    executed.lin, executed.off = lin, off
    executed.jac_pattern = executed._jacobian_pattern()
    executed.ff_data = executed.ff.createData()
    executed._cache_key = None
    return executed
