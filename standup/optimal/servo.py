"""The optimum's servo view: the motion NAO's joints execute with the optimum's route as their command."""

from __future__ import annotations

import copy

import numpy as np

from standup.config.sections import Config
from standup.evaluate.differentiate import spline_derivatives
from standup.model.motor import joint_motors
from standup.model.servo_response import ramped_response, servo_grid, settle_s
from standup.optimal.problem import StandUpProblem

#: Map entries below this (rad per rad of control point) are dropped from the executed motion's maps: the
#: motor model's memory fades with its slowest pole, so the Jacobian stays banded instead of dense.
NEGLIGIBLE = 1e-13


def executed_problem(problem: StandUpProblem, config: Config) -> StandUpProblem:
    """A copy of ``problem`` whose affine maps x -> (q, qd, qdd) give the motion ``standup check``'s servo
    check judges (``standup.evaluate.checks.servo_motion``), at its times: the not-a-knot cubic through the
    route's samples (``problem.t_route``), its last sample held, drives each joint's Eq. 2 motor model
    (``[motor]``) on a ``[checks] servo_step_s`` grid from rest at Crouch, judged every ``cycle_s`` over
    the route and the settling after it. Its ``dynamics`` are the torques and ground wrench of what the
    robot executes (the spline and the motor model are linear, so the maps stay affine)."""
    c = config.checks
    motors = list(joint_motors(config).values())
    t_route = problem.t_route
    t, per_cycle = servo_grid(problem.duration_s, c.cycle_s, c.servo_step_s,
                              settle_s(motors, c.servo_settle_time_constants))
    # the cubic through the route's samples is linear in them: (F, M) weights of each sample
    spline, _, _ = spline_derivatives(t_route, np.eye(len(t_route)), np.minimum(t, t_route[-1]))
    lin_route, off_route = problem._affine_maps(t_route)
    n = len(t[::per_cycle])
    lin, off = np.zeros((3, n, 3, problem.nx)), np.zeros((3, n, 3))
    for j, motor in enumerate(motors):
        command = spline @ np.column_stack([lin_route[0, :, j], off_route[0, :, j]])
        for d, values in enumerate(ramped_response(motor, t[1] - t[0], command)):
            values = values[::per_cycle]
            lin[d, :, j] = np.where(np.abs(values[:, :-1]) < NEGLIGIBLE, 0.0, values[:, :-1])
            off[d, :, j] = values[:, -1]
    executed = copy.copy(problem)
    executed.t, executed.n = t[::per_cycle], n
    executed.lin, executed.off = lin, off
    executed.jac_pattern = executed._jacobian_pattern()
    executed.ff_data = executed.ff.createData()
    executed._cache_key = None
    return executed
