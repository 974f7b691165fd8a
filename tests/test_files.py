"""Output files: atomic writes with ordinary permissions, and out-dir protection."""

from __future__ import annotations

import os
import stat

import pytest

from standup.exceptions import InputError
from standup.files import atomic_write_text, prepare_out_dir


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
