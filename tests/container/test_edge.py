"""The edge: compose.yaml's stack (nginx in front of two replicas) under bounded versions of the
attacks of an attack run, against the public entry point, while a well-behaved client keeps
getting 200s; then one replica is stopped under load.

Attacks, at once: 1,000 idle connections, 200 that trickle a header byte a second, 256 slow
bodies (headers, then 1 byte of 100), 8 clients that never read a ~67 MB answer, a 64 MB header
and a 100 MB URL. Required: every request of the well-behaved client is a 200, with p99 < 1 s;
>= 90 % of the idle and trickling connections are closed by the proxy within 20 s; the memory
the non-reading clients hold in the service (its memory while they hang minus its memory once
they are gone) stays < 150 MB, and they are cut off within 60 s. Then `docker stop` of one
replica while clients loop: 0 failed requests.

Skipped unless ROTATION_EDGE_TEST=1 (``.ci/run`` sets it; it needs Docker, see conftest.py).
Loopback only; every loop is bounded in count and time; the whole module takes about 2 minutes
after the image build.
"""

from __future__ import annotations

import contextlib
import os
import re
import resource
import selectors
import socket
import subprocess
import threading
import time
from collections import Counter
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import httpx
import orjson
import pytest

from ..servers import free_port
from .docker import ROOT, RUN, compose_command, dangling, docker, report, standin_base

pytestmark = pytest.mark.skipif(
    os.environ.get("ROTATION_EDGE_TEST") != "1",
    reason="edge test: set ROTATION_EDGE_TEST=1 (needs Docker or root to start it)",
)

IDLE, TRICKLING, SLOW_BODIES, NON_READERS = 1000, 200, 256, 8
CONVERT = orjson.dumps({"rotation": {"type": "cardan", "angles": [0.1, 0.2, 0.3]}})
SLERP = orjson.dumps(
    {
        "start": {"type": "cardan", "angles": [0, 0, 0]},
        "end": {"type": "cardan", "angles": [0.1, 0.2, 0.3]},
        "frames": 10_000,
        "points": [[i * 0.01, 1.0, -0.5] for i in range(100)],
    }
)
JSON = {"content-type": "application/json"}


def post_head(path: str, length: int) -> bytes:
    return (
        f"POST {path} HTTP/1.1\r\nHost: edge\r\nContent-Type: application/json\r\n"
        f"Content-Length: {length}\r\n\r\n"
    ).encode()


@dataclass
class Stack:
    port: int
    compose: list[str]
    env: dict[str, str]

    @property
    def base(self) -> str:
        return f"http://127.0.0.1:{self.port}"

    def run(self, *args: str, timeout: float = 300) -> subprocess.CompletedProcess[str]:
        return subprocess.run(
            [*self.compose, *args], env=self.env, capture_output=True, text=True, timeout=timeout
        )

    def container(self, service: str) -> str:
        return self.run("ps", "-q", service).stdout.strip()

    def service_rss(self) -> int:
        """Resident memory of both replicas' processes (one worker each), from the host."""
        total = 0
        for service in ("service-1", "service-2"):
            pid = docker("inspect", "--format", "{{.State.Pid}}", self.container(service)).stdout
            status = Path(f"/proc/{pid.strip()}/status").read_text()
            total += int(re.search(r"VmRSS:\s+(\d+)", status)[1]) * 1024  # type: ignore[index]
        return total

    def service_logs(self) -> str:
        return "".join(
            docker("logs", self.container(s), check=False).stdout
            for s in ("service-1", "service-2")
        )


@pytest.fixture(scope="module")
def stack(image: str, pytestconfig: pytest.Config) -> Iterator[Stack]:
    port = free_port()
    proxy_image = f"{RUN}-proxy:latest"
    env = {**os.environ, "IMAGE": image, "PROXY_IMAGE": proxy_image, "HOST_PORT": str(port),
           "PROXY_BASE_IMAGE": standin_base()}  # fmt: skip
    compose = [*compose_command(), "--project-name", f"{RUN}-edge", "--file",
               str(ROOT / "compose.yaml")]  # fmt: skip
    stack = Stack(port, compose, env)
    before = dangling()
    started = time.monotonic()
    build = stack.run("build", "proxy", timeout=600)
    assert build.returncode == 0, build.stdout[-3000:] + build.stderr[-3000:]
    up = stack.run("up", "--detach", "--no-build")
    try:
        assert up.returncode == 0, up.stdout + up.stderr
        deadline = time.monotonic() + 90
        # the proxy starts once both replicas are healthy (depends_on), then becomes so itself
        while stack.run("ps").stdout.count("(healthy)") < 3:
            assert time.monotonic() < deadline, stack.run("logs").stdout[-4000:]
            time.sleep(0.5)
        report(pytestconfig, f"edge stack up in {time.monotonic() - started:.0f} s")
        yield stack
    finally:
        down = stack.run("down", "--volumes", "--timeout", "10")
        docker("rmi", "--force", proxy_image, check=False)
        leftovers = dangling() - before
        if leftovers:
            docker("rmi", "--force", *leftovers, check=False)
        assert down.returncode == 0, down.stdout + down.stderr


@pytest.fixture(scope="module", autouse=True)
def descriptors() -> None:
    """Room for ~1,500 sockets at once: raise the soft limit to the hard one if needed."""
    soft, hard = resource.getrlimit(resource.RLIMIT_NOFILE)
    need = 4096
    if soft < need:
        assert hard == resource.RLIM_INFINITY or hard >= need, f"ulimit -Hn is {hard}"
        resource.setrlimit(resource.RLIMIT_NOFILE, (need, hard))


def test_the_stack_runs_healthy_and_answers_through_the_proxy(stack: Stack) -> None:
    assert httpx.get(f"{stack.base}/healthz").json() == {"status": "ok"}
    headers = {"content-type": "application/json", "x-request-id": "edge-1"}
    r = httpx.post(f"{stack.base}/v1/convert", content=CONVERT, headers=headers)
    assert r.status_code == 200 and r.headers["x-request-id"] == "edge-1"
    # the service's own problems pass through unchanged; the proxy's use the same format
    bad = httpx.post(f"{stack.base}/v1/convert", content=b"{",
                     headers={"content-type": "application/json"})  # fmt: skip
    assert bad.status_code == 400 and bad.json()["type"] == "/problems/malformed-json"
    with socket.create_connection(("127.0.0.1", stack.port), timeout=10) as sock:
        sock.sendall(post_head("/v1/convert", 129 * 2**20))  # over the body limit
        answer = sock.recv(65536)
    head, _, body = answer.partition(b"\r\n\r\n")
    assert head.startswith(b"HTTP/1.1 413"), answer
    assert b"content-type: application/problem+json" in head.lower(), answer
    assert orjson.loads(body)["type"] == "/problems/body-too-large"


def proxy_log(stack: Stack, uri: str) -> list[dict[str, Any]]:
    """The proxy's access-log entries (JSON lines) for ``uri``."""
    out = docker("logs", stack.container("proxy"), check=False).stdout
    return [e for line in out.splitlines() if line.startswith("{")
            and (e := orjson.loads(line))["uri"] == uri]  # fmt: skip


@dataclass
class Watched:
    kind: str
    sock: socket.socket
    opened: float
    closed: float | None = None


@dataclass
class Attack:
    """The attackers' sockets and when the server closed each (a single watcher thread)."""

    watched: list[Watched] = field(default_factory=list)
    stop: threading.Event = field(default_factory=threading.Event)

    def open(self, kind: str, port: int, first: bytes = b"", rcvbuf: int = 0) -> None:
        sock = socket.socket()
        if rcvbuf:
            sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, rcvbuf)
        sock.settimeout(10)
        sock.connect(("127.0.0.1", port))
        if first:
            sock.sendall(first)
        sock.setblocking(False)
        self.watched.append(Watched(kind, sock, time.monotonic()))

    def watch(self, deadline: float) -> None:
        """Until every socket but the non-readers' is closed, ``stop`` or ``deadline``: note
        closures, and trickle one header byte a second on the trickling ones."""
        selector = selectors.DefaultSelector()
        watched = [w for w in self.watched if w.kind != "non-reader"]
        for w in watched:
            selector.register(w.sock, selectors.EVENT_READ, w)
        next_trickle = time.monotonic()
        while not self.stop.is_set() and time.monotonic() < deadline:
            if all(w.closed for w in watched):
                break
            for key, _ in selector.select(timeout=0.2):
                w = key.data
                try:
                    data = w.sock.recv(65536)
                except BlockingIOError:
                    continue
                except OSError:
                    data = b""
                if not data:  # closed (or reset) by the server
                    w.closed = time.monotonic()
                    selector.unregister(w.sock)
            now = time.monotonic()
            if now >= next_trickle:
                next_trickle = now + 1
                for w in watched:
                    if w.kind == "trickling" and not w.closed:
                        with contextlib.suppress(OSError):
                            w.sock.send(b"a")
        selector.close()

    def drain(self, kind: str, timeout: float) -> list[int | None]:
        """Read each socket of ``kind`` to its end: the bytes it got, or None if it was still
        open after ``timeout`` seconds without data."""
        got: list[int | None] = []
        for w in self.watched:
            if w.kind != kind:
                continue
            w.sock.settimeout(timeout)
            total: int | None = 0
            try:
                while data := w.sock.recv(1 << 20):
                    total += len(data)  # type: ignore[operator]
            except TimeoutError:
                total = None
            except OSError:
                pass  # reset: cut off as well
            got.append(total)
        return got

    def closed_within(self, kind: str, seconds: float) -> float:
        group = [w for w in self.watched if w.kind == kind]
        done = [w for w in group if w.closed is not None and w.closed - w.opened <= seconds]
        return len(done) / len(group)

    def slowest(self, kind: str) -> float:
        return max((w.closed or time.monotonic()) - w.opened for w in self.watched
                   if w.kind == kind)  # fmt: skip

    def close_all(self) -> None:
        for w in self.watched:
            w.sock.close()


def huge_request(
    port: int, head: bytes, filler: bytes, size: int, tail: bytes
) -> tuple[str, float]:
    """Send ``head``, ``size`` bytes of ``filler`` and ``tail``; the status line of the answer
    and how long it took (the proxy answers once its buffers overflow, and discards the rest)."""
    start = time.monotonic()
    with socket.create_connection(("127.0.0.1", port), timeout=30) as sock:
        chunk = filler * (2**20 // len(filler))
        try:
            sock.sendall(head)
            for _ in range(size // len(chunk)):
                sock.sendall(chunk)
            sock.sendall(tail)
        except OSError:
            pass  # the proxy may stop reading once it has answered
        answer = b""
        with contextlib.suppress(OSError):
            while b"\r\n" not in answer and (data := sock.recv(65536)):
                answer += data
    return answer.split(b"\r\n", 1)[0].decode("latin-1"), time.monotonic() - start


def test_attacks_leave_a_well_behaved_client_served(
    stack: Stack, pytestconfig: pytest.Config
) -> None:
    port = stack.port
    baseline = stack.service_rss()
    stop = threading.Event()
    served: list[tuple[int, float]] = []

    def well_behaved() -> None:
        deadline = time.monotonic() + 90
        with httpx.Client(base_url=stack.base, timeout=10) as client:
            while not stop.is_set() and time.monotonic() < deadline:
                start = time.monotonic()
                try:
                    status = client.post("/v1/convert", content=CONVERT, headers=JSON).status_code
                except httpx.TransportError:
                    status = 0
                served.append((status, time.monotonic() - start))
                time.sleep(0.01)

    good = threading.Thread(target=well_behaved)
    good.start()
    attack = Attack()
    huge: dict[str, tuple[str, float]] = {}
    try:
        time.sleep(1)
        for _ in range(NON_READERS):
            attack.open("non-reader", port, post_head("/v1/slerp", len(SLERP)) + SLERP,
                        rcvbuf=64 * 1024)  # fmt: skip
        for _ in range(IDLE):
            attack.open("idle", port)
        for _ in range(TRICKLING):
            attack.open("trickling", port, b"POST /v1/convert HTTP/1.1\r\nHost: edge\r\nX-T: ")
        for _ in range(SLOW_BODIES):
            attack.open("slow-body", port, post_head("/v1/convert", 100) + b"{")
        threads = [
            threading.Thread(target=lambda: huge.update(header=huge_request(
                port, b"GET /healthz HTTP/1.1\r\nHost: edge\r\nX-Huge: ", b"a", 64 * 2**20,
                b"\r\n\r\n"))),
            threading.Thread(target=lambda: huge.update(url=huge_request(
                port, b"GET /", b"a", 100 * 2**20, b" HTTP/1.1\r\nHost: edge\r\n\r\n"))),
        ]  # fmt: skip
        for t in threads:
            t.start()
        watcher = threading.Thread(target=attack.watch, args=(time.monotonic() + 30,))
        watcher.start()

        # The 8 answers are built (about 1.5 s each on 2 replicas), handed to the proxy, which
        # buffers them: then the service's memory is what the hanging clients hold there.
        deadline = time.monotonic() + 40
        while stack.service_logs().count('"route":"/v1/slerp","status":200') < NON_READERS:
            assert time.monotonic() < deadline, "the slerp answers were not all sent"
            time.sleep(1)
        time.sleep(1)
        hanging_clients = sum(
            1 for w in attack.watched if w.kind == "non-reader" and w.closed is None
        )
        while_hanging = stack.service_rss()
        watcher.join(35)
        for t in threads:
            t.join(60)
        # The proxy logs each of them once it has cut it off (send timeout), or served it whole.
        deadline = time.monotonic() + 70
        while len(cut := proxy_log(stack, "/v1/slerp")) < NON_READERS:
            assert time.monotonic() < deadline, f"{len(cut)} of the non-readers logged"
            time.sleep(1)
        # What a non-reader gets once it reads at last: a part of its answer, then the end.
        received = attack.drain("non-reader", timeout=10)
    finally:
        stop.set()
        good.join(30)
        attack.stop.set()
        attack.close_all()
    time.sleep(2)
    gone = stack.service_rss()

    statuses = Counter(status for status, _ in served)
    latencies = sorted(t for _, t in served)
    p99 = latencies[int(0.99 * (len(latencies) - 1))]
    held = (while_hanging - gone) / 1e6
    idle_closed, trickle_closed = (attack.closed_within(k, 20) for k in ("idle", "trickling"))
    cut_off = max(float(entry["duration_s"]) for entry in cut)
    report(
        pytestconfig,
        f"well-behaved client: {len(served)} requests {dict(statuses)}, "
        f"p50 {latencies[len(latencies) // 2] * 1e3:.0f} ms, p99 {p99 * 1e3:.0f} ms, "
        f"max {latencies[-1] * 1e3:.0f} ms",
    )
    report(
        pytestconfig,
        f"closed within 20 s: idle {idle_closed:.0%} (slowest {attack.slowest('idle'):.1f} s), "
        f"trickling {trickle_closed:.0%} ({attack.slowest('trickling'):.1f} s), slow bodies "
        f"{attack.closed_within('slow-body', 20):.0%} ({attack.slowest('slow-body'):.1f} s)",
    )
    report(
        pytestconfig,
        f"non-readers: service RSS {baseline / 1e6:.0f} MB before, {while_hanging / 1e6:.0f} MB "
        f"while {hanging_clients} hang, {gone / 1e6:.0f} MB once gone: held {held:.0f} MB; "
        f"cut off after {cut_off:.1f} s at most, having received "
        f"{', '.join(str(e['bytes']) for e in cut)} bytes of {cut[0]['upstream_bytes']}",
    )
    report(pytestconfig, f"64 MB header: {huge['header']}; 100 MB URL: {huge['url']}")

    assert statuses == {200: len(served)}, statuses
    assert p99 < 1.0, f"p99 {p99:.2f} s"
    assert idle_closed >= 0.9 and trickle_closed >= 0.9, (idle_closed, trickle_closed)
    assert hanging_clients == NON_READERS  # measured while all of them still hung
    assert held < 150, f"{held:.0f} MB"
    assert cut_off <= 60, f"{cut_off:.1f} s"
    assert all(e["bytes"] < int(e["upstream_bytes"]) for e in cut), cut  # cut, not completed
    assert all(n is not None and n < int(cut[0]["upstream_bytes"]) for n in received), received
    assert huge["header"][0].startswith("HTTP/1.1 431"), huge["header"]
    assert huge["url"][0].startswith("HTTP/1.1 414"), huge["url"]


def test_stopping_a_replica_under_load_fails_no_request(
    stack: Stack, pytestconfig: pytest.Config
) -> None:
    stop = threading.Event()
    outcomes: list[int] = []

    def loop(keep_alive: bool) -> None:
        deadline = time.monotonic() + 30
        with httpx.Client(base_url=stack.base, timeout=15) as client:
            while not stop.is_set() and time.monotonic() < deadline:
                headers = {"content-type": "application/json"}
                if not keep_alive:
                    headers["connection"] = "close"
                try:
                    outcomes.append(client.post("/v1/convert", content=CONVERT,
                                                headers=headers).status_code)  # fmt: skip
                except httpx.TransportError:
                    outcomes.append(0)

    threads = [threading.Thread(target=loop, args=(i % 2 == 0,)) for i in range(6)]
    for t in threads:
        t.start()
    try:
        time.sleep(2)
        started = time.monotonic()
        victim = stack.container("service-2")  # (`ps` of compose v2 omits stopped ones)
        stopped = stack.run("stop", "--timeout", "10", "service-2")
        took = time.monotonic() - started
        time.sleep(3)  # and keep going on the one replica left
    finally:
        stop.set()
        for t in threads:
            t.join(30)
    assert stopped.returncode == 0, stopped.stderr
    code = docker("inspect", "--format", "{{.State.ExitCode}}", victim)
    counts = Counter(outcomes)
    retried = sum(", " in e["upstream"] for e in proxy_log(stack, "/v1/convert"))
    report(
        pytestconfig,
        f"stop of one replica ({took:.1f} s, exit {code.stdout.strip()}) under load: "
        f"{len(outcomes)} requests {dict(counts)}; the proxy sent {retried} of them to the "
        "other replica after a failed attempt",
    )
    assert counts == {200: len(outcomes)}, counts
    assert code.stdout.strip() == "0"
