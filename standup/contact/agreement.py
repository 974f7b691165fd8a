"""How far MuJoCo's contact simulation agrees with our model: tracking, torques, centre of pressure, Eqs. 6-8."""

from __future__ import annotations

import numpy as np

from standup.evaluate.energy import (
    JOINTS,
    evaluate_motion,
    motion_from_route,
    power_metrics,
)
from standup.model.route import Route

ENERGY_KEYS = ("mean_abs_power_w", "power_std_w", "lost_energy", "mean_abs_torque_nm")


def _rel_pct(a: float, b: float) -> float | None:
    """100 (a - b) / |b|; None when b is 0."""
    return None if b == 0 else float(100.0 * (a - b) / abs(b))


def _per_joint(values) -> dict:
    return {j: float(v) for j, v in zip(JOINTS, values)}


def agreement(model, record, route: Route, config: dict, evaluation=None) -> dict:
    """The agreement block of summary.json (SI units; ``*_pct`` = 100 (MuJoCo - ours) / |ours|).

    * tracking: simulated joint angle against the commanded route and against the motor model's
      reference (what the servo tracks), over the whole run;
    * torque_vs_rnea: MuJoCo's actuator torques against ``SagittalModel.rnea`` (foot fixed) of the
      simulated motion (its angles, speeds and integrator accelerations) plus the rotor inertia's
      J qdd (MuJoCo's armature, ``rotor_inertia_rms_nm`` says how much it is), over the whole run;
    * cop_vs_zmp: MuJoCo's centre of pressure against ``SagittalModel.zmp`` of the simulated
      motion (whole run) and against the ZMP ``standup evaluate`` computes for the route (over
      the route, its grid interpolated to the servo samples);
    * energy: Eqs. 6-8 (``power_metrics``) of MuJoCo's actuator torques and joint speeds over the
      route's duration, against ``standup evaluate``'s metrics of the route (``evaluation``: an
      ``energy.Evaluation`` of it, computed here when None).
    """
    ev = evaluation or evaluate_motion(model, motion_from_route(route, config, "route"), config)
    t, q, qd, qdd, tau = record.t, record.q, record.qd, record.qdd, record.tau
    cmd_err = q - record.command
    ref_err = q - record.q_ref
    rnea = np.array([model.rnea(a, b, c) for a, b, c in zip(q, qd, qdd)])
    rotor = config["simulate"]["rotor_inertia_kg_m2"] * qdd
    d_tau = tau - (rnea + rotor)
    zmp_sim = np.array([model.zmp(a, b, c) for a, b, c in zip(q, qd, qdd)])
    contact = record.normal_force > 0
    in_route = t <= route.duration_s + 1e-9
    zmp_eval = np.interp(t[in_route], ev.motion.t, ev.zmp)
    cop_route = record.cop_x[in_route]
    both = np.isfinite(cop_route)
    d_cop_sim = np.abs(record.cop_x[contact] - zmp_sim[contact])
    d_cop_eval = np.abs(cop_route[both] - zmp_eval[both])
    complete = bool(t[-1] >= route.duration_s - 1e-9)
    mj = power_metrics(t[in_route], tau[in_route], qd[in_route], config["evaluation"]["power_std_of"])
    ours = ev.metrics
    energy = {"window_s": [0.0, float(t[in_route][-1])], "complete": complete, "total": {}, "joints": {}}
    for k in ENERGY_KEYS:
        energy["total"][k] = {"mujoco": mj["total"][k], "evaluate": ours["total"][k],
                              "diff_pct": _rel_pct(mj["total"][k], ours["total"][k])}
    for j in JOINTS:
        energy["joints"][j] = {k: {"mujoco": mj["joints"][j][k], "evaluate": ours["joints"][j][k],
                                   "diff_pct": _rel_pct(mj["joints"][j][k], ours["joints"][j][k])}
                               for k in ENERGY_KEYS}
    return {
        "tracking": {
            "max_abs_command_error_rad": _per_joint(np.abs(cmd_err).max(axis=0)),
            "rms_command_error_rad": _per_joint(np.sqrt((cmd_err**2).mean(axis=0))),
            "max_abs_servo_error_rad": _per_joint(np.abs(ref_err).max(axis=0)),
        },
        "torque_vs_rnea": {
            "rms_diff_nm": _per_joint(np.sqrt((d_tau**2).mean(axis=0))),
            "max_abs_diff_nm": _per_joint(np.abs(d_tau).max(axis=0)),
            "rms_torque_nm": _per_joint(np.sqrt((tau**2).mean(axis=0))),
            "rotor_inertia_rms_nm": _per_joint(np.sqrt((rotor**2).mean(axis=0))),
        },
        "cop_vs_zmp": {
            "max_abs_diff_simulated_motion_m": float(d_cop_sim.max()) if d_cop_sim.size else None,
            "max_abs_diff_route_m": float(d_cop_eval.max()) if d_cop_eval.size else None,
            "rms_diff_route_m": float(np.sqrt((d_cop_eval**2).mean())) if d_cop_eval.size else None,
            "samples_without_contact": int((~contact).sum()),
        },
        "energy": energy,
    }, ev, zmp_sim
