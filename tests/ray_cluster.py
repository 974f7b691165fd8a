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
    """``ray start --head --block`` with 2 CPUs and a 100 MB object store, in its own process group; ``add_node``
    joins more nodes on loopback (each its own ``ray start --address ... --block``, own ports)."""

    def __init__(self, num_cpus: int = 2, object_store_bytes: int = 100 * 1024 * 1024):
        self.port = free_port()
        self.address = f"127.0.0.1:{self.port}"
        self.temp_dir = tempfile.mkdtemp(prefix="ray-", dir="/tmp")
        self.object_store_bytes = object_store_bytes
        self.cmd = [*RAY_START, "--head", f"--port={self.port}", f"--num-cpus={num_cpus}",
                    f"--object-store-memory={object_store_bytes}", "--include-dashboard=false",
                    f"--temp-dir={self.temp_dir}"]
        self.proc = None
        self.nodes: list[tuple[subprocess.Popen, object]] = []  # (process, log file) of the nodes that joined
        # Ray enables token authentication by default: the clusters of this test process share one random
        # token (Ray's driver caches the token it first read), found through RAY_AUTH_TOKEN_PATH.
        self.token_path = _session_token()
        self._old_token_env = os.environ.get("RAY_AUTH_TOKEN_PATH")

    def start(self, timeout_s: float = 120.0) -> "LocalRayCluster":
        os.environ["RAY_AUTH_TOKEN_PATH"] = str(self.token_path)
        self.proc, self.log = self._launch(self.cmd, Path(self.temp_dir) / "start.log", timeout_s)
        return self

    def add_node(self, num_cpus: int = 1, timeout_s: float = 120.0) -> "LocalRayCluster":
        """Join one more node (``num_cpus`` CPUs) to the running head, on 127.0.0.1 with ports of its own."""
        ports = [f"--node-manager-port={free_port()}", f"--object-manager-port={free_port()}",
                 f"--dashboard-agent-listen-port={free_port()}", f"--dashboard-agent-grpc-port={free_port()}",
                 f"--runtime-env-agent-port={free_port()}", f"--metrics-export-port={free_port()}"]
        cmd = [*RAY_START, f"--address={self.address}", f"--num-cpus={num_cpus}",
               f"--object-store-memory={self.object_store_bytes}", *ports]
        log_path = Path(self.temp_dir) / f"node{len(self.nodes) + 1}.log"
        self.nodes.append(self._launch(cmd, log_path, timeout_s))
        return self

    def _launch(self, cmd: list[str], log_path: Path, timeout_s: float):
        env = {**os.environ, "RAY_USAGE_STATS_ENABLED": "0"}
        log = open(log_path, "wb")
        proc = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, env=env, start_new_session=True)
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            if proc.poll() is not None:
                log.close()
                self.stop()
                raise RuntimeError(f"ray start exited: {log_path.read_text()[-2000:]}")
            if b"block forever" in log_path.read_bytes():
                return proc, log
            time.sleep(0.5)
        _stop_group(proc)
        log.close()
        self.stop()
        raise RuntimeError(f"ray start did not come up in time: {log_path.read_text()[-2000:]}")

    def stop(self) -> None:
        """SIGTERM to each of our ``ray start`` processes (joined nodes first; each shuts its node down), then
        SIGKILL to whatever of their process groups is left."""
        for proc, log in reversed(self.nodes):
            _stop_group(proc)
            log.close()
        self.nodes = []
        if self.proc is None:
            return
        _stop_group(self.proc)
        self.proc = None
        self.log.close()
        if self._old_token_env is None:
            os.environ.pop("RAY_AUTH_TOKEN_PATH", None)
        else:
            os.environ["RAY_AUTH_TOKEN_PATH"] = self._old_token_env
        shutil.rmtree(self.temp_dir, ignore_errors=True)


#: ``ray start`` through this interpreter, blocking, on loopback, without GPUs or usage statistics.
RAY_START = [sys.executable, "-m", "ray.scripts.scripts", "start", "--block", "--num-gpus=0",
             "--node-ip-address=127.0.0.1", "--disable-usage-stats"]


def _stop_group(proc: subprocess.Popen) -> None:
    """SIGTERM to one ``ray start`` (its own process group), then SIGKILL to what is left of the group."""
    pgid = proc.pid
    if proc.poll() is None:
        proc.send_signal(signal.SIGTERM)
        try:
            proc.wait(timeout=30)
        except subprocess.TimeoutExpired:
            pass
    deadline = time.monotonic() + 10
    while time.monotonic() < deadline and _group_alive(pgid):
        time.sleep(0.2)
    if _group_alive(pgid):
        os.killpg(pgid, signal.SIGKILL)


_TOKEN: Path | None = None


def _session_token() -> Path:
    """A token file made once per test process (removed when the process ends)."""
    global _TOKEN
    if _TOKEN is None:
        import atexit

        folder = Path(tempfile.mkdtemp(prefix="ray-token-", dir="/tmp"))
        _TOKEN = folder / "auth_token"
        _TOKEN.write_text(secrets.token_hex(32))
        atexit.register(shutil.rmtree, folder, True)
    return _TOKEN


def _group_alive(pgid: int) -> bool:
    try:
        os.killpg(pgid, 0)
        return True
    except ProcessLookupError:
        return False
