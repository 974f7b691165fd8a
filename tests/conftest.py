"""Shared test fixtures: the bundled model, paths, and a runner for the command line."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))  # the tests folder is importable (toy task module)

REPO = Path(__file__).resolve().parents[1]
REFERENCE_PARAMS = REPO / "urdf" / "nao_v5_params.json"


@pytest.fixture(scope="module")
def model():
    """The bundled NAO model (one per test module)."""
    from standup.model.sagittal import SagittalModel

    return SagittalModel()


@pytest.fixture(scope="module")
def config():
    """The packaged default configuration."""
    from standup.config.load import load_config

    return load_config()


@pytest.fixture(scope="session")
def nao():
    from standup.model.sagittal import SagittalModel

    return SagittalModel()


@pytest.fixture(scope="session")
def ray_cluster():
    """A real local Ray cluster shared by the session's Ray tests: ``ray start --head`` (1 CPU) and a second
    node (1 CPU) joined on loopback, each a ``ray start --block`` of its own."""
    ray = pytest.importorskip("ray")
    from ray_cluster import LocalRayCluster

    cluster = LocalRayCluster(num_cpus=1).start().add_node(num_cpus=1)
    try:
        yield cluster
    finally:
        if ray.is_initialized():
            ray.shutdown()
        cluster.stop()


def run_cli(*args, cwd=None, timeout=600, input=None):
    """Run ``python -m standup ARGS`` in a subprocess; returns CompletedProcess (text)."""
    return subprocess.run([sys.executable, "-m", "standup", *map(str, args)], capture_output=True, text=True,
                          cwd=cwd, timeout=timeout, input=input)


@pytest.fixture
def cli():
    return run_cli
