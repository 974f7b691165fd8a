"""Stopping a child process that a test started: SIGTERM, then SIGKILL if it does not exit in time."""

from __future__ import annotations

import subprocess


def stop(proc: subprocess.Popen, timeout_s: float = 20.0) -> None:
    """Terminate ``proc`` and wait for it; kill it if it is still running after ``timeout_s`` (s)."""
    proc.terminate()
    try:
        proc.wait(timeout=timeout_s)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()
