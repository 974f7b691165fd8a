"""The verdict of a contact simulation: stood, or how it failed (fell, tipped, slipped, short of Stand)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from standup.config.sections import Config

#: In order of precedence: the first that applies is the verdict.
VERDICTS = ("fell", "tipped", "slipped", "short", "stood")


@dataclass
class Verdict:
    """``name`` is one of VERDICTS; ``measures`` the numbers it rests on (SI units); ``reasons``
    one sentence per failed criterion."""

    name: str
    measures: dict
    reasons: list[str] = field(default_factory=list)

    @property
    def stood(self) -> bool:
        return self.name == "stood"


def _friction_use(record, friction: float) -> float | None:
    """Largest |friction| / (mu x normal force) over the samples with contact (1: at Coulomb's limit,
    where a real sole slides; far below 1, a slide is the soft contact's creep); None if not recorded."""
    if record.tangential_force is None:
        return None
    touch = record.normal_force > 0
    if not touch.any():
        return None
    return float(np.max(np.abs(record.tangential_force[touch]) / (friction * record.normal_force[touch])))


def judge(record, model, config: Config) -> Verdict:
    """Judge a SimulationRecord by ``[simulate]``:

    * fell: the foot pitched beyond ``fall_pitch_rad``, or the CoM sank below
      ``fall_com_height_fraction`` of the commanded posture's CoM height;
    * tipped: the heel or the toe rose more than ``lift_threshold_m`` above its rest height (t = 0);
    * slipped: the foot, flat on the floor (heel and toe down), slid more than ``slip_threshold_m``;
    * short: the robot ends (after ``settle_s``) with a joint farther than ``stand_tolerance_rad``
      from the model's Stand posture (not judged when the run stopped at a fall);
    * stood: none of these.
    """
    sim = config.simulate
    heel_lift = record.heel_z - record.heel_z[0]
    toe_lift = record.toe_z - record.toe_z[0]
    flat = (heel_lift <= sim.lift_threshold_m) & (toe_lift <= sim.lift_threshold_m)
    slide = np.abs(record.base[:, 0] - record.base[0, 0])
    com_ratio = record.com[:, 1] / record.com_cmd_z
    stand_error = np.abs(record.q[-1] - model.posture("stand"))
    m = {
        "max_friction_use": _friction_use(record, sim.friction),
        "max_foot_pitch_rad": float(np.abs(record.base[:, 2]).max()),
        "min_com_height_ratio": float(com_ratio.min()),
        "max_heel_lift_m": float(heel_lift.max()),
        "max_toe_lift_m": float(toe_lift.max()),
        "max_flat_slide_m": float(slide[flat].max()) if flat.any() else 0.0,
        "final_stand_error_rad": {j: float(e) for j, e in zip(model.joint_names, stand_error)},
        "simulated_s": float(record.t[-1]),
        "stopped_early": bool(record.stopped_early),
    }
    reasons = {}
    if record.stopped_early or m["max_foot_pitch_rad"] > sim.fall_pitch_rad:
        at = float(record.t[np.argmax(np.abs(record.base[:, 2]) > sim.fall_pitch_rad)])
        reasons["fell"] = f"the foot pitched past {sim.fall_pitch_rad} rad at t = {at:.3f} s"
    elif m["min_com_height_ratio"] < sim.fall_com_height_fraction:
        at = float(record.t[np.argmax(com_ratio < sim.fall_com_height_fraction)])
        reasons["fell"] = (f"the CoM sank to {m['min_com_height_ratio']:.2f} of the commanded height at t = {at:.3f} s "
                           "(the servos could not hold the posture)")
    lift = max(m["max_heel_lift_m"], m["max_toe_lift_m"])
    if lift > sim.lift_threshold_m:
        edge = "heel" if m["max_heel_lift_m"] >= m["max_toe_lift_m"] else "toe"
        series = heel_lift if edge == "heel" else toe_lift
        at = float(record.t[np.argmax(series > sim.lift_threshold_m)])
        reasons["tipped"] = f"the {edge} lifted {lift * 1000:.1f} mm (first above {sim.lift_threshold_m * 1000:g} mm at t = {at:.3f} s)"
    if m["max_flat_slide_m"] > sim.slip_threshold_m:
        use = m["max_friction_use"]
        reasons["slipped"] = (f"the flat foot slid {m['max_flat_slide_m'] * 1000:.1f} mm along the floor"
                              + ("" if use is None else f" (friction used at most {100 * use:.2g} % of mu N)"))
    worst = int(np.argmax(stand_error))
    if stand_error[worst] > sim.stand_tolerance_rad and not record.stopped_early:
        reasons["short"] = (f"the routine stops short of Stand: the {model.joint_names[worst]} ends "
                            f"{stand_error[worst]:.3f} rad from it (tolerance {sim.stand_tolerance_rad} rad)")
    name = next((v for v in VERDICTS if v in reasons), "stood")
    return Verdict(name, m, [reasons[v] for v in VERDICTS if v in reasons])
