"""Configuration: the packaged TOML defaults overlaid with a user's file, validated key by key."""

from __future__ import annotations

import copy
import math
import re
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

import tomllib

from standup.io.exceptions import InputError
from standup.io.toml_input import read_toml

#: Dotted keys that take one of a fixed set of strings.
CHOICES: dict[str, tuple[str, ...]] = {}
CHOICES["evaluation.power_std_of"] = ("abs", "signed")  # energy: Eq. 7 of |power| or signed power

# learning: the simulator, Eq. 5 reward and Q(lambda) (standup/sim/step.py, standup/learn/qlambda.py)
CHOICES.update({
    "sim.torso_pitch": ("blend", "upright"),
    "sim.fall_criterion": ("zmp", "hip"),
    "sim.command_hold": ("ramp", "step"),
    "learning.trace_kind": ("replacing", "accumulating"),
    "reward.torque_measure": ("sum", "mean"),
    "reward.position_limits": ("check", "urdf"),
    "resample.timing": ("hold", "stretch"),
})
CHOICES["optimal.objective"] = ("lost-energy", "electrical")  # optimal: what standup optimal minimises
CHOICES["viz.compare_layout"] = ("ghost", "side")  # viz: how --compare draws the second routine

#: String keys that name something the loader checks later: a posture of the URDF's postures file
#: (an unknown name is bad input naming the URDF when the model is asked for it).
POSTURE_KEYS: set[str] = {"checks.start_posture", "checks.end_posture", "sim_robot.initial_posture"}

#: Declared range of every number (and of every element of a list of numbers), in interval notation:
#: "[a, b]" closed, "(a, b]" open at a, and so on; a list adds "x N" (exactly N elements) or
#: "x M..N". Values outside, NaN and infinity are bad input (exit 2, naming the file and the key).
#: A new key is one line: RANGES["section.key"] = "[low, high]" (tests/test_config.py requires one
#: for every number in defaults.toml). Bounds keep any file from asking for unbounded work.
RANGES: dict[str, str] = {
    "limits.max_input_bytes": "[1000, 10000000000]",
    "limits.max_field_chars": "[32, 100000]",
    "limits.max_route_rows": "[2, 10000000]",
    "limits.max_route_duration_s": "(0, 100000]",
    "limits.max_log_rows": "[2, 10000000]",
    "limits.max_log_duration_s": "(0, 100000]",
    "limits.max_workers": "[1, 1024]",
}
for _joint in ("ankle", "knee", "hip"):
    RANGES[f"motor.{_joint}.omega_s"] = "(0, 1]"  # s, time constant of a joint motor (NAO's: 2-10 ms)
    RANGES[f"motor.{_joint}.zeta"] = "(0, 100]"  # damping ratio
RANGES.update({
    "checks.joint_limit_margin_rad": "[0, 0.5]",
    "checks.posture_tolerance_rad": "[0, 0.1]",
    "checks.limit_tolerance_rad": "[0, 0.01]",  # never more than 10 mrad into a joint stop
    "checks.velocity_limit_fraction": "(0, 1]",  # never beyond the URDF limit
    "checks.effort_limit_fraction": "(0, 1]",
    "checks.zmp_margin_m": "[0, 0.05]",  # half of NAO's 0.1 m sole
    "checks.start_tolerance_rad": "[0, 0.5]",
    "checks.time_origin_tolerance_s": "[0, 0.01]",
    "checks.cycle_s": "[0.001, 0.1]",
    "checks.end_tolerance_rad": "[0, 0.5]",
    "checks.min_duration_s": "[0, 60]",
    "checks.max_duration_s": "(0, 600]",  # also bounds the work of judging one route
    "send.posture_speed_fraction": "(0, 1]",
    "send.start_tolerance_rad": "(0, 0.5]",
    "send.stiffness": "[0, 1]",  # NAO's stiffness is a fraction of the motor's full torque
    "send.record_period_s": "[0.01, 1]",  # not below NAO's 10 ms DCM cycle
    "send.connect_timeout_s": "(0, 300]",
    "send.stop_timeout_s": "(0, 60]",  # s, wait for the robot to confirm a stop after an interrupt
    "sim_robot.step_s": "[0.0001, 0.01]",  # at most the 10 ms DCM cycle
    "sim_robot.position_noise_rad": "[0, 0.1]",
    "sim_robot.current_noise_a": "[0, 1]",
    "sim_robot.noise_seed": "[0, 9223372036854775807]",
    "sim_robot.initial_stiffness": "[0, 1]",
    "identify.omega_min_s": "(0, 1]",
    "identify.omega_max_s": "(0, 10]",
    "identify.zeta_min": "(0, 100]",
    "identify.zeta_max": "(0, 1000]",
    "identify.grid_points": "[2, 100]",
    "identify.substeps": "[1, 1000]",
    "identify.max_evaluations": "[1, 100000]",
    "identify.warn_relative_error": "(0, 10]",
    "identify.gap_factor": "(1, 100]",
    "identify.gap_settle_s": "[0, 10]",
    "sim.control_dt_s": "[0.001, 0.05]",  # the motor model's exact steps (standup/model/motor.py)
    "sim.velocity_increment_rad_s": "(0, 10]",
    "sim.command_velocity_fraction": "(0, 1]",  # of the URDF velocity limit
    "sim.max_command_velocity_rad_s": "(0, 20]",
    "sim.episode_timeout_s": "(0, 600]",
    "sim.zmp_margin_m": "[0, 0.05]",
    "sim.hip_overhang_m": "[0, 1]",
    "reward.fail": "[-1000000, 1000000]",
    "reward.stand": "[-1000000, 1000000]",
    "reward.timeout": "[-1000000, 1000000]",
    "reward.torque_weight": "[0, 1000]",
    "reward.limit_tolerance_rad": "[0, 0.5]",
    "reward.stand_tolerance_rad": "(0, 1]",
    "reward.still_velocity_rad_s": "(0, 10]",
    "learning.episodes": "[1, 1000000]",  # ~70 s of CPU per run at the most
    "learning.learning_rate": "(0, 1]",
    "learning.trace_decay": "[0, 1]",
    "learning.epsilon_half_life_episodes": "(0, 10000000]",
    "learning.epsilon_start": "[0, 1]",
    "learning.epsilon_min": "[0, 1]",
    "learning.discount": "(0, 1]",
    "learning.initial_q": "[-1000000, 1000000]",
    "learning.trace_cutoff": "(0, 1]",
    "learning.angle_bin_rad": "[0.01, 3.2]",
    "learning.velocity_bin_rad_s": "[0.01, 10]",
    "learning.velocity_range_fraction": "(0, 1]",  # of the URDF velocity limit
    "learning.velocity_range_rad_s": "(0, 20]",
    "learning.max_states": "[1, 10000000]",
    "resample.duration_s": "(0, 60]",  # at most [checks] max_duration_s by default
    "resample.dt_s": "[0.001, 0.1]",
    "resample.fade_s": "(0, 30]",  # and at most half of duration_s (standup/learn/resample.py)
    "resample.smoothing_s": "[0, 7.5]",  # and at most duration_s / 8 (standup/learn/resample.py)
    "reduce.symmetry_tolerance_m": "[0, 0.01]",
    "reduce.axis_tolerance_rad": "[0, 0.1]",
    "reduce.limit_margin_rad": "[0, 0.5]",
    "reduce.stand_knee_rad": "[-3.2, 3.2]",
    "reduce.com_sole_fraction": "[0, 1]",
    "reduce.crouch_knee_step_rad": "[0.0001, 0.5]",
    "reduce.posture_scan_points": "[2, 100000]",
    "reduce.fallback_half_width_m": "(0, 1]",
    "reduce.reward_check_samples": "[2, 10000]",
    "calibration.runs": "[1, 1000]",
    "calibration.best_runs": "[1, 10000]",
    "calibration.seed": "[0, 9223372036854775807]",
    "calibration.grid.learning_rate": "(0, 1] x1..20",
    "calibration.grid.trace_decay": "[0, 1] x1..20",
    "calibration.grid.epsilon_half_life_episodes": "(0, 10000000] x1..20",
    "evaluation.dt_s": "[0.001, 0.1]",  # not below 1 ms: bounds the evaluation grid
    "evaluation.routine_duration_s": "(0, 600]",
    "evaluation.smoothing_window_s": "(0, 10]",
    "evaluation.smoothing_order": "[1, 7]",
    "electrical.voltage_v": "(0, 100]",
    "electrical.motors_per_joint": "[1, 10]",
    "electrical.gear_ratio": "(0, 10000]",
    "electrical.torque_constant_nm_a": "(0, 10]",
    "electrical.gear_efficiency": "(0, 1]",
    "electrical.motor_stall_torque_nm": "(0, 1]",
    "electrical.motor_no_load_speed_rpm": "(0, 100000]",
    "electrical.no_load_current_a": "[0, 10]",
    "electrical.winding_resistance_ohm": "(0, 1000]",
    "electrical.still_speed_rad_s": "(0, 10]",
    "sensor_log.gap_factor": "(1, 100]",
    "sensor_log.max_gap_s": "(0, 10]",
    "reproduce.quick.episodes": "[1, 1000000]",
    "reproduce.quick.runs": "[1, 1000]",
    "reproduce.quick.best_runs": "[1, 10000]",
    "reproduce.quick.learning_rate": "(0, 1] x1..20",
    "reproduce.quick.trace_decay": "[0, 1] x1..20",
    "reproduce.quick.epsilon_half_life_episodes": "(0, 10000000] x1..20",
    "optimal.duration_s": "[0.1, 60]",
    "optimal.knot_spacing_s": "[0.005, 10]",
    "optimal.sample_dt_s": "[0.001, 0.1]",
    "optimal.route_dt_s": "[0.001, 0.1]",
    "optimal.headroom": "(0, 0.1]",
    "optimal.zmp_headroom_m": "(0, 0.01]",
    "optimal.position_headroom_rad": "[0, 0.1]",
    "optimal.smoothing_torque_nm": "(0, 1]",
    "optimal.smoothing_speed_rad_s": "(0, 1]",
    "optimal.acceptable_tolerance": "(0, 1]",
    "optimal.acceptable_cost_change": "(0, 1]",
    "optimal.warm_start_mu": "(0, 1]",
    "optimal.tolerance": "(0, 1]",
    "optimal.constraint_tolerance": "(0, 1]",
    "optimal.max_iterations": "[1, 100000]",
    "viz.frame_rate_hz": "[1, 240]",
    "viz.repetitions": "[1, 100]",
    "viz.side_gap_m": "[0, 10]",
    "viz.ghost_opacity": "(0, 1]",
    "viz.floor_size_m": "(0, 100]",
    "viz.marker_radius_m": "(0, 1]",
    "viz.com_ground_radius_m": "(0, 1]",
    "viz.zmp_cone_height_m": "(0, 1]",
    "viz.marker_gap_m": "[0, 1]",
    "viz.line_radius_m": "(0, 1]",
    "viz.sole_thickness_m": "(0, 1]",
    "viz.camera_fov_deg": "(0, 180)",
    "viz.camera_margin": "[1, 100]",
})
for _colour in ("robot", "ghost", "com", "zmp", "sole", "background_top", "background_bottom", "floor"):
    RANGES[f"viz.{_colour}_rgb"] = "[0, 1] x3"  # r, g, b
# research-api: the Gymnasium env's rgb_array frames, and Fig. 5 of evaluate
RANGES["env.render_width_px"] = "[16, 4096]"  # px
RANGES["env.render_height_px"] = "[16, 4096]"  # px
for _colour in ("background", "ground", "robot", "com", "sole"):
    RANGES[f"env.render_{_colour}_rgb"] = "[0, 1] x3"  # r, g, b
RANGES["evaluation.fig5_postures"] = "[2, 30]"  # stick figures per routine
# compare: standup compare (standup/protocol/compare.py, standup/protocol/compare_learners.py; defaults.toml [compare], [ppo])
RANGES.update({
    "compare.budget_steps": "[1, 100000000]",  # control steps of training per run
    "compare.confidence": "(0, 1)",
    "ppo.n_envs": "[1, 64]",
    "ppo.n_steps": "[1, 100000]",
    "ppo.batch_size": "[1, 6400000]",  # must also divide n_envs * n_steps (checked when PPO starts)
    "ppo.n_epochs": "[1, 100]",
    "ppo.learning_rate": "(0, 1)",
    "ppo.gamma": "(0, 1]",
    "ppo.gae_lambda": "[0, 1]",
    "ppo.clip_range": "(0, 1)",
    "ppo.ent_coef": "[0, 1]",
    "ppo.vf_coef": "(0, 10]",
    "ppo.max_grad_norm": "(0, 100]",
    "ppo.hidden_layers": "[1, 4096] x1..8",  # widths of the hidden layers
    "ppo.torch_threads": "[1, 64]",
})
# simulate: the MuJoCo contact simulation (standup/contact_*.py, standup/contact/servo.py; defaults.toml [simulate])
CHOICES["simulate.torque_speed_envelope"] = ("auto", "on", "off")
RANGES.update({
    "simulate.timestep_s": "[0.00005, 0.001]",
    "simulate.servo_period_s": "[0.001, 0.05]",  # the motor model's exact step
    "simulate.friction": "(0, 2]",
    "simulate.contact_timeconst_s": "[0.0001, 0.1]",
    "simulate.sole_box_height_m": "(0, 0.1]",
    "simulate.sole_box_width_m": "(0, 1]",
    "simulate.preroll_s": "(0, 5]",
    "simulate.settle_s": "(0, 10]",
    "simulate.rotor_inertia_kg_m2": "(0, 1]",
    "simulate.servo_bandwidth_hz": "[5, 100]",
    "simulate.servo_damping_ratio": "[0.3, 3]",
    "simulate.envelope_match_fraction": "(0, 0.5]",
    "simulate.lift_threshold_m": "(0, 0.05]",
    "simulate.slip_threshold_m": "(0, 0.1]",
    "simulate.fall_pitch_rad": "(0, 1.5]",
    "simulate.fall_com_height_fraction": "(0, 1)",
    "simulate.stand_tolerance_rad": "(0, 0.5]",
    "simulate.record_dt_s": "[0.001, 0.1]",
})

#: Pairs (a, b) of keys whose values must satisfy a <= b.
ORDERED: list[tuple[str, str]] = [
    ("checks.min_duration_s", "checks.max_duration_s"),
    ("identify.omega_min_s", "identify.omega_max_s"),
    ("identify.zeta_min", "identify.zeta_max"),
    ("learning.epsilon_min", "learning.epsilon_start"),
]


@dataclass(frozen=True)
class Range:
    """A declared interval (``low``/``high`` with open or closed ends) and, for lists, a length range."""

    low: float
    high: float
    low_closed: bool
    high_closed: bool
    min_len: int | None = None  # None: a single number
    max_len: int | None = None

    @property
    def is_list(self) -> bool:
        return self.min_len is not None

    def contains(self, x: float) -> bool:
        if not math.isfinite(x):
            return False
        above = x >= self.low if self.low_closed else x > self.low
        below = x <= self.high if self.high_closed else x < self.high
        return above and below

    def interval(self) -> str:
        return (f"{'[' if self.low_closed else '('}{_plain_number(self.low)}, {_plain_number(self.high)}"
                f"{']' if self.high_closed else ')'}")

    def __str__(self) -> str:
        if not self.is_list:
            return self.interval()
        n = str(self.min_len) if self.min_len == self.max_len else f"{self.min_len}..{self.max_len}"
        return f"{self.interval()} x{n}"


_RANGE_SYNTAX = re.compile(r"^([\[(])\s*([^,\s]+)\s*,\s*([^\])\s]+)\s*([\])])(?:\s*x\s*(\d+)(?:\.\.(\d+))?)?$")


def parse_range(text: str) -> Range:
    """A Range from interval notation, e.g. "(0, 1]" or "[0, 1] x3" or "(0, 1] x1..20"."""
    m = _RANGE_SYNTAX.match(text.strip())
    if not m:
        raise ValueError(f"not a range: {text!r}")
    lo_b, lo, hi, hi_b, n1, n2 = m.groups()
    low, high = float(lo), float(hi)
    if not (math.isfinite(low) and math.isfinite(high) and low <= high):
        raise ValueError(f"not a finite range: {text!r}")
    min_len = None if n1 is None else int(n1)
    max_len = None if n1 is None else int(n2 if n2 is not None else n1)
    return Range(low, high, lo_b == "[", hi_b == "]", min_len, max_len)


def check_option(option: str, value, dotted: str):
    """Validate a command-line ``option`` that stands in for the key ``dotted`` against that key's
    declared range (InputError naming the option); return the value. None passes through."""
    if value is None:
        return None
    rng = declared_range(dotted)
    if isinstance(value, float) and not math.isfinite(value):
        raise InputError(option, f"must be a finite number, not {value}")
    if not rng.contains(value):
        raise InputError(option, f"must be in {rng.interval()} (the range of {dotted}), not {_shown(value)}")
    return value


def check_workers(option: str, workers: int | None, config: dict) -> int | None:
    """A worker count in [1, [limits] max_workers] (InputError naming the option); None passes."""
    if workers is None:
        return None
    cap = config["limits"]["max_workers"]
    if not 1 <= workers <= cap:
        raise InputError(option, f"must be in [1, {cap}] ([limits] max_workers), not {workers}")
    return workers


def declared_range(dotted: str) -> Range | None:
    """The declared Range of a dotted key (None if it has none)."""
    return parse_range(RANGES[dotted]) if dotted in RANGES else None


def _plain_number(x) -> str:
    """A number as plain text: 50, 0.3, 1e-07 (never ``np.float64(...)``)."""
    x = float(x)
    return str(int(x)) if x.is_integer() and abs(x) < 1e16 else repr(x)


def default_config() -> dict[str, Any]:
    """The packaged defaults (a fresh copy)."""
    text = resources.files("standup.config").joinpath("defaults.toml").read_text()
    return tomllib.loads(text)


def input_limits(config: dict | None = None) -> dict[str, Any]:
    """The ``[limits]`` section of ``config`` (None: of the defaults)."""
    return (config if config is not None else default_config())["limits"]


def load_config(path: str | Path | None = None) -> dict[str, Any]:
    """Defaults overlaid with the TOML file at ``path`` (None: defaults only). Raises InputError."""
    config = default_config()
    if path is None:
        return config
    user = read_toml(path, "no such configuration file")
    return overlay(config, user, source=Path(path))


def overlay(base: dict, user: dict, source: str | Path | None = None, prefix: str = "") -> dict:
    """Return ``base`` updated with ``user``, checking every key against ``base``'s keys, types and
    declared ranges (and, at the top level, the ORDERED pairs)."""
    merged = _overlay(base, user, source, prefix)
    if not prefix:
        check_ordered(merged, source)
    return merged


def check_ordered(config: dict, source=None) -> None:
    """InputError unless every ORDERED pair (a, b) present in ``config`` has a <= b."""
    for a, b in ORDERED:
        va, vb = _lookup(config, a), _lookup(config, b)
        if va is not None and vb is not None and not va <= vb:
            raise InputError(source, f"'{a}' ({_plain_number(va)}) must not exceed '{b}' ({_plain_number(vb)})")


def _lookup(config: dict, dotted: str):
    node = config
    for part in dotted.split("."):
        if not isinstance(node, dict) or part not in node:
            return None
        node = node[part]
    return node


def _overlay(base: dict, user: dict, source, prefix: str) -> dict:
    merged = copy.deepcopy(base)
    for key, value in user.items():
        dotted = f"{prefix}{key}"
        if key not in base:
            kind = "section" if isinstance(value, dict) else "key"
            raise InputError(source, f"unknown {kind} '{dotted}'")
        default = base[key]
        if isinstance(default, dict):
            if not isinstance(value, dict):
                raise InputError(source, f"'{dotted}' must be a section")
            merged[key] = _overlay(default, value, source, f"{dotted}.")
        else:
            merged[key] = check_value(dotted, value, default, source)
    return merged


def check_value(dotted: str, value: Any, default: Any, source) -> Any:
    """Validate one value against its default's type and its declared range; return it (ints
    widened to float for float keys)."""
    if isinstance(default, bool):
        if not isinstance(value, bool):
            raise InputError(source, f"'{dotted}' must be true or false, not {_shown(value)}")
        return value
    if isinstance(default, (int, float)):
        return _check_number(dotted, value, default, source, declared_range(dotted))
    if isinstance(default, str):
        if not isinstance(value, str):
            raise InputError(source, f"'{dotted}' must be a string, not {_shown(value)}")
        if dotted in CHOICES and value not in CHOICES[dotted]:
            raise InputError(source, f"'{dotted}' must be one of {', '.join(CHOICES[dotted])}, not {_shown(value)}")
        if len(value) > MAX_TEXT_CHARS:
            raise InputError(source, f"'{dotted}' is longer than {MAX_TEXT_CHARS} characters")
        return value
    if isinstance(default, list):
        if not isinstance(value, list):
            raise InputError(source, f"'{dotted}' must be a list, not {_shown(value)}")
        rng = declared_range(dotted)
        if rng is not None and rng.is_list:
            if not rng.min_len <= len(value) <= rng.max_len:
                n = str(rng.min_len) if rng.min_len == rng.max_len else f"{rng.min_len} to {rng.max_len}"
                raise InputError(source, f"'{dotted}' must hold {n} numbers, not {len(value)}")
            element = default[0] if default else 0.0
            return [_check_number(f"{dotted}[{i}]", v, element, source, rng) for i, v in enumerate(value)]
        return value
    raise InputError(source, f"'{dotted}' has an unsupported type")


#: Longest string value (characters) of any key.
MAX_TEXT_CHARS = 200


def _check_number(dotted: str, value, default, source, rng: Range | None):
    ok_type = isinstance(value, (int, float)) and not isinstance(value, bool)
    if isinstance(default, int) and not isinstance(value, int):
        ok_type = False
    if not ok_type:
        want = "an integer" if isinstance(default, int) else "a number"
        raise InputError(source, f"'{dotted}' must be {want}, not {_shown(value)}")
    if not math.isfinite(value):
        raise InputError(source, f"'{dotted}' must be a finite number, not {_shown(value)}")
    if rng is None:
        raise InputError(source, f"'{dotted}' has no declared range (standup/config/load.py RANGES)")
    if not rng.contains(value):
        raise InputError(source, f"'{dotted}' must be in {rng.interval()}, not {_shown(value)}")
    return float(value) if isinstance(default, float) else value


def _shown(value) -> str:
    """A value as the user wrote it, short: numbers plain, strings quoted, long things cut."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return _plain_number(value) if math.isfinite(value) else str(value)
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def config_to_toml(config: dict, prefix: str = "") -> str:
    """Write a configuration back as TOML (so an output directory records what it ran with)."""
    lines: list[str] = []
    scalars = {k: v for k, v in config.items() if not isinstance(v, dict)}
    tables = {k: v for k, v in config.items() if isinstance(v, dict)}
    if prefix and scalars:
        lines.append(f"[{prefix}]")
    for k, v in scalars.items():
        lines.append(f"{k} = {_toml_value(v)}")
    if scalars:
        lines.append("")
    for k, v in tables.items():
        lines.append(config_to_toml(v, f"{prefix}.{k}" if prefix else k))
    return "\n".join(lines)


def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(v)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    raise TypeError(type(v))
