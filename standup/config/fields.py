"""One configuration key's declaration: its unit, declared range, choices and a line of documentation."""

from __future__ import annotations

import dataclasses
import math
import re
from dataclasses import dataclass
from typing import Any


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
        return (f"{'[' if self.low_closed else '('}{plain_number(self.low)}, {plain_number(self.high)}"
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


def plain_number(x) -> str:
    """A number as plain text: 50, 0.3, 1e-07 (never ``np.float64(...)``)."""
    x = float(x)
    return str(int(x)) if x.is_integer() and abs(x) < 1e16 else repr(x)


@dataclass(frozen=True)
class Setting:
    """What is declared about one key: ``unit`` ("1" dimensionless, "" for text and switches),
    ``range`` (numbers and each element of a list of numbers), ``choices`` (strings), ``posture``
    (the string names a posture of the URDF's postures file, checked when the model is loaded), ``doc``."""

    unit: str = ""
    range: Range | None = None
    choices: tuple[str, ...] = ()
    posture: bool = False
    doc: str = ""


def setting(unit: str = "", *, range: str | None = None, choices: tuple[str, ...] = (), posture: bool = False,
            doc: str = "") -> Any:
    """A dataclass field declaring one key (no default: the defaults are defaults.toml's values).
    ``range`` in interval notation: "[a, b]" closed, "(a, b]" open at a; a list adds "x N" (exactly N
    elements) or "x M..N"."""
    declared = Setting(unit, None if range is None else parse_range(range), tuple(choices), posture, doc)
    return dataclasses.field(metadata={"setting": declared})


def declared(field: dataclasses.Field) -> Setting | None:
    """The Setting of a dataclass field (None: a nested section)."""
    return field.metadata.get("setting")
