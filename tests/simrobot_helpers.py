"""Test helpers: a simulated NAO served over qi on loopback, in this process or as `standup sim-robot`."""

import os
import subprocess
import sys

import pytest

from standup.config import load_config, overlay
from standup.electrical import DCMotorModel
from standup.model import SagittalModel
from standup.sim_robot import SimulatedNao, serve


def start_sim(overrides=None):
    """(robot, qi server session, url, client session) of an in-process simulated NAO."""
    import qi

    config = overlay(load_config(), overrides or {})
    robot = SimulatedNao(SagittalModel(), config, DCMotorModel.from_config(config))
    server, url = serve(robot, "tcp://127.0.0.1:0")
    client = qi.Session()
    client.connect(url)
    return robot, server, url, client


@pytest.fixture
def sim_robot():
    """(url, client session) of a fresh in-process simulated NAO."""
    robot, server, url, client = start_sim()
    yield url, client
    client.close()
    server.close()


@pytest.fixture
def sim_robot_process(tmp_path):
    """(url, process) of `standup sim-robot --listen tcp://127.0.0.1:0` in a subprocess."""
    proc = subprocess.Popen([sys.executable, "-m", "standup", "sim-robot", "--listen", "tcp://127.0.0.1:0"],
                            stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True, env=os.environ.copy())
    line = ""
    for _ in range(50):  # qi's own log lines come first
        line = proc.stdout.readline()
        if "listening on tcp://" in line or not line:
            break
    assert "listening on tcp://" in line, line
    url = line.split("listening on ")[1].split()[0]
    yield url, proc
    proc.terminate()
    try:
        proc.wait(timeout=20)
    except subprocess.TimeoutExpired:
        proc.kill()
