"""The calibration grid: which values of the three learning parameters the sweep tries."""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from pathlib import Path

from standup.config.sections import Config
from standup.io.exceptions import InputError
from standup.io.toml_input import read_toml

#: The calibrated parameters, in the order they appear in every table and seed (all in config [learning]).
PARAMETERS = ("learning_rate", "trace_decay", "epsilon_half_life_episodes")

#: Allowed range of each parameter: (low, high, low_inclusive, high_inclusive).
RANGES = {
    "learning_rate": (0.0, 1.0, False, True),  # alpha in (0, 1]
    "trace_decay": (0.0, 1.0, True, True),  # lambda in [0, 1]
    "epsilon_half_life_episodes": (0.0, math.inf, False, False),  # episodes, > 0
}


@dataclass(frozen=True)
class Grid:
    """Values tried per parameter; the sweep runs every combination (the Cartesian product)."""

    values: dict[str, tuple[float, ...]]

    def sets(self) -> list[dict[str, float]]:
        """All parameter sets, in a fixed order (last parameter varies fastest)."""
        axes = [self.values[name] for name in PARAMETERS]
        return [dict(zip(PARAMETERS, combo)) for combo in itertools.product(*axes)]

    def to_dict(self) -> dict[str, list[float]]:
        return {name: list(self.values[name]) for name in PARAMETERS}

    def to_toml(self) -> str:
        return "".join(f"{name} = [{', '.join(repr(v) for v in self.values[name])}]\n" for name in PARAMETERS)

    def __len__(self) -> int:
        return math.prod(len(v) for v in self.values.values())


def check_param_value(name: str, value, source) -> float:
    """Validate one parameter value (a number in its range); return it as float. Raises InputError."""
    if name not in RANGES:
        raise InputError(source, f"unknown parameter '{name}' (known: {', '.join(PARAMETERS)})")
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise InputError(source, f"'{name}' values must be finite numbers, not {value!r}")
    low, high, low_in, high_in = RANGES[name]
    if (value < low or (value == low and not low_in)) or (value > high or (value == high and not high_in)):
        lo = "[" if low_in else "("
        hi = "]" if high_in else ")"
        raise InputError(source, f"'{name}' value {value!r} is outside {lo}{low}, {high}{hi}")
    return float(value)


def grid_from_mapping(data: dict, source, fallback: dict[str, float]) -> Grid:
    """Build a Grid from ``{parameter: [values]}``; a parameter left out is fixed at ``fallback[parameter]``."""
    for name in data:
        if name not in RANGES:
            raise InputError(source, f"unknown parameter '{name}' (known: {', '.join(PARAMETERS)})")
    values = {}
    for name in PARAMETERS:
        if name not in data:
            if name not in fallback:
                raise InputError(source, f"'{name}' is missing and [learning] has no value for it")
            values[name] = (check_param_value(name, fallback[name], source),)
            continue
        raw = data[name]
        if not isinstance(raw, list):
            raise InputError(source, f"'{name}' must be a list of numbers, not {raw!r}")
        if not raw:
            raise InputError(source, f"'{name}' is an empty list: give at least one value")
        checked = tuple(check_param_value(name, v, source) for v in raw)
        if len(set(checked)) != len(checked):
            raise InputError(source, f"'{name}' lists a value twice")
        values[name] = checked
    return Grid(values)


def default_grid(config: Config, source="[calibration.grid]") -> Grid:
    """The grid of the configuration's ``[calibration.grid]`` section (the paper's 5 x 5 x 5 by default)."""
    return grid_from_mapping(config.calibration.grid.as_dict(), source, config.learning.as_dict())


def load_grid(path: str | Path | None, config: Config) -> Grid:
    """The grid in the TOML file at ``path`` (None: the configuration's default grid).

    The file holds up to three keys, each a list of values: ``learning_rate``, ``trace_decay``,
    ``epsilon_half_life_episodes``. A parameter left out is not swept: it keeps its ``[learning]`` value.
    """
    if path is None:
        return default_grid(config)
    path = Path(path)
    data = read_toml(path, "no such grid file")
    if not data:
        raise InputError(path, f"no parameters in the grid file (expected some of {', '.join(PARAMETERS)})")
    return grid_from_mapping(data, path, config.learning.as_dict())
