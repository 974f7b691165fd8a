"""Test helpers: the simulated NAO (`standup sim-robot`) in a subprocess on loopback, and qi clients.

The robot runs in its own process, as it would on the network: this process only holds client
sessions (few, long-lived), and every qi proxy is dropped before its session closes.
"""

import contextlib
import os
import signal
import subprocess
import sys
import time

import pytest
from processes import stop


def _die_with_parent():
    """In the child: get SIGTERM when the test process dies (Linux), so no robot outlives a crash."""
    try:
        import ctypes

        ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        pass


@contextlib.contextmanager
def sim_robot_running(workdir, config_text=None):
    """Run `standup sim-robot --listen tcp://127.0.0.1:0` (with ``config_text`` as --config); yield its URL.
    Its output goes to a file (a pipe nobody reads could fill up and block it)."""
    with sim_robot_with_process(workdir, config_text) as (url, _):
        yield url


@contextlib.contextmanager
def sim_robot_with_process(workdir, config_text=None):
    """Like ``sim_robot_running``, yielding (url, the Popen of the robot) to signal or kill it."""
    workdir.mkdir(parents=True, exist_ok=True)
    cmd = [sys.executable, "-m", "standup", "sim-robot", "--listen", "tcp://127.0.0.1:0"]
    if config_text:
        (workdir / "sim.toml").write_text(config_text)
        cmd += ["--config", str(workdir / "sim.toml")]
    out_path = workdir / "sim-robot.out"
    with open(out_path, "w") as out:
        proc = subprocess.Popen(cmd, stdout=out, stderr=subprocess.STDOUT, text=True, env=os.environ.copy(),
                                preexec_fn=_die_with_parent)
    try:
        url = None
        deadline = time.monotonic() + 60
        while url is None and proc.poll() is None and time.monotonic() < deadline:
            for line in out_path.read_text().splitlines():
                if "listening on tcp://" in line:
                    url = line.split("listening on ")[1].split()[0]
            time.sleep(0.05)
        assert url, out_path.read_text()
        yield url, proc
    finally:
        stop(proc)


@contextlib.contextmanager
def qi_client(url):
    """A qi session connected to ``url``, closed afterwards."""
    import qi

    session = qi.Session()
    session.connect(url)
    try:
        yield session
    finally:
        session.close()


def received(session) -> list:
    """Every motion the simulated robot received so far: [[call, names, angles, times], ...]."""
    return session.service("ALMotion").simReceived()


@pytest.fixture(scope="module")
def shared_sim_robot(tmp_path_factory):
    """(url, client session) of one simulated NAO shared by a test module (compare `received`
    before and after to see what one test sent)."""
    with sim_robot_running(tmp_path_factory.mktemp("sim")) as url, qi_client(url) as session:
        yield url, session


@pytest.fixture
def sim_robot_process(tmp_path):
    """URL of a fresh simulated NAO for one test."""
    with sim_robot_running(tmp_path / "sim") as url:
        yield url
