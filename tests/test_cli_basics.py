"""The command line's own options and manners: --version, and a quiet stop on a closed pipe."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest
import tomllib
from conftest import REPO


def test_version_is_the_package_version_from_pyproject(cli):
    expected = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]["version"]
    done = cli("--version")
    assert done.returncode == 0 and done.stdout.strip() == f"standup {expected}"
    import standup

    assert standup.__version__ == expected


@pytest.mark.parametrize("args", [["model"], ["model", "--json"]])
def test_a_closed_pipe_stops_the_command_quietly_with_141(args):
    read_end, write_end = os.pipe()
    os.close(read_end)  # the reader is gone before the first line (as `| head -0`, or `head` done early)
    try:
        done = subprocess.run([sys.executable, "-m", "standup", *args], stdout=write_end, stderr=subprocess.PIPE,
                              text=True, timeout=300)
    finally:
        os.close(write_end)
    assert done.returncode == 141
    assert done.stderr == ""  # no BrokenPipeError traceback


def test_model_piped_into_head_prints_its_first_line_and_no_traceback():
    done = subprocess.run(["bash", "-c", f"set -o pipefail; '{sys.executable}' -m standup model | head -1"],
                          capture_output=True, text=True, timeout=300)
    assert done.stdout.startswith("Model ") and done.stdout.count("\n") == 1
    assert "Traceback" not in done.stderr and "BrokenPipe" not in done.stderr
    assert done.returncode in (0, 141)
