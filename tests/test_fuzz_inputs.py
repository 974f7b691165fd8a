"""Fuzzing route CSVs, sensor logs and configuration files through the real command line: never a
traceback, never exit 0 on invalid input, bounded time and memory per example."""

from __future__ import annotations

import math
import resource
import tempfile
from pathlib import Path

import numpy as np
import pytest

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from standup.cli import main  # noqa: E402
from standup.config.load import CHOICES, POSTURE_KEYS, RANGES, default_config  # noqa: E402

pytestmark = pytest.mark.slow
FUZZ = settings(max_examples=60, deadline=20000, derandomize=True, database=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
#: Peak resident memory (bytes) the test process may reach while fuzzing.
MAX_RSS_BYTES = 3 * 2**30


def peak_rss_bytes() -> int:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024


def run(args, capsys) -> tuple[int, str]:
    """Exit code and stderr of ``standup ARGS`` in-process; any exception escaping is a traceback."""
    code = main([str(a) for a in args])
    err = capsys.readouterr().err
    assert code in (0, 1, 2), code
    if code == 2:
        lines = err.strip().splitlines()
        assert len(lines) == 1, err
        assert "np.float64" not in lines[0]
    assert peak_rss_bytes() < MAX_RSS_BYTES
    return code, err


@pytest.fixture(scope="module")
def stock_rows(model):
    from standup.evaluate.routines import stock_routine
    from standup.model.route import route_to_csv_text

    return route_to_csv_text(stock_routine(model)).splitlines()


def not_a_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return True
    return False


# Each mutation makes a valid route invalid: bad format (exit 2) or a failed check (exit 1).
ROUTE_MUTATIONS = st.one_of(
    st.tuples(st.just("cell"), st.sampled_from(["nan", "inf", "-inf", "1e300", "-1e300", "1e999"])),
    st.tuples(st.just("cell"), st.text(max_size=20).filter(lambda s: not_a_number(s) and "\n" not in s
                                                           and "\r" not in s and '"' not in s and "," not in s)),
    st.tuples(st.just("long"), st.sampled_from([101, 5000, 131_073, 200_000])),  # csv's own limit: 131 072
    st.tuples(st.just("drop"), st.just(None)),
    st.tuples(st.just("extra"), st.just(None)),
    st.tuples(st.just("header"), st.sampled_from(["t,ankle,knee", "time,ankle,knee,hip", "", "t,hip,knee,ankle"])),
    st.tuples(st.just("time"), st.sampled_from(["backwards", "repeat", "late_start", "forever"])),
    st.tuples(st.just("posture"), st.sampled_from(["start", "end"])),
    st.tuples(st.just("binary"), st.binary(min_size=1, max_size=200)),
    st.tuples(st.just("short"), st.integers(0, 1)),
)


def mutate(rows: list[str], mutation, row: int, col: int) -> bytes:
    kind, arg = mutation
    rows = list(rows)
    k = 1 + row % (len(rows) - 1)
    fields = rows[k].split(",")
    if kind == "cell":
        fields[col] = arg
    elif kind == "long":
        fields[col] = "1" * arg
    elif kind == "drop":
        del fields[col]
    elif kind == "extra":
        fields.append("0.0")
    elif kind == "header":
        rows[0] = arg
    elif kind == "time":
        t = [float(r.split(",")[0]) for r in rows[1:]]
        if arg == "backwards":  # half a second before the sample it follows
            fields[0] = repr(t[k - 2] - 0.5) if k > 1 else "-0.5"
            rows[k] = ",".join(fields)
        elif arg == "repeat":
            fields[0] = repr(t[k - 2]) if k > 1 else "0.0"
            rows[k] = ",".join(fields)
            if k == 1:
                rows[2] = ",".join(["0.0", *rows[2].split(",")[1:]])
        elif arg == "late_start":
            rows[1] = ",".join(["0.5", *rows[1].split(",")[1:]])
        else:
            rows[-1] = ",".join(["1e5", *rows[-1].split(",")[1:]])
    elif kind == "posture":
        target = 1 if arg == "start" else len(rows) - 1
        parts = rows[target].split(",")
        parts[2] = repr(float(parts[2]) - 0.3)  # the knee 0.3 rad away from Crouch / Stand
        rows[target] = ",".join(parts)
    elif kind == "binary":
        return b"t,ankle,knee,hip\n" + arg + b"\xff\xfe"
    elif kind == "short":
        return ("\n".join(rows[: 1 + arg]) + "\n").encode()
    if kind not in ("header", "time", "posture"):
        rows[k] = ",".join(fields)
    return ("\n".join(rows) + "\n").encode()


@FUZZ
@given(mutation=ROUTE_MUTATIONS, row=st.integers(0, 10_000), col=st.integers(0, 3))
def test_fuzzed_route_files_never_pass_check_and_never_crash(stock_rows, capsys, mutation, row, col):
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "fuzzed.csv"
        path.write_bytes(mutate(stock_rows, mutation, row, col))
        code, _ = run(["check", path], capsys)
        assert code != 0, mutation
        if code == 2:
            code_export, _ = run(["export", path, "--format", "naoqi-json", "--out", Path(tmp) / "x.json"], capsys)
            assert code_export == 2 and not (Path(tmp) / "x.json").exists()


@pytest.fixture(scope="module")
def log_rows(model):
    from standup.evaluate.routines import stock_routine
    from standup.nao.sensor_log import SensorLog, sensor_log_to_csv_text

    route = stock_routine(model, dt_s=0.02)
    log = SensorLog.from_planar(model, route.t, route.q, current=np.full((len(route), 3), 0.2))
    return sensor_log_to_csv_text(log, names="short").splitlines()


LOG_MUTATIONS = st.one_of(
    st.tuples(st.just("cell"), st.sampled_from(["nan", "", "inf", "abc", "1e999"])),
    st.tuples(st.just("long"), st.sampled_from([101, 131_073, 200_000])),
    st.tuples(st.just("drop_column"), st.integers(1, 12)),
    st.tuples(st.just("rename_column"), st.sampled_from(["LKneePitch_torque", "Foo", "t"])),
    st.tuples(st.just("time"), st.sampled_from(["backwards", "gap", "forever"])),
    st.tuples(st.just("binary"), st.binary(min_size=1, max_size=200)),
    st.tuples(st.just("short"), st.integers(0, 2)),
)


def mutate_log(rows: list[str], mutation, row: int, col: int) -> bytes:
    kind, arg = mutation
    rows = [r.split(",") for r in rows]
    width = len(rows[0])
    k = 2 + row % (len(rows) - 2)  # never the first data row: shifting from there would be no gap
    c = 1 + col % (width - 1)
    if kind == "cell":
        rows[k][c] = arg
    elif kind == "long":
        rows[k][c] = "1" * arg
    elif kind == "drop_column":
        rows = [r[:arg] + r[arg + 1:] for r in rows]
    elif kind == "rename_column":
        rows[0][c] = arg
    elif kind == "time":
        if arg == "backwards":
            rows[k][0] = repr(float(rows[k][0]) - 1.0)
        elif arg == "gap":  # a 0.5 s hole, beyond [sensor_log] max_gap_s
            for r in rows[k:]:
                r[0] = repr(float(r[0]) + 0.5)
        else:
            rows[-1][0] = "1e9"
    elif kind == "binary":
        return ",".join(rows[0]).encode() + b"\n" + arg + b"\xff"
    elif kind == "short":
        rows = rows[: 1 + arg]
    return ("\n".join(",".join(r) for r in rows) + "\n").encode()


@FUZZ
@given(mutation=LOG_MUTATIONS, row=st.integers(0, 10_000), col=st.integers(0, 100))
def test_fuzzed_sensor_logs_are_refused_with_one_line(log_rows, capsys, mutation, row, col):
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "fuzzed_log.csv"
        path.write_bytes(mutate_log(log_rows, mutation, row, col))
        out = Path(tmp) / "ev"
        code, err = run(["evaluate", path, "--optimal", "none", "--out", out], capsys)
        assert code == 2, (mutation, err)
        assert str(path) in err
        assert not out.exists()


def numeric_keys() -> list[tuple[str, object]]:
    def walk(d, prefix=""):
        for k, v in d.items():
            if isinstance(v, dict):
                yield from walk(v, f"{prefix}{k}.")
            else:
                yield f"{prefix}{k}", v
    return list(walk(default_config().as_dict()))


KEYS = numeric_keys()
VALUES = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True), st.integers(-2**63, 2**63 - 1),
    st.sampled_from([0, -1, 1, 0.5, 1e-7, 1e300, -1e300, 2, 1000, 10**9]),
    st.text(max_size=8), st.booleans(), st.lists(st.floats(-2, 2), max_size=4),
)


def declared_valid(key: str, default, value) -> bool:
    """Whether ``value`` is valid for ``key`` by the declared range, read here independently of
    standup.config.load: the interval notation parsed by hand."""
    if isinstance(default, bool):
        return isinstance(value, bool)
    if isinstance(default, str):
        if not isinstance(value, str):
            return False
        return value in CHOICES[key] if key in CHOICES else value in ("crouch", "stand")
    if isinstance(value, bool):
        return False
    text = RANGES[key]
    interval, _, count = text.partition(" x")
    low_text, high_text = interval[1:-1].split(",")
    low, high = float(low_text), float(high_text)

    def inside(x) -> bool:
        if isinstance(default, int) and not isinstance(default, bool) and not isinstance(x, int):
            return False
        if not isinstance(x, (int, float)) or isinstance(x, bool) or not math.isfinite(x):
            return False
        ok_low = x >= low if interval[0] == "[" else x > low
        ok_high = x <= high if interval[-1] == "]" else x < high
        return ok_low and ok_high

    if isinstance(default, list):
        lo_n, _, hi_n = count.partition("..")
        return (isinstance(value, list) and int(lo_n) <= len(value) <= int(hi_n or lo_n)
                and all(inside(x) for x in value))
    if isinstance(default, float) and isinstance(value, int) and not isinstance(value, bool):
        value = float(value)
    return inside(value)


def toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return "nan" if math.isnan(v) else ("inf" if v == math.inf else "-inf" if v == -math.inf else repr(v))
    if isinstance(v, int):
        return str(v)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"').encode("unicode_escape").decode().replace('\\\\"', '\\"') + '"'
    return "[" + ", ".join(toml_value(x) for x in v) + "]"


@FUZZ
@given(item=st.sampled_from(KEYS), value=VALUES)
def test_fuzzed_config_values_are_refused_unless_inside_their_declared_range(tmp_path, capsys, item, value):
    key, default = item
    section, _, name = key.rpartition(".")
    with tempfile.TemporaryDirectory() as tmp:
        config = Path(tmp) / "fuzzed.toml"
        config.write_text(f"[{section}]\n{name} = {toml_value(value)}\n")
        route = Path(__file__).parents[1] / "docs" / "reproduce_nao" / "route_4s.csv"
        code, err = run(["check", route, "--config", config], capsys)
        valid = declared_valid(key, default, value) and key not in POSTURE_KEYS or (
            key in POSTURE_KEYS and value in ("crouch", "stand"))
        if not valid:
            assert code == 2, (key, value)
            assert str(config) in err
