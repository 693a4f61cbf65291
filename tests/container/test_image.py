"""The Docker image really builds and serves: health check, answers, non-root, CPU-sized workers,
and a clean exit 0 on SIGTERM while an in-flight request still completes.

Skipped unless ROTATION_CONTAINER_TEST=1 (``.ci/run`` sets it), so ``./dev test`` stays fast and
needs no Docker. When no daemon answers, ``../shared/container/ensure-docker.sh`` starts one (as
root) and it is stopped again at the end; a daemon that was already running is left alone.
The base image is the local stand-in from ``standin-base-image.sh`` (no registry is reachable).
(The daemon and image fixtures are in conftest.py; compose.yaml is tested by test_edge.py.)
"""

from __future__ import annotations

import math
import os
import socket
import threading
import time
from collections import Counter
from collections.abc import Iterator
from typing import Any

import httpx
import orjson
import pytest

from service.api import pages

from ..servers import free_port
from ..test_attacks import loop_requests, lost
from .docker import RUN, docker, logs, report

pytestmark = pytest.mark.skipif(
    os.environ.get("ROTATION_CONTAINER_TEST") != "1",
    reason="container test: set ROTATION_CONTAINER_TEST=1 (needs Docker or root to start it)",
)
HARDENED = [
    "--read-only",
    "--tmpfs",
    "/tmp",
    "--cap-drop",
    "ALL",
    "--security-opt",
    "no-new-privileges",
]
CPUS = min(2, os.cpu_count() or 1)  # workers the main container should start


def start(image: str, name: str, *options: str) -> None:
    """Run the image the way the Kubernetes manifests do: read-only root, no capabilities."""
    docker("run", "--detach", "--name", name, *HARDENED, *options, image)


def health(name: str) -> str:
    return docker("inspect", "--format", "{{.State.Health.Status}}", name).stdout.strip()


@pytest.fixture(scope="module")
def container(image: str, pytestconfig: pytest.Config) -> Iterator[tuple[str, int]]:
    name, port = f"{RUN}-main", free_port()
    start(image, name, "--cpus", str(CPUS), "--publish", f"127.0.0.1:{port}:8000")
    try:
        started = time.monotonic()
        while (status := health(name)) != "healthy":
            assert status == "starting", f"health {status!r}:\n{logs(name)}"
            assert time.monotonic() - started < 90, f"not healthy in 90 s:\n{logs(name)}"
            time.sleep(0.5)
        report(pytestconfig, f"healthy after {time.monotonic() - started:.1f} s")
        yield name, port
    finally:
        docker("rm", "--force", name, check=False)


def post(port: int, path: str, body: dict[str, Any]) -> httpx.Response:
    return httpx.post(f"http://127.0.0.1:{port}{path}", json=body, timeout=10)


def test_convert(container: tuple[str, int]) -> None:
    r = post(
        container[1],
        "/v1/convert",
        {"rotation": {"type": "cardan", "angles": [0.1, 0.2, 0.3]}, "to": ["quaternion"]},
    )
    assert r.status_code == 200, r.text
    q = r.json()["rotation"]["quaternion"]
    expected = {
        "w": 0.9833474432563558,
        "x": 0.034270798550482096,
        "y": 0.10602051106179562,
        "z": 0.1435721750273919,
    }  # the README example
    assert q == pytest.approx(expected, abs=1e-12)


def test_rotate(container: tuple[str, int]) -> None:
    r = post(
        container[1],
        "/v1/rotate",
        {
            "unit": "deg",
            "points": [[1, 0, 0], [0, 0, 1]],
            "rotation": {"type": "axis_angle", "axis": [0, 0, 1], "angle": 90},
        },
    )
    assert r.status_code == 200, r.text
    points = r.json()["points"]
    assert points[0] == pytest.approx([0, 1, 0], abs=1e-12)
    assert points[1] == pytest.approx([0, 0, 1], abs=1e-12)


def test_slerp(container: tuple[str, int]) -> None:
    r = post(
        container[1],
        "/v1/slerp",
        {
            "unit": "deg",
            "frames": 3,
            "to": ["quaternion"],
            "points": [[1, 0, 0]],
            "start": {"type": "cardan", "angles": [0, 0, 0]},
            "end": {"type": "axis_angle", "axis": [0, 0, 1], "angle": 90},
        },
    )
    assert r.status_code == 200, r.text
    frames = r.json()["frames"]
    assert [f["t"] for f in frames] == pytest.approx([0, 0.5, 1])
    half = math.radians(45) / 2
    q = frames[1]["rotation"]["quaternion"]
    assert abs(q["w"]) == pytest.approx(math.cos(half), abs=1e-12)
    assert q["z"] * math.copysign(1, q["w"]) == pytest.approx(math.sin(half), abs=1e-12)
    assert frames[1]["points"][0] == pytest.approx([math.sqrt(0.5), math.sqrt(0.5), 0], abs=1e-12)


def test_the_pages_and_their_assets_are_in_the_image(container: tuple[str, int]) -> None:
    """The installed package carries service/static: every page and file it serves."""
    assets = sorted(p for p in pages.OPEN_PATHS if p.startswith(pages.PREFIX))
    for path in ("/docs", "/redoc", "/playground", *assets):
        r = httpx.get(f"http://127.0.0.1:{container[1]}{path}", timeout=10)
        assert r.status_code == 200, path


def test_runs_as_non_root(container: tuple[str, int]) -> None:
    assert docker("inspect", "--format", "{{.Config.User}}", container[0]).stdout.strip() != ""
    status = docker("exec", container[0], "sh", "-c", "grep -H ^Uid: /proc/[0-9]*/status").stdout
    uids = {line.split(":", 1)[0]: line.split()[1:] for line in status.splitlines()}
    assert "/proc/1/status" in uids, status  # the entry point itself, and every worker
    assert all(set(ids) == {"10001"} for ids in uids.values()), status


def test_starts_one_worker_per_cpu_of_its_quota(container: tuple[str, int]) -> None:
    assert logs(container[0]).count("Started server process") == CPUS


def test_one_cpu_quota_means_one_worker(image: str) -> None:
    name = f"{RUN}-one-cpu"
    start(image, name, "--cpus", "1")
    try:
        deadline = time.monotonic() + 60
        while "Application startup complete" not in (out := logs(name)):
            assert time.monotonic() < deadline, out
            time.sleep(0.2)
        assert out.count("Started server process") == 1, out
        assert "Started parent process" not in out, out
    finally:
        docker("rm", "--force", name, check=False)


def test_sigterm_with_two_workers_resets_no_request(
    image: str, pytestconfig: pytest.Config
) -> None:
    """`docker stop` of a container with 2 workers while 6 clients loop on new connections:
    every request that got a connection is answered, the rest are refused (or find the address
    gone once the container has exited), none is reset.
    (The clients connect to the container's own address: Docker's userland proxy behind a
    published port would accept every connection itself and turn a refusal into a reset.)"""
    name = f"{RUN}-drain"
    start(image, name, "--cpus", "2")
    try:
        deadline = time.monotonic() + 90
        while (status := health(name)) != "healthy":
            assert status == "starting" and time.monotonic() < deadline, logs(name)
            time.sleep(0.5)
        assert logs(name).count("Started server process") == 2
        ip = docker("inspect", "--format", "{{.NetworkSettings.IPAddress}}", name).stdout.strip()
        stop, outcomes = threading.Event(), list[tuple[str, float]]()
        threads = [threading.Thread(target=loop_requests, args=((ip, 8000), stop, outcomes))
                   for _ in range(6)]  # fmt: skip
        for t in threads:
            t.start()
        try:
            time.sleep(1)
            signalled = time.monotonic()
            docker("kill", "--signal", "TERM", name)
            exit_code = int(docker("wait", name, timeout=30).stdout)
            time.sleep(0.3)
        finally:
            stop.set()
            for t in threads:
                t.join(30)
    finally:
        docker("rm", "--force", name, check=False)
    before = Counter(kind for kind, at in outcomes if at < signalled)
    after = Counter(kind for kind, at in outcomes if at >= signalled)
    report(pytestconfig, f"SIGTERM, 2 workers: before {dict(before)}, after {dict(after)}")
    assert exit_code == 0
    assert set(before) == {"ok"}, before
    assert not lost(after), after  # refused, or unreachable: the container is gone


def test_sigterm_finishes_the_request_in_flight_then_exits_0(
    container: tuple[str, int], pytestconfig: pytest.Config
) -> None:
    name, port = container
    body = orjson.dumps(
        {"rotation": {"type": "cardan", "angles": [0, 0, 0]}, "points": [[1, 2, 3]]}
    )
    with socket.create_connection(("127.0.0.1", port), timeout=10) as conn:
        conn.sendall(
            b"POST /v1/rotate HTTP/1.1\r\nHost: test\r\nContent-Type: application/json\r\n"
            b"Content-Length: %d\r\n\r\n%s" % (len(body), body[:10])
        )
        time.sleep(0.5)  # the server has read the headers: the request is in flight
        docker("kill", "--signal", "TERM", name)
        signalled = time.monotonic()
        time.sleep(1)  # the server is shutting down, and waits for this request
        conn.sendall(body[10:])
        response = b""
        while chunk := conn.recv(65536):
            response += chunk
    head, _, payload = response.partition(b"\r\n\r\n")
    assert head.startswith(b"HTTP/1.1 200"), response
    assert orjson.loads(payload)["points"] == [[1.0, 2.0, 3.0]]
    exit_code = int(docker("wait", name, timeout=30).stdout)
    took = time.monotonic() - signalled
    report(
        pytestconfig,
        f"exit {exit_code} {took:.1f} s after SIGTERM (1 s of it waiting for the "
        "request in flight)",
    )
    assert exit_code == 0, logs(name)
    assert took < 5, logs(name)
