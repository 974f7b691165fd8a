"""Start and stop a real, small, local Ray cluster for tests (by process id, never by name)."""

from __future__ import annotations

import os
import secrets
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class LocalRayCluster:
    """``ray start --head --block`` with 2 CPUs and a 100 MB object store, in its own process group."""

    def __init__(self, num_cpus: int = 2, object_store_bytes: int = 100 * 1024 * 1024):
        self.port = free_port()
        self.address = f"127.0.0.1:{self.port}"
        self.temp_dir = tempfile.mkdtemp(prefix="ray-", dir="/tmp")
        self.cmd = [sys.executable, "-m", "ray.scripts.scripts", "start", "--head", "--block", f"--port={self.port}", f"--num-cpus={num_cpus}",
                    "--num-gpus=0", f"--object-store-memory={object_store_bytes}", "--include-dashboard=false",
                    "--node-ip-address=127.0.0.1", f"--temp-dir={self.temp_dir}", "--disable-usage-stats"]
        self.proc = None
        # Ray enables token authentication by default: this cluster gets its own random token, which the
        # driver (this process) finds through RAY_AUTH_TOKEN_PATH while the cluster runs.
        self.token_path = Path(self.temp_dir) / "auth_token"
        self.token_path.write_text(secrets.token_hex(32))
        self._old_token_env = os.environ.get("RAY_AUTH_TOKEN_PATH")

    def start(self, timeout_s: float = 120.0) -> "LocalRayCluster":
        os.environ["RAY_AUTH_TOKEN_PATH"] = str(self.token_path)
        env = {**os.environ, "RAY_USAGE_STATS_ENABLED": "0"}
        self.log = open(Path(self.temp_dir) / "start.log", "wb")
        self.proc = subprocess.Popen(self.cmd, stdout=self.log, stderr=subprocess.STDOUT, env=env,
                                     start_new_session=True)
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            if self.proc.poll() is not None:
                raise RuntimeError(f"ray start exited: {(Path(self.temp_dir) / 'start.log').read_text()[-2000:]}")
            if b"block forever" in (Path(self.temp_dir) / "start.log").read_bytes():
                return self
            time.sleep(0.5)
        self.stop()
        raise RuntimeError("ray start did not come up in time")

    def stop(self) -> None:
        """SIGTERM to our ``ray start`` (it shuts its node down), then SIGKILL to whatever of its process
        group is left."""
        if self.proc is None:
            return
        pgid = self.proc.pid
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(timeout=30)
            except subprocess.TimeoutExpired:
                pass
        deadline = time.monotonic() + 10
        while time.monotonic() < deadline and _group_alive(pgid):
            time.sleep(0.2)
        if _group_alive(pgid):
            os.killpg(pgid, signal.SIGKILL)
        self.proc = None
        self.log.close()
        if self._old_token_env is None:
            os.environ.pop("RAY_AUTH_TOKEN_PATH", None)
        else:
            os.environ["RAY_AUTH_TOKEN_PATH"] = self._old_token_env
        shutil.rmtree(self.temp_dir, ignore_errors=True)


def _group_alive(pgid: int) -> bool:
    try:
        os.killpg(pgid, 0)
        return True
    except ProcessLookupError:
        return False
