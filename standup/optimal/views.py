"""Other views of the optimum's motion: what ``standup check`` judges of its route, and what the servos execute."""

from __future__ import annotations

import numpy as np

from standup.config.sections import Config
from standup.evaluate.checks import judged_times
from standup.evaluate.differentiate import commanded_angles, spline_derivatives
from standup.model.servo_response import ramped_response, servo_setup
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
    motors, t, per_cycle = servo_setup(problem.duration_s, config)
    t_route = problem.t_route
    # the commanded angles are linear in the route's samples: (F, M) weights of each sample
    spline = commanded_angles(t_route, np.eye(len(t_route)), t)
    n = len(t[::per_cycle])
    lin, off = np.zeros((3, n, 3, problem.nx)), np.zeros((3, n, 3))
    for j, motor in enumerate(motors):
        command = spline @ np.column_stack([problem.route_lin[0, :, j], problem.route_off[0, :, j]])
        for d, values in enumerate(ramped_response(motor, t[1] - t[0], command)):
            values = values[::per_cycle]
            lin[d, :, j] = np.where(np.abs(values[:, :-1]) < NEGLIGIBLE, 0.0, values[:, :-1])
            off[d, :, j] = values[:, -1]
    return problem.with_maps(t[::per_cycle], lin, off)


def judged_problem(problem: StandUpProblem, config: Config) -> StandUpProblem:
    """A copy of ``problem`` whose affine maps give the motion ``standup check`` judges of the route: the
    not-a-knot cubic through its samples (``problem.t_route``) and its derivatives, at the check's judged
    times (``standup.evaluate.checks.judged_times``, every sample and every ``[checks] cycle_s`` between).
    The solver's quintic and that cubic differ most at the ends, where the route leaves or reaches rest."""
    t_route = problem.t_route
    t = judged_times(t_route, config.checks.cycle_s)
    weights = spline_derivatives(t_route, np.eye(len(t_route)), t)  # (3,) of (M', M): value, speed, acceleration
    lin = np.stack([np.einsum("km,mjx->kjx", w, problem.route_lin[0]) for w in weights])
    lin[np.abs(lin) < NEGLIGIBLE] = 0.0  # a spline sample's influence decays geometrically along the route
    off = np.stack([w @ problem.route_off[0] for w in weights])
    return problem.with_maps(t, lin, off)


def check_views(problem: StandUpProblem, config: Config) -> dict[str, StandUpProblem]:
    """The views ``standup check`` judges besides the solver's own grid: "judged" (the route's cubic) and
    "servo" (what the joints execute), for ``solve(..., views=)``."""
    return {"judged": judged_problem(problem, config), "servo": executed_problem(problem, config)}
