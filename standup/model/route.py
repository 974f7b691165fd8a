"""Routes: joint-angle trajectories sampled in time, and their CSV format ``t,ankle,knee,hip``."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from standup.config.load import input_limits
from standup.io.csv_input import read_csv_rows
from standup.io.exceptions import InputError
from standup.io.files import atomic_write_text
from standup.model.joints import JOINTS

HEADER = ("t", *JOINTS)


@dataclass
class Route:
    """Joint angles ``q`` (N, 3) in rad, order (ankle, knee, hip), at times ``t`` (N,) in s from 0."""

    t: np.ndarray
    q: np.ndarray

    def __post_init__(self):
        self.t = np.asarray(self.t, dtype=float)
        self.q = np.asarray(self.q, dtype=float)
        if self.q.ndim != 2 or self.q.shape[1] != 3 or len(self.t) != len(self.q):
            raise ValueError(f"route needs t (N,) and q (N, 3), got {self.t.shape} and {self.q.shape}")

    @property
    def duration_s(self) -> float:
        return float(self.t[-1] - self.t[0])

    def __len__(self) -> int:
        return len(self.t)


def validate_route(route: Route, source: str | Path | None = None) -> Route:
    """Raise InputError unless the route has >= 2 samples, finite values and strictly increasing t from 0."""
    if len(route) < 2:
        raise InputError(source, "a route needs at least 2 samples")
    bad = np.flatnonzero(~np.isfinite(np.column_stack([route.t, route.q])).all(axis=1))
    if bad.size:
        raise InputError(source, f"non-finite value in data row {bad[0] + 1}")
    if abs(route.t[0]) > 1e-9:
        raise InputError(source, f"time must start at 0, starts at {_plain(route.t[0])}")
    steps = np.diff(route.t)
    if np.any(steps <= 0):
        raise InputError(source, f"time not strictly increasing at data row {int(np.argmax(steps <= 0)) + 2}")
    return route


def read_route_csv(path: str | Path, strict: bool = True, limits: dict | None = None) -> Route:
    """Read a route CSV. ``strict`` also requires finite values and strictly increasing time from 0
    (``standup check`` reads with strict=False and reports those problems itself). Either way a
    route beyond ``limits`` (the ``[limits]`` section; None: the defaults) is bad input: too many
    rows, a field too long, or a time span over ``max_route_duration_s``."""
    path = Path(path)
    limits = input_limits() if limits is None else limits
    rows = read_csv_rows(path, "route file", limits["max_route_rows"], limits)
    header = tuple(c.strip() for c in rows[0])
    if header != HEADER:
        raise InputError(path, f"header must be {','.join(HEADER)}, found {','.join(header)}")
    values = np.empty((len(rows) - 1, 4))
    for i, row in enumerate(rows[1:]):
        if len(row) != 4:
            raise InputError(path, f"data row {i + 1} has {len(row)} fields, expected 4")
        try:
            values[i] = [float(c) for c in row]
        except ValueError:
            raise InputError(path, f"data row {i + 1} is not numeric: {','.join(row)}") from None
    route = Route(values[:, 0], values[:, 1:])
    finite_t = route.t[np.isfinite(route.t)]
    if finite_t.size and finite_t.max() - finite_t.min() > limits["max_route_duration_s"]:
        raise InputError(path, f"spans {_plain(finite_t.max() - finite_t.min())} s, more than [limits] "
                               f"max_route_duration_s = {_plain(limits['max_route_duration_s'])} s")
    if strict:
        validate_route(route, path)
    elif len(route) < 2:
        raise InputError(path, "a route needs at least 2 samples")
    return route


def _plain(x) -> str:
    """A number as plain text (``1e+300``, ``4.5``), never ``np.float64(...)``."""
    return f"{float(x):g}"


def route_to_csv_text(route: Route) -> str:
    """The CSV text of a route (full float precision)."""
    lines = [",".join(HEADER)]
    for t, q in zip(route.t, route.q):
        lines.append(",".join(repr(float(x)) for x in (t, *q)))
    return "\n".join(lines) + "\n"


def write_route_csv(path: str | Path, route: Route) -> Path:
    """Write a route CSV atomically."""
    return atomic_write_text(path, route_to_csv_text(route))
