"""Configuration: the packaged TOML defaults overlaid with a user's file, validated key by key."""

from __future__ import annotations

import copy
import tomllib
from importlib import resources
from pathlib import Path
from typing import Any

from standup.exceptions import InputError
from standup.toml_input import read_toml

#: Dotted keys whose values may take either sign (all other numbers keep their default's sign).
SIGNED_KEYS: set[str] = {"reduce.stand_knee_rad"}
#: Dotted keys that take one of a fixed set of strings.
CHOICES: dict[str, tuple[str, ...]] = {}
CHOICES["evaluation.power_std_of"] = ("abs", "signed")  # energy: Eq. 7 of |power| or signed power

# learning: the simulator, Eq. 5 reward and Q(lambda) (standup/sim.py, standup/learning.py)
SIGNED_KEYS |= {"reward.fail", "reward.timeout", "learning.initial_q"}
CHOICES.update({
    "sim.torso_pitch": ("blend", "upright"),
    "sim.fall_criterion": ("zmp", "hip"),
    "sim.command_hold": ("ramp", "step"),
    "learning.trace_kind": ("replacing", "accumulating"),
})
CHOICES["optimal.objective"] = ("lost-energy", "electrical")  # optimal: what standup optimal minimises
CHOICES["viz.compare_layout"] = ("ghost", "side")  # viz: how --compare draws the second routine


def default_config() -> dict[str, Any]:
    """The packaged defaults (a fresh copy)."""
    text = resources.files("standup").joinpath("defaults.toml").read_text()
    return tomllib.loads(text)


def load_config(path: str | Path | None = None) -> dict[str, Any]:
    """Defaults overlaid with the TOML file at ``path`` (None: defaults only). Raises InputError."""
    config = default_config()
    if path is None:
        return config
    user = read_toml(path, "no such configuration file")
    return overlay(config, user, source=Path(path))


def overlay(base: dict, user: dict, source: str | Path | None = None, prefix: str = "") -> dict:
    """Return ``base`` updated with ``user``, checking every key against ``base``'s keys and types."""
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
            merged[key] = overlay(default, value, source, prefix=f"{dotted}.")
        else:
            merged[key] = check_value(dotted, value, default, source)
    return merged


def check_value(dotted: str, value: Any, default: Any, source) -> Any:
    """Validate one value against its default's type and sign; return it (ints widened to float)."""
    if isinstance(default, bool):
        if not isinstance(value, bool):
            raise InputError(source, f"'{dotted}' must be true or false, not {value!r}")
        return value
    if isinstance(default, (int, float)):
        ok_type = isinstance(value, (int, float)) and not isinstance(value, bool)
        if isinstance(default, int) and not isinstance(value, int):
            ok_type = False
        if not ok_type:
            want = "an integer" if isinstance(default, int) else "a number"
            raise InputError(source, f"'{dotted}' must be {want}, not {value!r}")
        if dotted not in SIGNED_KEYS:
            if default > 0 and not value > 0:
                raise InputError(source, f"'{dotted}' must be positive, not {value!r}")
            if default >= 0 and value < 0:
                raise InputError(source, f"'{dotted}' must not be negative, not {value!r}")
        return float(value) if isinstance(default, float) else value
    if isinstance(default, str):
        if not isinstance(value, str):
            raise InputError(source, f"'{dotted}' must be a string, not {value!r}")
        if dotted in CHOICES and value not in CHOICES[dotted]:
            raise InputError(source, f"'{dotted}' must be one of {', '.join(CHOICES[dotted])}, not {value!r}")
        return value
    if isinstance(default, list):
        if not isinstance(value, list):
            raise InputError(source, f"'{dotted}' must be a list, not {value!r}")
        return value
    raise InputError(source, f"'{dotted}' has an unsupported type")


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
