"""The console script really serves: uvicorn on a loopback port, settings from the environment."""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import httpx
import pytest

SCRIPT = Path(sys.executable).with_name("rotation-service")


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port: int = s.getsockname()[1]
        return port


def wait_healthy(base: str, proc: subprocess.Popen[bytes], timeout: float = 20) -> None:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        assert proc.poll() is None, proc.stderr.read().decode() if proc.stderr else "exited"
        try:
            if httpx.get(f"{base}/healthz", timeout=1).status_code == 200:
                return
        except httpx.TransportError:
            pass
        time.sleep(0.1)
    raise AssertionError("server did not become healthy")


@pytest.fixture(params=[1, 2], ids=["1-worker", "2-workers"])
def server(request: pytest.FixtureRequest) -> Iterator[tuple[str, subprocess.Popen[bytes]]]:
    port = free_port()
    env = {**os.environ, "ROTATION_HOST": "127.0.0.1", "ROTATION_PORT": str(port),
           "ROTATION_WORKERS": str(request.param), "ROTATION_LOG_LEVEL": "warning"}  # fmt: skip
    proc = subprocess.Popen([str(SCRIPT)], env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    base = f"http://127.0.0.1:{port}"
    try:
        wait_healthy(base, proc)
        yield base, proc
    finally:
        if proc.poll() is None:
            proc.kill()
        proc.wait(10)
        for stream in (proc.stdout, proc.stderr):
            if stream:
                stream.close()


def test_console_script_serves_and_stops_on_sigterm(
    server: tuple[str, subprocess.Popen[bytes]],
) -> None:
    base, proc = server
    r = httpx.post(f"{base}/v1/convert", json={"rotation": {"type": "cardan", "angles": [0, 0, 0]},
                                               "to": ["quaternion"]})  # fmt: skip
    assert r.status_code == 200
    assert r.json()["rotation"]["quaternion"] == {"w": 1.0, "x": 0.0, "y": 0.0, "z": 0.0}
    r = httpx.post(f"{base}/v1/convert", content=b"{", headers={"content-type": "application/json"})
    assert r.status_code == 400
    assert r.headers["content-type"] == "application/problem+json"
    proc.send_signal(signal.SIGTERM)
    assert proc.wait(timeout=10) == 0
