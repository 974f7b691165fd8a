"""Output files: atomic writes with ordinary permissions, and out-dir protection."""

from __future__ import annotations

import os
import stat

import pytest

from standup.io.exceptions import InputError
from standup.io.files import atomic_write_text, prepare_out_dir


def test_atomic_write_leaves_no_temporary_and_uses_the_umask(tmp_path):
    old = os.umask(0o022)
    try:
        path = atomic_write_text(tmp_path / "sub" / "a.txt", "hello")
    finally:
        os.umask(old)
    assert path.read_text() == "hello"
    assert stat.S_IMODE(path.stat().st_mode) == 0o644
    assert sorted(p.name for p in path.parent.iterdir()) == ["a.txt"]


def test_out_dir_with_an_earlier_run_is_refused_unless_forced(tmp_path):
    out = prepare_out_dir(tmp_path / "run")
    (out / "summary.json").write_text("{}")
    with pytest.raises(InputError, match="earlier run"):
        prepare_out_dir(out)
    assert prepare_out_dir(out, force=True) == out
    assert (out / "summary.json").exists()


def test_out_path_that_is_a_file_is_refused(tmp_path):
    (tmp_path / "f").write_text("x")
    with pytest.raises(InputError, match="not a directory"):
        prepare_out_dir(tmp_path / "f")


def _strict_loads(text):
    import json

    def refuse(token):
        raise AssertionError(f"{token} is not JSON")

    return json.loads(text, parse_constant=refuse)


def test_json_outputs_write_non_finite_numbers_as_null_and_say_which(tmp_path):
    import numpy as np

    from standup.io.files import atomic_write_json

    path = atomic_write_json(tmp_path / "m.json", {"fit": {"kt": float("nan"), "r2": [0.5, np.float64(np.inf)]},
                                                   "ok": 1.5, "a": np.array([-np.inf, 2.0])})
    doc = _strict_loads(path.read_text())
    assert doc["fit"] == {"kt": None, "r2": [0.5, None]} and doc["ok"] == 1.5 and doc["a"] == [None, 2.0]
    assert doc["non_finite"] == {"fit.kt": "NaN", "fit.r2[1]": "Infinity", "a[0]": "-Infinity"}


def test_finite_json_leaves_no_non_finite_key_when_everything_is_finite(tmp_path):
    from standup.io.files import atomic_write_json

    doc = _strict_loads(atomic_write_json(tmp_path / "m.json", {"x": [1.0, 2.0]}).read_text())
    assert doc == {"x": [1.0, 2.0]}
