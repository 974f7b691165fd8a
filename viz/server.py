"""A meshcat server owned by this process: started on entry, its process stopped on exit."""

from __future__ import annotations

import contextlib
import io
import subprocess

import meshcat


class MeshcatSession:
    """Context manager around ``meshcat.Visualizer()`` whose server process never outlives it.

    meshcat 0.3.2's ``Visualizer.close()`` is broken (the window has no ``close``), so the
    server subprocess is stopped directly: terminate, wait, and kill if it does not go.
    """

    def __init__(self, stop_timeout_s: float = 5.0):
        self.stop_timeout_s = stop_timeout_s
        self.vis = None
        self.proc: subprocess.Popen | None = None
        self.url: str | None = None

    def __enter__(self) -> "MeshcatSession":
        with contextlib.redirect_stdout(io.StringIO()):  # meshcat prints its URL; the CLI does that
            self.vis = meshcat.Visualizer()
        self.proc = self.vis.window.server_proc
        self.url = self.vis.url()
        return self

    def __exit__(self, *exc) -> None:
        self.stop()

    def stop(self) -> None:
        """Close our socket and stop the server process (idempotent)."""
        if self.vis is not None:
            with contextlib.suppress(Exception):
                self.vis.window.zmq_socket.close(linger=0)
        proc, self.proc = self.proc, None
        if proc is None or proc.poll() is not None:
            return
        proc.terminate()
        try:
            proc.wait(timeout=self.stop_timeout_s)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
        for stream in (proc.stdout, proc.stderr):
            with contextlib.suppress(Exception):
                stream.close()
