"""Start the real console script (uvicorn) on a free loopback port, for tests that need HTTP."""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import IO

import httpx

SCRIPT = Path(sys.executable).with_name("rotation-service")


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port: int = s.getsockname()[1]
        return port


@dataclass
class Server:
    base: str
    port: int
    process: subprocess.Popen[bytes]

    def stop(self, timeout: float = 10) -> int:
        """SIGTERM, then the exit status (killing it if it does not stop in time)."""
        if self.process.poll() is None:
            self.process.send_signal(signal.SIGTERM)
        try:
            return self.process.wait(timeout)
        except subprocess.TimeoutExpired:
            self.process.kill()
            self.process.wait()
            raise


@contextmanager
def serve(
    timeout: float = 30,
    environ: dict[str, str] | None = None,
    stdout: IO[bytes] | int = subprocess.DEVNULL,
    **settings: str,
) -> Iterator[Server]:
    """Run ``rotation-service`` with ROTATION_<NAME> settings on top of ``environ`` (default:
    this process's environment), its stdout to ``stdout``; stop it on exit."""
    port = free_port()
    env = {**(os.environ if environ is None else environ), "ROTATION_HOST": "127.0.0.1",
           "ROTATION_PORT": str(port), "ROTATION_LOG_LEVEL": "warning",
           "ROTATION_ACCESS_LOG": "false"}  # fmt: skip
    env.update({f"ROTATION_{k.upper()}": v for k, v in settings.items()})
    # its own process group, so that workers it spawned can be stopped with it (below)
    process = subprocess.Popen(
        [str(SCRIPT)], env=env, stdout=stdout, stderr=subprocess.PIPE,
        start_new_session=True,
    )  # fmt: skip
    server = Server(f"http://127.0.0.1:{port}", port, process)
    try:
        deadline = time.monotonic() + timeout
        while True:
            if process.poll() is not None:
                err = process.stderr.read().decode() if process.stderr else ""
                raise AssertionError(f"server exited with {process.returncode}: {err}")
            try:
                if httpx.get(f"{server.base}/healthz", timeout=1).status_code == 200:
                    break
            except httpx.TransportError:
                pass
            if time.monotonic() > deadline:
                raise AssertionError("server did not become healthy")
            time.sleep(0.1)
        yield server
    finally:
        stop_group(process)
        if process.stderr:
            process.stderr.close()


def stop_group(process: subprocess.Popen[bytes]) -> None:
    """SIGTERM the server's process group (supervisor and workers), SIGKILL what is left after
    10 s: killing only the supervisor would leave spawned workers running, orphaned."""
    for sig, wait in ((signal.SIGTERM, 10.0), (signal.SIGKILL, 5.0)):
        try:
            os.killpg(process.pid, sig)
        except ProcessLookupError:
            return  # the whole group is gone
        deadline = time.monotonic() + wait
        while time.monotonic() < deadline:
            try:
                os.killpg(process.pid, 0)
            except ProcessLookupError:
                process.wait(1)
                return
            process.poll()  # reap the supervisor so that only live processes remain
            time.sleep(0.05)
