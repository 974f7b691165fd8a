"""Where runs execute: this process, local worker processes, or an existing Ray cluster."""

from __future__ import annotations

import multiprocessing
import os
from typing import Any, Callable, Iterable, Iterator

from standup.io.exceptions import InputError

#: Names accepted by ``make_backend`` (and ``--backend``).
BACKENDS = ("local", "ray")


def local_cores() -> int:
    """Number of CPU cores this process may use."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


class InProcessBackend:
    """Runs every job in this process, one after the other (what one local worker means)."""

    workers = 1
    name = "local"

    def map_unordered(self, task: Callable, payload: Any, jobs: Iterable) -> Iterator[tuple[Any, Any]]:
        for job in jobs:
            yield job, task(payload, job)

    def close(self) -> None:
        pass


# The task and payload a local worker process was started with (set by _init_worker).
_WORKER_TASK: Callable | None = None
_WORKER_PAYLOAD: Any = None


def _init_worker(task: Callable, payload: Any) -> None:
    global _WORKER_TASK, _WORKER_PAYLOAD
    _WORKER_TASK, _WORKER_PAYLOAD = task, payload


def _run_in_worker(job):
    return job, _WORKER_TASK(_WORKER_PAYLOAD, job)


class ProcessPoolBackend:
    """Runs jobs in ``workers`` fresh (spawned) local processes; each receives the payload once."""

    name = "local"

    def __init__(self, workers: int):
        if workers < 1:
            raise InputError("--workers", f"must be at least 1, not {workers}")
        self.workers = workers
        self._pool = None

    def map_unordered(self, task: Callable, payload: Any, jobs: Iterable) -> Iterator[tuple[Any, Any]]:
        context = multiprocessing.get_context("spawn")
        self._pool = context.Pool(self.workers, initializer=_init_worker, initargs=(task, payload))
        try:
            yield from self._pool.imap_unordered(_run_in_worker, list(jobs), chunksize=1)
            self._pool.close()
            self._pool.join()
        finally:
            self._stop_pool()

    def _stop_pool(self) -> None:
        if self._pool is not None:
            self._pool.terminate()
            self._pool.join()
            self._pool = None

    def close(self) -> None:
        """Stop the worker processes (unfinished jobs are dropped; finished ones were already yielded)."""
        self._stop_pool()


def _ray_run(task: Callable, payload: Any, job):
    return task(payload, job)


class RayBackend:
    """Runs jobs as tasks (1 CPU each) on an existing Ray cluster at ``address`` ("auto": the local one)."""

    name = "ray"

    def __init__(self, address: str | None):
        try:
            import ray
        except ImportError:
            raise InputError("--backend ray", "Ray is not installed (pip install 'standup[ray]')") from None
        self._ray = ray
        self.address = address or "auto"
        self._connected_here = False
        if not ray.is_initialized():
            _check_reachable(self.address)
            try:
                ray.init(address=self.address, log_to_driver=False, configure_logging=False)
            except Exception as exc:  # noqa: BLE001 - Ray raises many kinds; all mean "cannot connect"
                first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
                raise InputError(f"--address {self.address}", f"cannot connect to a Ray cluster ({first})") from None
            self._connected_here = True
        self.workers = int(ray.cluster_resources().get("CPU", 1))
        self._remote = ray.remote(num_cpus=1, max_retries=0)(_ray_run)
        self._pending: list = []

    def map_unordered(self, task: Callable, payload: Any, jobs: Iterable) -> Iterator[tuple[Any, Any]]:
        ray = self._ray
        task_ref, payload_ref = ray.put(task), ray.put(payload)
        by_ref = {self._remote.remote(task_ref, payload_ref, job): job for job in jobs}
        self._pending = list(by_ref)
        try:
            while self._pending:
                done, self._pending = ray.wait(self._pending, num_returns=1)
                for ref in done:
                    yield by_ref[ref], ray.get(ref)
        finally:
            self._cancel_pending()

    def _cancel_pending(self) -> None:
        for ref in self._pending:
            try:
                self._ray.cancel(ref, force=True)
            except Exception:  # noqa: BLE001 - a task that already ended cannot be cancelled
                pass
        self._pending = []

    def close(self) -> None:
        """Cancel the tasks not yet finished and disconnect if this backend connected."""
        ray = self._ray
        self._cancel_pending()
        if self._connected_here and ray.is_initialized():
            ray.shutdown()
            self._connected_here = False


def _check_reachable(address: str, timeout_s: float = 5.0) -> None:
    """Fail fast (InputError) when a ``host:port`` address does not accept connections (Ray itself retries
    for minutes)."""
    import socket

    host, sep, port = address.removeprefix("ray://").rpartition(":")
    if not sep or not port.isdigit():
        return  # "auto" and other forms: Ray resolves them itself
    try:
        socket.create_connection((host, int(port)), timeout=timeout_s).close()
    except OSError as exc:
        raise InputError(f"--address {address}", f"no Ray cluster answers there ({exc.strerror or exc})") from None


def make_backend(name: str = "local", workers: int | None = None, address: str | None = None):
    """A backend by name: ``local`` (``workers`` processes, default all local cores; 1 runs in this
    process) or ``ray`` (the cluster at ``address``)."""
    if name == "local":
        if address is not None:
            raise InputError("--address", "only applies to --backend ray")
        workers = local_cores() if workers is None else int(workers)
        if workers < 1:
            raise InputError("--workers", f"must be at least 1, not {workers}")
        return InProcessBackend() if workers == 1 else ProcessPoolBackend(workers)
    if name == "ray":
        if workers is not None:
            raise InputError("--workers", "does not apply to --backend ray (the cluster's CPUs decide)")
        return RayBackend(address)
    raise InputError("--backend", f"must be one of {', '.join(BACKENDS)}, not {name!r}")
